# Build stage: the official Rust image, pinned to the toolchain the project is tested with.
FROM rust:1.95.0-slim-bookworm AS build
WORKDIR /src
# The container binary is stripped and has no debug info (21.7 MB -> about 4 MB). Set here, not
# in Cargo.toml's release profile, so that benchmarks, tests and profiles of release builds keep
# their symbols and line tables.
ENV CARGO_PROFILE_RELEASE_STRIP=true \
    CARGO_PROFILE_RELEASE_DEBUG=false

# Dependencies first, in their own layer: built from the manifests alone, with empty stand-ins
# for the crate's own targets (Cargo needs every target the manifest names to exist), so that
# editing the source does not rebuild them.
COPY Cargo.toml Cargo.lock ./
RUN mkdir -p src tests/benches \
    && echo 'fn main() {}' > src/main.rs \
    && touch src/lib.rs \
    && for bench in compare costmaps table; do echo 'fn main() {}' > "tests/benches/$bench.rs"; done \
    && cargo build --release --locked --bin gridplan \
    && rm -rf src target/release/gridplan target/release/deps/gridplan-* \
        target/release/deps/libgridplan-* target/release/.fingerprint/gridplan-*

# Then the crate itself (the sources' timestamps may be older than the stand-ins': touch them).
COPY src ./src
RUN touch src/main.rs src/lib.rs \
    && cargo build --release --locked --bin gridplan

# Run stage: a slim Debian with only the binary and the sample maps, as an unprivileged user.
# Nothing is installed: the health check is the binary itself.
FROM debian:12.12-slim
RUN groupadd --system --gid 10001 gridplan \
    && useradd --system --uid 10001 --gid 10001 --no-create-home gridplan \
    && mkdir -p /app/data \
    && chown 10001:10001 /app/data
WORKDIR /app
COPY --from=build /src/target/release/gridplan /usr/local/bin/gridplan
COPY maps ./maps
# Uploads are kept in /app/data (see "Durability" in the README): a volume, owned by the
# unprivileged user so that it can write there. Mount a named volume or a host folder on it.
VOLUME ["/app/data"]
# Numeric, so that a runtime enforcing runAsNonRoot can check it without reading /etc/passwd.
USER 10001:10001
ENV GRIDPLAN_ADDR=0.0.0.0:8080 \
    GRIDPLAN_MAPS_DIR=/app/maps \
    GRIDPLAN_DATA_DIR=/app/data \
    GRIDPLAN_LOG_FORMAT=json
EXPOSE 8080
# Ready, not merely alive: `gridplan healthcheck` asks /readyz on GRIDPLAN_ADDR (loopback for
# 0.0.0.0) and exits 0 only on a 200.
HEALTHCHECK --interval=10s --timeout=3s --start-period=10s --retries=3 \
    CMD ["/usr/local/bin/gridplan", "healthcheck", "--timeout-ms", "2000"]
ENTRYPOINT ["/usr/local/bin/gridplan"]
CMD ["serve"]
