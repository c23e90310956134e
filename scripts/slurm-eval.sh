#!/usr/bin/env bash
#SBATCH --job-name=rover-eval
#SBATCH --array=1-8
#SBATCH --cpus-per-task=4
#SBATCH --mem=8G
#SBATCH --time=24:00:00
#SBATCH --output=slurm-%x-%A_%a.out
#
# The paper's sweep (8 planners x simple + complex x 10 seeds) as a Slurm array job: array task
# k of n runs `rover-sim eval --shard k/n` into OUT/shard-k, and a merge job that starts once
# every task has succeeded writes the files of one unsharded run into OUT (default runs/paper).
#
#   scripts/slurm-eval.sh submit [OUT]   build once, submit the array and the dependent merge
#   scripts/slurm-eval.sh merge [OUT]    merge OUT/shard-1..n into OUT (what the merge job runs)
#   scripts/slurm-eval.sh local [OUT]    every task here one after another, then the merge
#   sbatch scripts/slurm-eval.sh [OUT]   the array alone (#SBATCH header above; n = 8)
#
# OUT is relative to the repository root. Environment (the same for every task, passed on by sbatch):
# TASKS (8), SEEDS (10), EPISODES (the learner's default), ALGOS (all),
# WORLDS ("simple.ron complex.ron"), ROVER_SIM (the built binary).
set -euo pipefail
script="$(realpath "$0")"
# Under sbatch the script runs from a spool copy: the repository is where it was submitted.
cd "${SLURM_SUBMIT_DIR:-$(dirname "$0")/..}"

mode=task
case "${1:-}" in submit | merge | local | task) mode="$1"; shift ;; esac
out="${1:-runs/paper}"
tasks="${SLURM_ARRAY_TASK_COUNT:-${TASKS:-8}}"
binary="${ROVER_SIM:-${CARGO_TARGET_DIR:-target}/release/rover-sim}"

build() {
    if [[ -z "${ROVER_SIM:-}" ]]; then cargo build --release --quiet; fi
    binary="$(realpath "$binary")"
}

run_task() { # k: one shard of the sweep, on the cores Slurm gave the task
    local k="$1"
    read -r -a worlds <<<"${WORLDS:-simple.ron complex.ron}"
    local flags=(--world "${worlds[@]}" --algo "${ALGOS:-all}" --seeds "${SEEDS:-10}"
        --shard "$k/$tasks" --out "$out/shard-$k"
        # A requeued (pre-empted) task keeps the runs it finished; same binary, same results.
        --resume)
    [[ -n "${EPISODES:-}" ]] && flags+=(--episodes "$EPISODES")
    [[ -n "${SLURM_CPUS_PER_TASK:-}" ]] && flags+=(--jobs "$SLURM_CPUS_PER_TASK")
    "$binary" eval "${flags[@]}"
}

merge() {
    local shards=()
    for k in $(seq 1 "$tasks"); do shards+=("$out/shard-$k"); done
    "$binary" eval merge "${shards[@]}" --out "$out"
}

case "$mode" in
submit)
    build
    mkdir -p "$out"
    array=$(sbatch --parsable --array="1-$tasks" --export="ALL,ROVER_SIM=$binary,TASKS=$tasks" \
        "$script" task "$out")
    sbatch --dependency="afterok:${array%%;*}" --job-name=rover-eval-merge --cpus-per-task=2 \
        --output="slurm-%x-%j.out" --export="ALL,ROVER_SIM=$binary,TASKS=$tasks" \
        --wrap="scripts/slurm-eval.sh merge '$out'"
    ;;
task) run_task "${SLURM_ARRAY_TASK_ID:?task mode runs as a Slurm array task (or use: local)}" ;;
merge) merge ;;
local)
    build
    for k in $(seq 1 "$tasks"); do run_task "$k"; done
    merge
    ;;
esac
