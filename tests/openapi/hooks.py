"""Schemathesis hooks for tests/openapi_clients.rs: what no JSON Schema can state, told to the
generator so that it does not count it as the server's fault.

- `POST /plan/compare`: the variants' `name`s are unique (400 `invalid_request` otherwise).
  JSON Schema's `uniqueItems` compares whole items, not one field of them.
- `inflation.inscribed_radius` (default `robot_radius`, else 0) is at most
  `inflation.inflation_radius` (default 0.55): JSON Schema compares no two fields.
- Integers: JSON Schema counts `196.0` as an integer, and the generator writes some integers
  so; serde (so the server) reads an integer field only from a number written without a
  fraction, as JSON encoders write integers. Whole floats in a body are written as integers.
"""
import schemathesis


def _radii_in_order(options):
    """Whether the inscribed radius of `options` (a plan body or table options) is at most its
    inflation radius, wherever the body nests options."""
    if isinstance(options, list):
        return all(_radii_in_order(o) for o in options)
    if not isinstance(options, dict):
        return True
    inflation = options.get("inflation")
    if isinstance(inflation, dict):
        number = lambda v: v if isinstance(v, (int, float)) and not isinstance(v, bool) else None
        inscribed = number(inflation.get("inscribed_radius"))
        if inscribed is None:
            inscribed = number(options.get("robot_radius")) or 0
        radius = number(inflation.get("inflation_radius"))
        if inscribed > (0.55 if radius is None else radius):
            return False
    return all(_radii_in_order(v) for v in options.values())


@schemathesis.hook
def filter_body(ctx, body):
    if not _radii_in_order(body):
        return False
    if ctx.operation is None or ctx.operation.path != "/plan/compare":
        return True
    variants = body.get("variants") if isinstance(body, dict) else None
    if not isinstance(variants, list):
        return True
    names = [v.get("name") for v in variants if isinstance(v, dict)]
    return len(names) == len(set(map(repr, names)))


def _integers_written_as_integers(value):
    if isinstance(value, float) and value.is_integer() and abs(value) < 2**63:
        return int(value)
    if isinstance(value, list):
        return [_integers_written_as_integers(v) for v in value]
    if isinstance(value, dict):
        return {k: _integers_written_as_integers(v) for k, v in value.items()}
    return value


@schemathesis.hook
def map_body(ctx, body):
    return _integers_written_as_integers(body)
