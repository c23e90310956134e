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
#   scripts/slurm-eval.sh submit [OUT] [-- SBATCH_OPTION...]
#                                        build once, submit the array and the dependent merge
#   scripts/slurm-eval.sh merge [OUT]    merge OUT/shard-1..n into OUT (what the merge job runs)
#   scripts/slurm-eval.sh local [OUT]    every task here one after another, then the merge
#   sbatch scripts/slurm-eval.sh [OUT]   the array alone, as the #SBATCH header above says
#                                        (n = 8; sbatch's own options override the header)
#
# submit asks for its resources on the sbatch command line, which overrides the #SBATCH header,
# from the environment: CPUS_PER_TASK (4) cores and MEM (8G) memory per array task, TIME
# (24:00:00) per job, PARTITION (unset: the cluster's default partition). The merge job gets
# the same, but at most 2 cores. Ask for no more than a node of the partition has, or the array
# pends for ever (reason PartitionConfig). Every SBATCH_OPTION after `--` goes as it is to both
# sbatch calls, after the script's own options, so it may also override them, e.g.
#   CPUS_PER_TASK=2 MEM=4G TIME=2:00:00 scripts/slurm-eval.sh submit runs/paper -- --qos=short
# submit writes the jobs' Slurm output files into LOGS (default: the repository root).
#
# OUT and LOGS are relative to the repository root. Environment (the same for every task, passed
# on by sbatch): TASKS (8), SEEDS (10), EPISODES (the learner's default), ALGOS (all),
# WORLDS ("simple.ron complex.ron"), ROVER_SIM (the built binary).
set -euo pipefail
script="$(realpath "$0")"
# Under sbatch the script runs from a spool copy: the repository is where it was submitted.
cd "${SLURM_SUBMIT_DIR:-$(dirname "$0")/..}"

usage() { sed -n '9,31p' "$script" | sed 's/^# \{0,1\}//'; }
mode=task
case "${1:-}" in
submit | merge | local | task) mode="$1"; shift ;;
-h | --help) usage; exit 0 ;;
-*) echo "slurm-eval.sh: unknown option: $1 (see --help)" >&2; exit 2 ;;
esac
out=runs/paper
if [[ $# -gt 0 && "$1" != -- ]]; then out="$1"; shift; fi
# An empty OUT would put the shards at /shard-k; a dash is an option given in the wrong place.
case "$out" in
"") echo "slurm-eval.sh: OUT is empty (give a folder, e.g. runs/paper)" >&2; exit 2 ;;
-*) echo "slurm-eval.sh: OUT '$out' looks like an option (see --help)" >&2; exit 2 ;;
esac
sbatch_extra=()
if [[ "${1:-}" == -- ]]; then
    shift
    sbatch_extra=("$@")
    [[ "$mode" == submit ]] || { echo "slurm-eval.sh: options after -- are for submit" >&2; exit 2; }
elif [[ $# -gt 0 ]]; then
    echo "slurm-eval.sh: unexpected argument: $1 (sbatch options go after --)" >&2
    exit 2
fi
tasks="${SLURM_ARRAY_TASK_COUNT:-${TASKS:-8}}"
if ! [[ "$tasks" =~ ^[1-9][0-9]{0,3}$ ]]; then
    echo "slurm-eval.sh: TASKS is a number of array tasks from 1 to 9999, not '$tasks'" >&2
    exit 2
fi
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

submit() {
    local cpus="${CPUS_PER_TASK:-4}" logs="${LOGS:+$LOGS/}"
    if ! [[ "$cpus" =~ ^[1-9][0-9]*$ ]]; then
        echo "slurm-eval.sh: CPUS_PER_TASK is a number of cores, not '$cpus'" >&2
        exit 2
    fi
    # The header's resources, overridden from the environment (both jobs get them explicitly).
    local common=(--mem="${MEM:-8G}" --time="${TIME:-24:00:00}")
    [[ -n "${PARTITION:-}" ]] && common+=(--partition="$PARTITION")
    common+=(--export="ALL,ROVER_SIM=$binary,TASKS=$tasks")
    mkdir -p "$out" ${logs:+"$logs"}
    local array merge_job
    array=$(sbatch --parsable --job-name=rover-eval --array="1-$tasks" --cpus-per-task="$cpus" \
        --output="${logs}slurm-%x-%A_%a.out" "${common[@]}" "${sbatch_extra[@]}" \
        "$script" task "$out")
    array="${array%%;*}"
    merge_job=$(sbatch --parsable --job-name=rover-eval-merge --dependency="afterok:$array" \
        --cpus-per-task="$((cpus < 2 ? cpus : 2))" --output="${logs}slurm-%x-%j.out" \
        "${common[@]}" "${sbatch_extra[@]}" --wrap="$(printf '%q merge %q' "$script" "$out")")
    merge_job="${merge_job%%;*}"
    echo "array job $array: tasks 1-$tasks (--cpus-per-task=$cpus) into $out/shard-1..$tasks"
    echo "merge job $merge_job: into $out once every task has succeeded"
}

case "$mode" in
submit)
    build
    submit
    ;;
task)
    if [[ -z "${SLURM_ARRAY_TASK_ID:-}" ]]; then
        echo "slurm-eval.sh: task mode runs as a Slurm array task; here, use submit or local (see --help)" >&2
        exit 2
    fi
    run_task "$SLURM_ARRAY_TASK_ID"
    ;;
merge) merge ;;
local)
    build
    for k in $(seq 1 "$tasks"); do run_task "$k"; done
    merge
    ;;
esac
