#!/usr/bin/env bash
# Mutation testing of the model core and the colorimetry with cargo-mutants:
# small bugs are injected one at a time into the files named below and the
# unit tests (`cargo test --lib`, the tests next to the math) are rerun; a
# mutant the tests do not catch is "missed". Too slow for .ci/run (about 7 s a
# mutant, 2,700 mutants in src/model and src/color), so it runs in shards that
# can go in the background and are merged afterwards. docs/testing.md records
# the results and the mutants judged equivalent.
#
#   scripts/mutants.sh install                 cargo-mutants, pinned
#   scripts/mutants.sh run K N [FILE...]       shard K of N (0-based) into mutants.out/shard-K
#   scripts/mutants.sh rerun K N LIST          shard K of N of the mutants named in LIST,
#                                              one name a line as `cargo mutants --list`
#                                              prints it, into mutants.out/rerun-K
#                                              ($RERUN_NAME-K with RERUN_NAME set)
#   scripts/mutants.sh sample EVERY FILE...    a systematic sample: of each FILE's mutants in
#                                              `cargo mutants --list` order, those whose 0-based
#                                              position is 3 mod EVERY, one name a line (a LIST
#                                              for rerun)
#   scripts/mutants.sh merge [DIRS]            caught / missed / timeout / unviable per file
#                                              of mutants.out/DIRS (default shard-*)
#   scripts/mutants.sh missed [DIRS]           every missed mutant of those runs
#
# With TESTS=NAME set, run and rerun run only the unit tests whose names
# contain NAME (`cargo test --lib NAME`): for a new file whose own tests are
# the ones that must catch its mutants, when the whole unit suite is slow.
#
# FILE defaults to every file of src/model and src/color. Example, two shards
# in the background on a 2-core machine, then the summary:
#   scripts/mutants.sh run 0 2 & scripts/mutants.sh run 1 2 & wait; scripts/mutants.sh merge
set -euo pipefail
cd "$(dirname "$0")/.."

# 27.x needs Rust ≥ 1.88.
VERSION=27.0.0
OUT=mutants.out

install() {
  if ! cargo mutants --version 2>/dev/null | grep -qx "cargo-mutants $VERSION"; then
    cargo install --locked "cargo-mutants@$VERSION"
  fi
}

case "${1:-}" in
  install)
    install
    ;;
  run)
    [ $# -ge 3 ] || { echo "usage: $0 run K N [FILE...]" >&2; exit 2; }
    install
    k=$2 n=$3
    shift 3
    files=("$@")
    [ ${#files[@]} -gt 0 ] || files=(src/model/*.rs src/color/*.rs)
    args=()
    for f in "${files[@]}"; do args+=(--file "$f"); done
    mkdir -p "$OUT"
    # Each shard builds in its own copy of the tree. --cargo-arg=--lib goes to
    # the build as well as the test: with it a mutant's build recompiles the
    # unit-test binary only, not every integration test, bench and example that
    # links the library (5 s against 50 s a mutant here). Round-robin, so that
    # a file of slow mutants (timeouts) is spread over the shards instead of
    # holding one; 60 s is a dozen times the unit tests' own time.
    cargo mutants --no-shuffle --profile mutants --shard "$k/$n" "${args[@]}" \
      --output "$OUT/shard-$k" --sharding round-robin --timeout 60 --build-timeout 600 --cargo-arg=--lib \
      ${TESTS:+-- "$TESTS"} \
      || true   # cargo-mutants exits non-zero when a mutant is missed
    ;;
  rerun)
    [ $# -eq 4 ] || { echo "usage: $0 rerun K N LIST" >&2; exit 2; }
    install
    k=$2 n=$3 list=$4
    # One exact --re per name (the regex crate's metacharacters escaped), and
    # --file for each file named, so that only the listed mutants are made.
    args=()
    while read -r f; do args+=(--file "$f"); done < <(cut -d: -f1 "$list" | sort -u)
    while IFS= read -r name; do
      [ -n "$name" ] || continue
      args+=(--re "^$(printf '%s' "$name" | sed 's/[][\\.+*?(){}|^$]/\\&/g')\$")
    done < "$list"
    mkdir -p "$OUT"
    cargo mutants --no-shuffle --profile mutants --shard "$k/$n" "${args[@]}" \
      --output "$OUT/${RERUN_NAME:-rerun}-$k" --sharding round-robin --timeout 60 --build-timeout 600 --cargo-arg=--lib \
      ${TESTS:+-- "$TESTS"} \
      || true
    ;;
  sample)
    [ $# -ge 3 ] || { echo "usage: $0 sample EVERY FILE..." >&2; exit 2; }
    install
    every=$2
    shift 2
    args=()
    for f in "$@"; do args+=(--file "$f"); done
    # Per file, so that every file is sampled however few mutants it has.
    cargo mutants --list "${args[@]}" \
      | awk -F: -v every="$every" '{ if ((n[$1]++) % every == 3 % every) print }'
    ;;
  merge)
    dirs=${2:-shard-*}
    printf '%-32s %7s %7s %7s %8s %7s\n' file caught missed timeout unviable total
    # shellcheck disable=SC2086 # $dirs is a glob
    cat "$OUT"/$dirs/mutants.out/{caught,missed,timeout,unviable}.txt 2>/dev/null \
      | cut -d: -f1 | sort -u | while read -r f; do
        # shellcheck disable=SC2086
        count() { cat "$OUT"/$dirs/mutants.out/"$1".txt 2>/dev/null | grep -c "^$f:" || true; }
        c=$(count caught) m=$(count missed) t=$(count timeout) u=$(count unviable)
        printf '%-32s %7d %7d %7d %8d %7d\n' "$f" "$c" "$m" "$t" "$u" $((c + m + t + u))
      done
    ;;
  missed)
    dirs=${2:-shard-*}
    # shellcheck disable=SC2086
    cat "$OUT"/$dirs/mutants.out/missed.txt 2>/dev/null | sort -t: -k1,1 -k2,2n
    ;;
  *)
    sed -n '2,30p' "$0"
    exit 2
    ;;
esac
