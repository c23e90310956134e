#!/usr/bin/env bash
# Times an older commit of rover-sim (default 774e2b4, the release before the faster learner)
# and the working tree on the same training runs, alternating the two binaries run by run on
# the same machine, and prints environment steps per second with learning and their ratio.
#
#   scripts/side-by-side.sh [BASELINE]
#
# Both binaries train the same configuration: the baseline's own defaults for each planner,
# read back from its run folder's config.json and passed to the new binary with --set, so a
# change of defaults does not change the work being timed. Steps are counted from each run's
# episodes.csv. Environment: WORLD (complex.ron), ALGOS ("dqn iddqn"), SEEDS ("1 2 3"),
# OUT (target/side-by-side). The baseline is built in a git worktree under OUT, sharing this
# checkout's cargo target folder so that only rover-sim itself is compiled twice.
set -euo pipefail
cd "$(dirname "$0")/.."
root="$PWD"
baseline="${1:-774e2b4}"
world="${WORLD:-complex.ron}"
out="${OUT:-target/side-by-side}"
target="${CARGO_TARGET_DIR:-$root/target}"
mkdir -p "$out"
out="$(cd "$out" && pwd)"

tree="$out/src-$baseline"
if [[ ! -d "$tree" ]]; then
    git worktree add --detach "$tree" "$baseline" >/dev/null
fi
echo "building $baseline ..." >&2
(cd "$tree" && CARGO_TARGET_DIR="$target" cargo build --release --quiet)
cp "$target/release/rover-sim" "$out/rover-sim-$baseline"
echo "building the working tree ..." >&2
cargo build --release --quiet
cp "$target/release/rover-sim" "$out/rover-sim-new"
if cmp -s "$out/rover-sim-$baseline" "$out/rover-sim-new"; then
    echo "error: the two binaries are the same file; is $baseline the working tree?" >&2
    exit 1
fi

# One training run; prints "seconds steps optimal".
run() {
    local bin="$1" algo="$2" seed="$3" dir="$4"
    shift 4
    rm -rf "$dir"
    "$bin" train --world "$world" --algo "$algo" --seed "$seed" --out "$dir" --json "$@" \
        >"$dir.json"
    python3 - "$dir" <<'EOF'
import csv, glob, json, sys
d = sys.argv[1]
planner = json.load(open(d + ".json"))["planner"]
steps = sum(int(r["steps"]) for r in csv.DictReader(open(glob.glob(d + "/*/episodes.csv")[0])))
print(planner["train_seconds"], steps, str(planner["optimal"]).lower())
EOF
}

# The baseline's config as --set flags for the new binary (every field, as JSON). A field the
# baseline did not have gets the value that does what the baseline did: no stopping rule (it
# ran its whole budget), every episode from the start, no step cut, the network at the end.
config_flags() {
    python3 - "$1" <<'EOF'
import glob, json, sys
config = json.load(open(glob.glob(sys.argv[1] + "/*/config.json")[0]))
config.setdefault("stop_when_stable", 0)
config.setdefault("exploring_starts", 0)
config.setdefault("max_episode_steps", 0)
config.setdefault("keep_best", False)
for key, value in config.items():
    if key != "algo":
        print(f"--set={key}={json.dumps(value)}")
EOF
}

printf '| planner | seed | %s steps | %s s | %s steps/s | new steps | new s | new steps/s | ratio |\n' \
    "$baseline" "$baseline" "$baseline"
echo "|---|---|---|---|---|---|---|---|---|"
for algo in ${ALGOS:-dqn iddqn}; do
    old_total=(0 0) new_total=(0 0)
    for seed in ${SEEDS:-1 2 3}; do
        read -r old_s old_n _ < <(run "$out/rover-sim-$baseline" "$algo" "$seed" "$out/run-old")
        mapfile -t flags < <(config_flags "$out/run-old")
        read -r new_s new_n _ < <(run "$out/rover-sim-new" "$algo" "$seed" "$out/run-new" "${flags[@]}")
        python3 -c "
a, s = '$algo', '$seed'
os_, on, ns, nn = $old_s, $old_n, $new_s, $new_n
print(f'| {a} | {s} | {on} | {os_:.2f} | {on/os_:.0f} | {nn} | {ns:.2f} | {nn/ns:.0f} | {(nn/ns)/(on/os_):.2f}x |')"
        old_total=("$(python3 -c "print(${old_total[0]} + $old_s)")" "$((old_total[1] + old_n))")
        new_total=("$(python3 -c "print(${new_total[0]} + $new_s)")" "$((new_total[1] + new_n))")
    done
    python3 -c "
os_, on, ns, nn = ${old_total[0]}, ${old_total[1]}, ${new_total[0]}, ${new_total[1]}
print(f'| **$algo, all seeds** | | {on} | {os_:.2f} | {on/os_:.0f} | {nn} | {ns:.2f} | {nn/ns:.0f} | **{(nn/ns)/(on/os_):.2f}x** |')"
done
