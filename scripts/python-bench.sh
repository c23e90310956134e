#!/usr/bin/env bash
# Times rover-sim's Python environments beside MiniGrid and IR-SIM, side by side in one run
# (random actions from Python, no rendering), and writes the table to
# docs/benchmarks/DATE-python.md. Installs the package, minigrid and ir-sim into .venv-bench.
#   scripts/python-bench.sh [SECONDS_PER_ROW]
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${1:-3}"
python3 -m venv .venv-bench
.venv-bench/bin/pip install --quiet --disable-pip-version-check ./python minigrid==3.3.0 ir-sim==2.12.0
out="docs/benchmarks/$(date -u +%F)-python.md"
{
  echo "# Python environments beside MiniGrid and IR-SIM ($(date -u +%F))"
  echo
  echo "\`scripts/python-bench.sh $seconds\` at $(git rev-parse --short HEAD)."
  echo
  .venv-bench/bin/python scripts/python-bench/bench.py "$seconds"
} > "$out.tmp"
mv "$out.tmp" "$out"
echo "wrote $out" >&2
