#!/usr/bin/env bash
# End-to-end check of scripts/slurm-eval.sh on a real Slurm: starts a one-node cluster on this
# machine, submits a small sweep with `slurm-eval.sh submit` (2 array tasks and the merge job),
# runs the same sweep unsharded, and checks that the merged results.json holds the same runs
# with the same figures (wall times aside). Exits non-zero on any difference.
#
#   scripts/test-slurm.sh
#
# It does not build: ROVER_SIM is the binary to test (default target/release/rover-sim).
# Needs root (it installs Debian's slurm-wlm and munge with apt-get when they are missing, and
# runs slurmd, which starts the jobs). Without root, or without Slurm and apt-get, it fails,
# or prints why and exits 0 when SLURM_TEST_OPTIONAL=1. SLURM_TEST_TIMEOUT (600) is how many
# seconds the Slurm jobs get; SLURM_TEST_KEEP=1 keeps the temporary folder after a pass (it is
# always kept after a failure).
#
# The cluster is private to the run: its own munged (own key and socket), slurmctld and slurmd
# on free ports, every config, state, spool, log and pid file in one temporary folder that
# SLURM_CONF points to; a system Slurm or munge, if any, is left alone. On exit, also on failure
# or Ctrl-C, the test cancels its jobs and stops the daemons it started, by their pids.
set -euo pipefail
started=$SECONDS
# ROVER_SIM as given is relative to where the test was started; the default to the repository.
binary="${ROVER_SIM:+$(realpath -m -- "$ROVER_SIM")}"
cd "$(dirname "$0")/.."
binary="${binary:-target/release/rover-sim}"

say() { echo "test-slurm: $*"; }
cannot_run() {
    if [[ "${SLURM_TEST_OPTIONAL:-}" == 1 ]]; then
        say "SKIPPED: $*"
        exit 0
    fi
    say "cannot run: $* (SLURM_TEST_OPTIONAL=1 skips instead)" >&2
    exit 1
}

[[ -x "$binary" ]] || { say "no rover-sim at $binary: build it or set ROVER_SIM" >&2; exit 1; }
binary="$(realpath "$binary")"
[[ "$(id -u)" == 0 ]] || cannot_run "needs root (apt-get install, and slurmd to start the jobs)"

# The sweep: 1 world x 2 planners x 2 seeds in 2 array tasks.
world=tiny.ron algos=dqn,ddqn seeds=2 episodes=30 tasks=2
timeout="${SLURM_TEST_TIMEOUT:-600}"

install_seconds=
if ! command -v slurmctld >/dev/null || ! command -v slurmd >/dev/null ||
    ! command -v sbatch >/dev/null || ! command -v munged >/dev/null; then
    command -v apt-get >/dev/null || cannot_run "Slurm is not installed and there is no apt-get"
    say "installing slurm-wlm and munge with apt-get"
    t=$SECONDS
    apt_log="$(mktemp)"
    if ! { apt-get update -qq &&
        DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends \
            slurm-wlm munge; } >"$apt_log" 2>&1; then
        cat "$apt_log" >&2
        say "FAILED: apt-get could not install slurm-wlm and munge" >&2
        exit 1
    fi
    rm -f "$apt_log"
    install_seconds=$((SECONDS - t))
    say "installed in $install_seconds s"
fi

tmp="$(mktemp -d /tmp/rover-slurm-test.XXXXXX)"
# munged wants every folder above its socket searchable by everyone.
chmod 755 "$tmp"
mkdir -p "$tmp"/{munge,state,spool,log,run,jobs}
export SLURM_CONF="$tmp/slurm.conf"
# Every daemon and job of this cluster carries this variable: how leftovers are found.
marker="ROVER_SLURM_TEST=$tmp"
daemons=() # "name pid"

# The pids of the processes but this shell whose environment holds $marker.
leftovers() {
    local p entries entry
    for p in /proc/[0-9]*; do
        [[ "${p#/proc/}" == "$$" ]] && continue
        mapfile -d '' entries 2>/dev/null <"$p/environ" || continue
        for entry in "${entries[@]}"; do
            if [[ "$entry" == "$marker" ]]; then
                echo "${p#/proc/}"
                break
            fi
        done
    done
}

stop() { # pid...: TERM, up to 15 s to exit, then KILL
    local pid i
    for pid in "$@"; do kill -TERM "$pid" 2>/dev/null || true; done
    for pid in "$@"; do
        for ((i = 0; i < 30; i++)); do
            kill -0 "$pid" 2>/dev/null || break
            sleep 0.5
        done
        if kill -0 "$pid" 2>/dev/null; then
            say "pid $pid did not stop on TERM: KILL" >&2
            kill -KILL "$pid" 2>/dev/null || true
        fi
    done
}

