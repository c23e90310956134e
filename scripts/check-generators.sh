#!/usr/bin/env bash
# Checks N seeds of every generator (default 1000 each, from seed 0): the world prints the
# same bytes twice, loads, and its grid is solvable with start and goal at least the grid's
# width (30 moves) apart. The default tests check a smaller sample (src/generate/mod.rs).
#
# Settings (environment):
#   N          seeds per kind                  (default: 1000)
#   FROM       first seed                      (default: 0)
#   KINDS      the kinds, space-separated      (default: all)
#   ROVER_SIM  the rover-sim binary            (default: built here)
set -euo pipefail
cd "$(dirname "$0")/.."

N=${N:-1000}
FROM=${FROM:-0}
if [ -z "${ROVER_SIM:-}" ]; then
  cargo build --release --quiet
  target_dir=$(cargo metadata --format-version 1 --no-deps |
    sed -n 's/.*"target_directory":"\([^"]*\)".*/\1/p')
  ROVER_SIM="$target_dir/release/rover-sim"
fi
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

failures=0
kinds=${KINDS:-rocks orchard maze rooms u-traps serpentine corridor open dense slalom rings mixed}
for kind in $kinds; do
  for seed in $(seq "$FROM" $((FROM + N - 1))); do
    "$ROVER_SIM" gen "$kind" --seed "$seed" --out "$work/a.ron" 2>/dev/null
    "$ROVER_SIM" gen "$kind" --seed "$seed" > "$work/b.ron"
    if ! cmp -s "$work/a.ron" "$work/b.ron"; then
      echo "$kind $seed: two runs gave different bytes"; failures=$((failures + 1)); continue
    fi
    moves=$("$ROVER_SIM" grid --world "$work/a.ron" --json |
      sed -n 's/.*"shortest_path":\([0-9]*\).*/\1/p')
    if [ -z "$moves" ] || [ "$moves" -lt 30 ]; then
      echo "$kind $seed: shortest path '${moves}' (want at least 30)"; failures=$((failures + 1))
    fi
  done
  echo "$kind: $N seeds from $FROM checked"
done
if [ "$failures" -gt 0 ]; then
  echo "$failures failures"; exit 1
fi
echo "all $(( $(echo $kinds | wc -w) * N )) worlds: deterministic, valid, solvable, start and goal at least 30 moves apart"
