# Build stage: the official Rust image.
FROM rust:1-bookworm AS build
WORKDIR /src
COPY Cargo.toml Cargo.lock ./
COPY src ./src
COPY tests ./tests
RUN cargo build --release --locked --bin gridplan

# Run stage: a slim Debian with only the binary and the sample maps, as a non-root user.
FROM debian:bookworm-slim
RUN apt-get update \
    && apt-get install -y --no-install-recommends curl ca-certificates \
    && rm -rf /var/lib/apt/lists/* \
    && useradd --system --uid 10001 --no-create-home gridplan
WORKDIR /app
COPY --from=build /src/target/release/gridplan /usr/local/bin/gridplan
COPY maps ./maps
# Uploads are kept in /app/data (see "Durability" in the README): a volume, owned by the
# non-root user so that it can write there. Mount a named volume or a host folder on it.
RUN mkdir -p /app/data && chown gridplan /app/data
VOLUME ["/app/data"]
USER gridplan
ENV GRIDPLAN_ADDR=0.0.0.0:8080 \
    GRIDPLAN_MAPS_DIR=/app/maps \
    GRIDPLAN_DATA_DIR=/app/data \
    GRIDPLAN_LOG_FORMAT=json
EXPOSE 8080
HEALTHCHECK --interval=10s --timeout=2s --start-period=5s --retries=3 \
    CMD curl -fsS http://127.0.0.1:8080/healthz || exit 1
ENTRYPOINT ["/usr/local/bin/gridplan"]
CMD ["serve"]
