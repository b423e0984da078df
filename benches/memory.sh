#!/usr/bin/env bash
# Peak RSS of a fresh `glint serve` after answering one 181 x 181-geometry x
# 41-wavelength /v1/brdf scan, as JSON and as .npy (BENCHMARKS.md, Memory).
# Linux only (reads VmHWM from /proc). Usage: benches/memory.sh
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --quiet
body='{"material": {"metal": "fe"}, "roughness": {"m_parallel": 0.1, "m_perpendicular": 0.2}, "varnish": {"index": 1.5},
 "geometry": {"incidence_deg": {"start": 0, "stop": 90, "step": 0.5}, "observation_deg": {"start": 0, "stop": 90, "step": 0.5}},
 "wavelengths_nm": {"start": 380, "stop": 780, "step": 10}}'
for format in json npy; do
  port=18093
  RUST_LOG=warn ./target/release/glint serve --bind 127.0.0.1:$port &
  server=$!
  for _ in $(seq 50); do curl -sf 127.0.0.1:$port/healthz >/dev/null && break; sleep 0.1; done
  bytes=$(curl -s "127.0.0.1:$port/v1/brdf?format=$format" -d "$body" | wc -c)
  echo "$format: body $bytes bytes, peak RSS $(grep VmHWM /proc/$server/status | awk '{print $2, $3}')"
  kill $server
  wait $server 2>/dev/null || true
done
