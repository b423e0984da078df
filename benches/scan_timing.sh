#!/usr/bin/env bash
# Large /v1/brdf scans, exact against fast, as BENCHMARKS.md quotes them: the
# plan's compute_ms (both cores) and the fast path's recomputed geometries.
# Each request is posted three times (the first fills the fit cache).
# Usage: benches/scan_timing.sh
set -euo pipefail
cd "$(dirname "$0")/.."
port=18094
source benches/serve.sh
start_server $port
scan() { # label, varnish JSON, grid step (degrees), wavelengths JSON
  for precision in exact fast; do
    for _ in 1 2 3; do
      plan=$(curl -s "127.0.0.1:$port/v1/brdf?format=npy" -o /dev/null -D - -d "{
        \"material\": {\"metal\": \"al\"}, \"roughness\": {\"m_parallel\": 0.2, \"m_perpendicular\": 0.3},
        \"varnish\": $2, \"precision\": \"$precision\",
        \"geometry\": {\"incidence_deg\": {\"start\": 0, \"stop\": 90, \"step\": $3},
                       \"observation_deg\": {\"start\": 0, \"stop\": 90, \"step\": $3},
                       \"azimuth_deg\": {\"start\": -180, \"stop\": 180, \"step\": 90}},
        \"wavelengths_nm\": $4}" | grep -i '^x-glint-plan' | tr -d '\r')
      ms=$(grep -o '"compute_ms":[0-9.]*' <<<"$plan" | cut -d: -f2)
      redo=$(grep -o '"recomputed_geometries":[0-9]*' <<<"$plan" | cut -d: -f2 || true)
      echo "$1, $precision: compute_ms $ms${redo:+, recomputed $redo}"
    done
  done
}
scan "181x181x5 geometries, 1 wavelength, bare" null 0.5 '[550]'
for v in 'null' '{"index": 1.5}' '{"index": {"cauchy": {"a": 1.5, "b_um2": 0.004}}}'; do
  scan "91x91x5 geometries, 41 wavelengths, varnish $v" "$v" 1 '{"start": 380, "stop": 780, "step": 10}'
done
