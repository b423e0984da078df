# Glint as a container: a static-ish release binary on a slim Debian base.
#   docker build -t glint .
#   docker run -p 8080:8080 glint
# The metal database is compiled into the binary; mount a directory and pass
# `--data /data` to add or override tables.

FROM rust:1-bookworm AS build
WORKDIR /src
COPY Cargo.toml Cargo.lock build.rs ./
COPY src ./src
COPY data ./data
COPY openapi ./openapi
COPY benches ./benches
COPY examples ./examples
RUN cargo build --release --locked --bin glint

FROM debian:bookworm-slim
RUN useradd --system --uid 10001 glint
COPY --from=build /src/target/release/glint /usr/local/bin/glint
USER glint
ENV GLINT_BIND=0.0.0.0:8080 RUST_LOG=info
EXPOSE 8080
# Liveness: GET /healthz answers {"status": "ok"}.
ENTRYPOINT ["/usr/local/bin/glint"]
CMD ["serve"]
