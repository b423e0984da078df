#!/usr/bin/env bash
# HTTP throughput and latency of /healthz and of a single-geometry /v1/color
# at the default grid, 32 connections, on one server (loopback only).
# Needs wrk (Debian: apt-get install wrk). Usage: benches/http_load.sh [seconds]
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-10}
port=18089
source benches/serve.sh
start_server $port
lua=$(color_lua)
echo "== GET /healthz"
wrk -t2 -c32 -d"${seconds}s" --latency "http://127.0.0.1:$port/healthz"
echo "== POST /v1/color (1 geometry, default grid)"
wrk -t2 -c32 -d"${seconds}s" --latency -s "$lua" "http://127.0.0.1:$port/v1/color"
rm -f "$lua"
