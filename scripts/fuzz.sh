#!/usr/bin/env bash
# Fuzzes every loader of untrusted input for MINUTES minutes (default 30): the world loader
# (raw bytes, mutated bundled worlds, generated worlds), the policy loader, `--set` values (one
# world and world sets), `--nav` values and the drive they give, world-set names, and
# the run-folder readers, as the proptest targets of tests/fuzz.rs. Each round runs every
# target with CASES fresh random inputs (default 2000; proptest seeds each round anew) and
# stops at the first failure, printing the failing input. At the end it prints the rounds,
# the inputs tried and the minutes spent.
#
#   scripts/fuzz.sh [MINUTES]
#   CASES=500 scripts/fuzz.sh 5
set -euo pipefail
cd "$(dirname "$0")/.."

minutes="${1:-30}"
cases="${CASES:-2000}"
targets=9
# Built once: the rounds run this binary, so editing the sources meanwhile changes nothing.
binary=$(cargo test --release --test fuzz --no-run --message-format=json 2>/dev/null |
    python3 -c 'import json, sys
for line in sys.stdin:
    m = json.loads(line)
    if m.get("reason") == "compiler-artifact" and m["target"]["name"] == "fuzz" and m.get("executable"):
        print(m["executable"])')
[[ -x "$binary" ]] || { echo "fuzz: cannot build tests/fuzz.rs" >&2; exit 1; }
# A private copy: a rebuild or `cargo clean` during the run cannot take it away.
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cp "$binary" "$work/fuzz"
binary="$work/fuzz"
log="$work/round.log"
start=$(date +%s)
deadline=$((start + minutes * 60))
rounds=0
while (($(date +%s) < deadline)); do
    if ! FUZZ_CASES="$cases" "$binary" --quiet >"$log" 2>&1; then
        cat "$log"
        echo "fuzz: FAILED in round $((rounds + 1)) after $(($(date +%s) - start)) s" >&2
        exit 1
    fi
    rounds=$((rounds + 1))
    echo "fuzz: round $rounds passed ($((rounds * cases * targets)) inputs, $(($(date +%s) - start)) s)"
done
elapsed=$(($(date +%s) - start))
echo "fuzz: $rounds rounds, $((rounds * cases * targets)) inputs in $((elapsed / 60)) min $((elapsed % 60)) s, no failure"
