#!/usr/bin/env bash
# The figures of BENCHMARKS.md §"A render's sky": a 256 × 256 gold can under one
# directional light and a sky of radiance 0.2 (D65), for four roughnesses, against
# a running `glint serve` (release build). Prints each render's plan
# (compute_ms, ambient: integrals, evaluations, nodes). The last roughness is over
# the default work limit: start the server with --work-per-thread-second 1e9 to
# time it, or expect a 413.
#
#   cargo run --release -- serve --work-per-thread-second 1e9 &
#   benches/sky_table.sh [http://127.0.0.1:8080]
set -euo pipefail
url=${1:-http://127.0.0.1:8080}
for roughness in '{"m": 0.1}' \
                 '{"m_parallel": 0.08, "m_perpendicular": 0.2}' \
                 '{"m_parallel": 0.04, "m_perpendicular": 0.25}' \
                 '{"m_parallel": 0.02, "m_perpendicular": 0.3}'; do
  for sky in 0.2 0; do
    body='{"material": {"metal": "au"}, "roughness": '"$roughness"',
      "object": {"type": "cylinder", "radius": 33, "height": 115, "center": [0, 0, 0], "axis": [0, 0, 1]},
      "camera": {"projection": "perspective", "position": [0, -300, 60], "look_at": [0, 0, 0],
                 "up": [0, 0, 1], "fov_deg": 30, "width": 256, "height": 256},
      "lights": [{"type": "directional", "direction": [0.3, -1, 0.5], "irradiance": 1}],
      "ambient": {"radiance": '"$sky"', "illuminant": "D65"}}'
    echo "roughness $roughness, sky $sky:"
    curl -s -o /dev/null -D - -H 'content-type: application/json' -d "$body" "$url/v1/render?format=npy" \
      | sed -n 's/^[Xx]-[Gg]lint-[Pp]lan: //p; s/^HTTP\/[0-9.]* \([0-9]*\).*/  status \1/p'
  done
done
