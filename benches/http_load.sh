#!/usr/bin/env bash
# HTTP throughput and latency of /healthz and of a single-geometry /v1/color
# at the default grid, 32 connections, on one server (loopback only).
# Needs wrk (Debian: apt-get install wrk). Usage: benches/http_load.sh [seconds]
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-10}
port=18089
cargo build --release --quiet
RUST_LOG=warn ./target/release/glint serve --bind 127.0.0.1:$port &
server=$!
trap 'kill $server' EXIT
for _ in $(seq 50); do curl -sf 127.0.0.1:$port/healthz >/dev/null && break; sleep 0.1; done
lua=$(mktemp)
cat > "$lua" <<'LUA'
wrk.method = "POST"
wrk.headers["Content-Type"] = "application/json"
wrk.body = '{"material": {"metal": "al"}, "roughness": {"m_parallel": 0.1, "m_perpendicular": 0.2}, "varnish": {"index": 1.5}, "geometry": [{"incidence_deg": 45, "observation_deg": 40}]}'
LUA
echo "== GET /healthz"
wrk -t2 -c32 -d"${seconds}s" --latency "http://127.0.0.1:$port/healthz"
echo "== POST /v1/color (1 geometry, default grid)"
wrk -t2 -c32 -d"${seconds}s" --latency -s "$lua" "http://127.0.0.1:$port/v1/color"
rm -f "$lua"
