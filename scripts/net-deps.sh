#!/usr/bin/env bash
# The whole-map planner's network three ways: hand-written (the main crate's `whole_map`
# bench), candle and burn (scripts/net-deps, a crate of its own, built into
# target/net-deps), at the bench's grid sides and iterations. Prints the candle and burn
# lines; the hand-written figures are criterion's (`cargo bench --bench whole_map`). The first
# build of scripts/net-deps compiles candle and burn: several minutes.
#
#   scripts/net-deps.sh [SIDE:K ...]     (default: the bench's mazes: 20:78 30:94 64:169)
set -euo pipefail
cd "$(dirname "$0")/.."
sizes=("$@")
if [[ ${#sizes[@]} -eq 0 ]]; then
    sizes=(20:78 30:94 64:169)
fi
CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-$PWD/target}/net-deps" \
    cargo run --quiet --release --manifest-path scripts/net-deps/Cargo.toml -- "${sizes[@]}"
