#!/usr/bin/env bash
# Times rover-sim's Python environments beside MiniGrid and IR-SIM, side by side in one run
# (random actions drawn beforehand, no rendering; rows take turns over several rounds), and writes the table to
# docs/benchmarks/DATE-python.md. Installs the package, minigrid and ir-sim into .venv-bench.
#   scripts/python-bench.sh [SECONDS_PER_ROW [ROUNDS]]
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${1:-1}"
rounds="${2:-5}"
python3 -m venv .venv-bench
.venv-bench/bin/pip install --quiet --disable-pip-version-check ./python minigrid==3.3.0 ir-sim==2.12.0
out="docs/benchmarks/$(date -u +%F)-python.md"
{
  echo "# Python environments beside MiniGrid and IR-SIM ($(date -u +%F))"
  echo
  echo "\`scripts/python-bench.sh $seconds $rounds\` at $(git rev-parse --short HEAD)."
  echo
  .venv-bench/bin/python scripts/python-bench/bench.py "$seconds" "$rounds"
} > "$out.tmp"
mv "$out.tmp" "$out"
echo "wrote $out" >&2