cleanup() {
    local rc=$? i pid pids=()
    set +e
    if [[ ${#daemons[@]} -gt 0 ]]; then
        # Jobs first: their processes outlive slurmd.
        scancel --quiet --user=root 2>/dev/null
        for ((i = 0; i < 30; i++)); do
            [[ -z "$(squeue -h -t PENDING,RUNNING,COMPLETING,SUSPENDED 2>/dev/null)" ]] && break
            sleep 0.5
        done
        # Stop in reverse order of start: slurmd, slurmctld, munged.
        for ((i = ${#daemons[@]} - 1; i >= 0; i--)); do
            read -r _ pid <<<"${daemons[i]}"
            stop "$pid"
            wait "$pid" 2>/dev/null || true
        done
    fi
    mapfile -t pids < <(leftovers)
    if [[ ${#pids[@]} -gt 0 ]]; then
        say "left over, stopping: $(ps -o pid=,args= -p "$(IFS=,; echo "${pids[*]}")" | tr '\n' ';')" >&2
        stop "${pids[@]}"
        [[ $rc == 0 ]] && rc=1
    fi
    if [[ $rc == 0 && "${SLURM_TEST_KEEP:-}" != 1 ]]; then
        rm -rf "$tmp"
    else
        say "kept $tmp (logs in $tmp/log and $tmp/jobs)"
    fi
    say "took $((SECONDS - started)) s in all${install_seconds:+ (apt-get install: $install_seconds s)}"
    exit "$rc"
}
trap cleanup EXIT
trap 'exit 130' INT
trap 'exit 143' TERM

fail() {
    say "FAILED: $*" >&2
    local f
    for f in "$tmp"/jobs/*.out; do
        [[ -e "$f" ]] && { echo "--- $f"; tail -n 30 "$f"; }
    done >&2
    for f in "$tmp"/log/*; do
        [[ -e "$f" ]] && { echo "--- $f"; tail -n 15 "$f"; }
    done >&2
    exit 1
}

wait_for() { # seconds what command...: until the command succeeds
    local seconds="$1" what="$2" i
    shift 2
    for ((i = 0; i < seconds * 2; i++)); do
        "$@" >/dev/null 2>&1 && return 0
        sleep 0.5
    done
    fail "$what not up after $seconds s"
}

# --- the cluster
t=$SECONDS
host="$(hostname -s)"
# This machine's real cores and memory, as slurmd sees them.
node="$(slurmd -C 2>/dev/null | sed -n 's/^NodeName=[^ ]* //p')"
if [[ "$node" != *CPUs=* ]]; then
    node="CPUs=$(nproc) RealMemory=$(free -m | awk '/^Mem:/ { print $2 }')"
fi
read -r ctld_port slurmd_port < <(python3 -c '
import socket
s = [socket.socket() for _ in range(2)]
for x in s:
    x.bind(("127.0.0.1", 0))
print(*(x.getsockname()[1] for x in s))')

if command -v mungekey >/dev/null; then
    mungekey --create --keyfile="$tmp/munge/munge.key"
else
    dd if=/dev/urandom of="$tmp/munge/munge.key" bs=1024 count=1 status=none
fi
chmod 600 "$tmp/munge/munge.key"
socket="$tmp/munge/munge.socket"

cat >"$SLURM_CONF" <<EOF
# A one-node cluster for scripts/test-slurm.sh.
ClusterName=rover-test
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$socket
StateSaveLocation=$tmp/state
SlurmdSpoolDir=$tmp/spool
SlurmctldPidFile=$tmp/run/slurmctld.pid
SlurmdPidFile=$tmp/run/slurmd.pid
SlurmctldLogFile=$tmp/log/slurmctld.log
SlurmdLogFile=$tmp/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
MpiDefault=none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core_Memory
ReturnToService=2
# Finished jobs stay visible to scontrol (there is no accounting database for sacct).
MinJobAge=3600
MailProg=/bin/true
NodeName=$host NodeAddr=127.0.0.1 $node State=UNKNOWN
PartitionName=test Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF

env "$marker" munged --foreground --key-file="$tmp/munge/munge.key" --socket="$socket" \
    --pid-file="$tmp/run/munged.pid" \
    --seed-file="$tmp/munge/munged.seed" >"$tmp/log/munged.out" 2>&1 &
daemons+=("munged $!")
wait_for 10 munged munge --socket="$socket" --no-input
env "$marker" slurmctld -D -i >"$tmp/log/slurmctld.out" 2>&1 &
daemons+=("slurmctld $!")
wait_for 30 slurmctld sinfo -h
env "$marker" slurmd -D -N "$host" >"$tmp/log/slurmd.out" 2>&1 &
daemons+=("slurmd $!")
node_idle() { [[ "$(sinfo -h -n "$host" -o %T)" == idle ]]; }
wait_for 60 "the node ($node)" node_idle
cluster_seconds=$((SECONDS - t))
say "cluster up in $cluster_seconds s: node $host, $node"

# --- the sweep through the real script
t=$SECONDS
submitted="$(env "$marker" ROVER_SIM="$binary" WORLDS="$world" ALGOS="$algos" SEEDS="$seeds" \
    EPISODES="$episodes" TASKS="$tasks" CPUS_PER_TASK=1 MEM=256M TIME=0:10:00 \
    LOGS="$tmp/jobs" scripts/slurm-eval.sh submit "$tmp/sharded")" ||
    fail "slurm-eval.sh submit: $submitted"
echo "$submitted"
array="$(sed -n 's/^array job \([0-9]*\):.*/\1/p' <<<"$submitted")"
merge="$(sed -n 's/^merge job \([0-9]*\):.*/\1/p' <<<"$submitted")"
[[ -n "$array" && -n "$merge" ]] || fail "no job ids in what slurm-eval.sh submit printed"

# JobState and Reason of every job of the given id (one line per array task).
states() { scontrol -o show job "$1" 2>/dev/null | grep -o 'JobState=[A-Z_]* Reason=[^ ]*' || true; }
bad='JobState=(FAILED|CANCELLED|TIMEOUT|NODE_FAIL|OUT_OF_MEMORY|BOOT_FAIL|DEADLINE|PREEMPTED)'
never='Reason=(PartitionConfig|DependencyNeverSatisfied|BadConstraints)'
deadline=$((SECONDS + timeout))
while :; do
    merge_state="$(states "$merge")"
    array_states="$(states "$array")"
    [[ "$merge_state" == JobState=COMPLETED* ]] && break
    if [[ "$array_states $merge_state" =~ $bad || "$array_states $merge_state" =~ $never ]]; then
        fail "the jobs will not complete: $(tr '\n' ' ' <<<"array $array: $array_states; merge $merge: $merge_state")"
    fi
    ((SECONDS < deadline)) || fail "the jobs did not finish in $timeout s: $(squeue 2>&1)"
    sleep 2
done
slurm_seconds=$((SECONDS - t))
say "array job $array and merge job $merge completed in $slurm_seconds s"

# --- the same sweep unsharded
t=$SECONDS
"$binary" eval --world "$world" --algo "$algos" --seeds "$seeds" --episodes "$episodes" \
    --jobs 1 --out "$tmp/whole" >"$tmp/log/whole.out" 2>&1 || fail "unsharded eval: $(cat "$tmp/log/whole.out")"
whole_seconds=$((SECONDS - t))
say "unsharded eval in $whole_seconds s"

# --- same runs, same figures
python3 - "$tmp/sharded" "$tmp/whole" "$world" "$algos" "$seeds" <<'EOF' || fail "merged and unsharded results differ"
import json, os, sys

merged_dir, whole_dir, world, algos, seeds = sys.argv[1:]
# Wall-clock times differ from run to run; everything else is deterministic.
WALL = {"train_seconds", "wall_seconds"}


def strip(value):
    if isinstance(value, dict):
        return {k: strip(v) for k, v in value.items() if k not in WALL}
    if isinstance(value, list):
        return [strip(v) for v in value]
    return value


def differences(a, b, path="", out=None):
    out = [] if out is None else out
    if isinstance(a, dict) and isinstance(b, dict):
        for k in sorted(set(a) | set(b)):
            if k not in a or k not in b:
                out.append(f"{path}.{k}: only in {'unsharded' if k in b else 'merged'}")
            else:
                differences(a[k], b[k], f"{path}.{k}", out)
    elif isinstance(a, list) and isinstance(b, list) and len(a) == len(b):
        for i, (x, y) in enumerate(zip(a, b)):
            differences(x, y, f"{path}[{i}]", out)
    elif a != b:
        out.append(f"{path}: merged {json.dumps(a)[:200]} != unsharded {json.dumps(b)[:200]}")
    return out


def load(folder):
    with open(os.path.join(folder, "results.json")) as f:
        results = json.load(f)
    runs = {}
    for report in results["runs"]:
        key = (report["world"], report["planner"]["algo"], report["planner"]["seed"])
        if key in runs:
            sys.exit(f"{folder}: run {key} twice")
        runs[key] = strip(report)
    return strip(results["sweep"]), [r for r in runs], runs


merged_sweep, merged_order, merged = load(merged_dir)
whole_sweep, whole_order, whole = load(whole_dir)
name = os.path.splitext(world)[0]
expected = {(name, a, s) for a in algos.split(",") for s in range(1, int(seeds) + 1)}
problems = []
if set(whole) != expected:
    problems.append(f"unsharded runs {sorted(whole)} != the sweep's {sorted(expected)}")
if set(merged) != set(whole):
    problems.append(f"merged runs {sorted(merged)} != unsharded {sorted(whole)}")
elif merged_order != whole_order:
    problems.append(f"runs in another order: merged {merged_order}, unsharded {whole_order}")
problems += [f"sweep{d}" for d in differences(merged_sweep, whole_sweep)]
for key in sorted(set(merged) & set(whole)):
    problems += [f"run {key}{d}" for d in differences(merged[key], whole[key])]
    folder = "__".join(map(str, key))
    for parent in (merged_dir, whole_dir):
        if not os.path.isfile(os.path.join(parent, folder, "report.json")):
            problems.append(f"no {folder}/report.json in {parent}")
for p in problems:
    print("  " + p, file=sys.stderr)
if problems:
    sys.exit(1)
print(f"test-slurm: merged results.json = unsharded: {len(merged)} runs {sorted(merged)}")
EOF

say "passed (cluster start $cluster_seconds s, Slurm sweep $slurm_seconds s, unsharded eval $whole_seconds s)"
