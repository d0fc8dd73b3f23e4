"""Uses the Python client generated from openapi/openapi.json (tests/openapi_clients.rs):
uploads a map, plans a path on it, and reads a typed error. Arguments: the server's base URL
and the folder that holds the generated `gridplan_client` package."""
import sys

sys.path.insert(0, sys.argv[2])

from gridplan_client import Client  # noqa: E402
from gridplan_client.api.plan import create_plan  # noqa: E402
from gridplan_client.models import (  # noqa: E402
    CreatePlanRequest,
    CreatePlanRequestAlgorithmType0,
    ErrorBody,
    ErrorCode,
    MapInfo,
    MapJson,
    PlanResponse,
    RequestPoint,
)

client = Client(base_url=sys.argv[1], raise_on_unexpected_status=True)

# openapi-python-client 0.29.1 writes `POST /maps` (a body of several media types) with an
# annotation `Unset` it does not import, so the module does not load: the upload goes through
# the client's own HTTP session, with the generated models on both sides.
grid = MapJson(rows=["....", ".@@.", "...."], name="client")
answer = client.get_httpx_client().post("/maps", json=grid.to_dict())
assert answer.status_code == 201, answer.text
info = MapInfo.from_dict(answer.json())
assert (info.width, info.height) == (4, 3), info

plan = create_plan.sync(
    client=client,
    body=CreatePlanRequest(
        map_id=info.id,
        start=RequestPoint(x=0, y=0),
        goal=RequestPoint(x=3, y=2),
        algorithm=CreatePlanRequestAlgorithmType0.ASTAR,
    ),
)
assert isinstance(plan, PlanResponse), plan
assert (plan.path[0].x, plan.path[0].y) == (0, 0), plan.path
assert (plan.path[-1].x, plan.path[-1].y) == (3, 2), plan.path

error = create_plan.sync(
    client=client,
    body=CreatePlanRequest(map_id=info.id, start=RequestPoint(x=0, y=0), goal=RequestPoint(x=1, y=1)),
)
assert isinstance(error, ErrorBody), error
assert error.code == ErrorCode.GOAL_BLOCKED, error.code
print(f"client: map {info.id}, a path of {len(plan.path)} cells, error {error.code.value}")
