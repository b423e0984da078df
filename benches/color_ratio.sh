#!/usr/bin/env bash
# The /v1/color-to-/healthz request-rate ratio of BENCHMARKS.md ("HTTP load"),
# in rounds on one server: each round a /healthz wrk run, then the
# one-geometry colour run (wrk, 2 threads, 32 connections, as http_load.sh).
# Needs wrk. Usage: benches/color_ratio.sh [rounds] [seconds]
set -euo pipefail
cd "$(dirname "$0")/.."
rounds=${1:-5}
seconds=${2:-10}
port=18099
source benches/serve.sh
start_server $port
lua=$(color_lua)
rate() { wrk -t2 -c32 -d"${seconds}s" "$@" | awk '/Requests\/sec/ {print $2}'; }
for _ in $(seq "$rounds"); do
  h=$(rate "http://127.0.0.1:$port/healthz")
  c=$(rate -s "$lua" "http://127.0.0.1:$port/v1/color")
  awk -v h="$h" -v c="$c" 'BEGIN {printf "healthz %.0f/s, color %.0f/s, ratio %.3f\n", h, c, c / h}'
done
rm -f "$lua"
