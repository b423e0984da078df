# Sourced by the benchmark scripts (run from the repository root).
#
# start_server PORT [NAME=VALUE ...]: builds the release binary and starts
# `glint serve` on 127.0.0.1:PORT with the given extra environment, killed
# when the script exits; its process id is in $server.
start_server() {
  local port=$1
  shift
  cargo build --release --quiet
  env "$@" RUST_LOG=warn ./target/release/glint serve --bind "127.0.0.1:$port" &
  server=$!
  trap 'kill $server' EXIT
  for _ in $(seq 50); do curl -sf "127.0.0.1:$port/healthz" >/dev/null && break; sleep 0.1; done
}

# color_lua: writes the wrk script of the one-geometry /v1/color request of
# BENCHMARKS.md (default grid) to a temporary file and prints its path. The
# body is glint::bench::COLOR_REQUEST (a unit test holds the two together).
color_lua() {
  local lua
  lua=$(mktemp)
  cat > "$lua" <<'LUA'
wrk.method = "POST"
wrk.headers["Content-Type"] = "application/json"
wrk.body = '{"material": {"metal": "al"}, "roughness": {"m_parallel": 0.1, "m_perpendicular": 0.2}, "varnish": {"index": 1.5}, "geometry": [{"incidence_deg": 45, "observation_deg": 40}]}'
LUA
  echo "$lua"
}
