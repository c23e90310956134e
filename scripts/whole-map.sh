#!/usr/bin/env bash
# The whole-map planner on the held-out sets: trained by RL (examples/whole_map.rs) on
# generated worlds (TRAIN, default mixed:0..500), scored on 200 unseen worlds of each of the
# four generators (seeds from 1,000,000) as the held-out benchmark scores: success within
# the rollout cap, mean and worst path ratio over the successes. Writes OUT (default
# docs/results/whole-map/ALGO-EPISODES.md) and prints it.
#
#   scripts/whole-map.sh [OUT]
#
# Environment: ALGO (ddqn), EPISODES (3000), SEED (1), TRAIN (mixed:0..500),
# TRAIN_FREQUENCY (32: environment steps per gradient step), TARGET_PERIOD (50: gradient
# steps between target renewals), GAMMA (0.99), SIZE (30: cells a side of the training
# worlds), TEST_SIZE (SIZE: of the test worlds).
set -euo pipefail
cd "$(dirname "$0")/.."
algo="${ALGO:-ddqn}"
episodes="${EPISODES:-3000}"
out="${1:-docs/results/whole-map/$algo-$episodes.md}"
mkdir -p "$(dirname "$out")"
cargo build --release --quiet --example whole_map
bin="${CARGO_TARGET_DIR:-target}/release/examples/whole_map"
tests=()
for kind in rocks orchard maze rooms; do tests+=(--test "$kind:1000000..1000200"); done
{
    echo "# The whole-map planner, $algo, $episodes episodes"
    echo
    echo "Written by \`scripts/whole-map.sh\` on $(date -u +%Y-%m-%d): trained on ${TRAIN:-mixed:0..500}"
    echo "(${SIZE:-30} x ${SIZE:-30} cells), seed ${SEED:-1}, discount ${GAMMA:-0.99}, one gradient step every ${TRAIN_FREQUENCY:-32} environment steps,"
    echo "the target network renewed every ${TARGET_PERIOD:-50} gradient steps."
    echo
    "$bin" --algo "$algo" --episodes "$episodes" --seed "${SEED:-1}" \
        --train "${TRAIN:-mixed:0..500}" --train-frequency "${TRAIN_FREQUENCY:-32}" \
        --target-period "${TARGET_PERIOD:-50}" --gamma "${GAMMA:-0.99}" --size "${SIZE:-30}" \
        --test-size "${TEST_SIZE:-${SIZE:-30}}" "${tests[@]}"
} > "$out.tmp"
mv "$out.tmp" "$out"
cat "$out"
