#!/usr/bin/env bash
# Server CPU time per request of /healthz and of a one-geometry /v1/color
# (BENCHMARKS.md, HTTP load): the server on one tokio worker, its user +
# system time read from /proc/PID/stat around a wrk run (2 threads, 32
# connections). Linux only; needs wrk. Usage: benches/server_cpu.sh [seconds]
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-5}
port=18095
source benches/serve.sh
start_server $port TOKIO_WORKER_THREADS=1
lua=$(color_lua)
ticks() { awk '{print $14 + $15}' "/proc/$server/stat"; }
hz=$(getconf CLK_TCK)
for route in healthz color; do
  before=$(ticks)
  if [ "$route" = healthz ]; then
    out=$(wrk -t2 -c32 -d"${seconds}s" "http://127.0.0.1:$port/healthz")
  else
    out=$(wrk -t2 -c32 -d"${seconds}s" -s "$lua" "http://127.0.0.1:$port/v1/color")
  fi
  after=$(ticks)
  requests=$(awk '/requests in/ {print $1}' <<<"$out")
  rate=$(awk '/Requests\/sec/ {print $2}' <<<"$out")
  echo "$route: $rate requests/s, server CPU $(awk -v t=$((after - before)) -v hz="$hz" -v n="$requests" 'BEGIN {printf "%.2f", t / hz / n * 1e6}') µs a request"
done
rm -f "$lua"
