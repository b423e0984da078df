#!/usr/bin/env bash
# The figures of BENCHMARKS.md §"A render's sky", against a running
# `glint serve` (release build); prints each render's plan (compute_ms,
# ambient: integrals, evaluations, nodes).
#
# * default: a 256 × 256 gold can under one directional light and a sky of
#   radiance 0.2 (D65), for four roughnesses, each with and without the sky.
#   The last roughness is over the default work limit: start the server with
#   --work-per-thread-second 1e9 to time it, or expect a 413.
# * `smooth`: the sky's table alone over smoother and smoother isotropic gold
#   (m = 0.3 down to 10⁻⁶), on a 32 × 32 sphere; needs a larger work limit
#   (--work-per-thread-second 1e12).
#
#   cargo run --release -- serve --work-per-thread-second 1e9 &
#   benches/sky_table.sh [URL] [smooth]
set -euo pipefail
url=${1:-http://127.0.0.1:8080}
plan() {
  curl -s -o /dev/null -D - -H 'content-type: application/json' -d "$1" "$url/v1/render?format=npy" \
    | sed -n 's/^[Xx]-[Gg]lint-[Pp]lan: //p; s/^HTTP\/[0-9.]* \([0-9]*\).*/  status \1/p'
}
if [ "${2:-}" = smooth ]; then
  for m in 0.3 0.1 0.03 0.01 0.003 0.001 0.0003 0.0001 0.00001 0.000001; do
    echo "m $m:"
    plan '{"material": {"metal": "au"}, "roughness": {"m": '"$m"'},
      "object": {"type": "sphere", "radius": 10, "center": [0, 0, 0]},
      "camera": {"projection": "orthographic", "position": [0, -100, 0], "look_at": [0, 0, 0],
                 "up": [0, 0, 1], "width": 32, "height": 32, "ortho_height": 25},
      "lights": [{"type": "directional", "direction": [0.3, -1, 0.5], "irradiance": 1}],
      "ambient": {"radiance": 0.2, "illuminant": "D65"}}'
  done
  exit 0
fi
for roughness in '{"m": 0.1}' \
                 '{"m_parallel": 0.08, "m_perpendicular": 0.2}' \
                 '{"m_parallel": 0.04, "m_perpendicular": 0.25}' \
                 '{"m_parallel": 0.02, "m_perpendicular": 0.3}'; do
  for sky in 0.2 0; do
    echo "roughness $roughness, sky $sky:"
    plan '{"material": {"metal": "au"}, "roughness": '"$roughness"',
      "object": {"type": "cylinder", "radius": 33, "height": 115, "center": [0, 0, 0], "axis": [0, 0, 1]},
      "camera": {"projection": "perspective", "position": [0, -300, 60], "look_at": [0, 0, 0],
                 "up": [0, 0, 1], "fov_deg": 30, "width": 256, "height": 256},
      "lights": [{"type": "directional", "direction": [0.3, -1, 0.5], "irradiance": 1}],
      "ambient": {"radiance": '"$sky"', "illuminant": "D65"}}'
  done
done
