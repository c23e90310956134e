#!/usr/bin/env bash
# Writes the "any-world" set, worlds/any-world/<set>/<name>.ron: 52 worlds of the twelve
# generator kinds, each written by `rover-sim gen` with its seed, arena and grid below.
#
#   tune/, report/   variants a and b of every family, on different grids (10 x 10 to 50 x 50
#                    cells of 0.5, 1 and 1.5 m); the split is fixed: for an odd-numbered family
#                    (the order below) a goes to tune and b to report, for an even one the
#                    other way round, so each set holds one variant of every family.
#   tune-long/       a third variant c of the four long families (tuning only).
#   report-fresh/    variants d and e of every family on the grids of its report and tuning
#                    variants, for a report on worlds no tuning round saw.
#
# The seed of variant v of family f is f's number x 10 + (1 for a, ..., 5 for e). The same
# binary gives the same bytes; scripts/check-generators.sh checks the generators themselves.
#
#   scripts/any-world-set.sh [OUT]      (default OUT: worlds/any-world)
#
# Environment: ROVER_SIM (a built binary; default: cargo build --release).
set -euo pipefail
cd "$(dirname "$0")/.."

out="${1:-worlds/any-world}"
if [[ -z "${ROVER_SIM:-}" ]]; then
    cargo build --release --quiet
    ROVER_SIM="${CARGO_TARGET_DIR:-target}/release/rover-sim"
fi

# set name kind seed cols rows cell-metres
while read -r set name kind seed cols rows cell; do
    [[ -z "$set" || "$set" == \#* ]] && continue
    size=$(python3 -c "print('%gx%g' % ($cols * $cell, $rows * $cell))")
    mkdir -p "$out/$set"
    "$ROVER_SIM" gen "$kind" --seed "$seed" --size "$size" --cells "${cols}x${rows}" \
        --name "$name" --out "$out/$set/$name.ron"
done <<'TABLE'
tune rocks-a rocks 1011 30 30 1
report rocks-b rocks 1012 40 20 0.5
report orchard-a orchard 2021 24 36 1
tune orchard-b orchard 2022 20 20 1.5
tune maze-a maze 3031 26 26 1
report maze-b maze 3032 35 35 0.5
report rooms-a rooms 4041 32 32 1
tune rooms-b rooms 4042 36 24 1.5
tune u-traps-a u-traps 5051 40 40 0.5
report u-traps-b u-traps 5052 24 24 1.5
report serpentine-a serpentine 6061 20 20 1
tune serpentine-b serpentine 6062 16 24 1.5
tune corridor-a corridor 7071 20 20 1
report corridor-b corridor 7072 29 20 0.5
report open-a open 8081 10 10 1
tune open-b open 8082 50 50 0.5
tune dense-a dense 9091 25 25 1
report dense-b dense 9092 30 30 1.5
report slalom-a slalom 10101 40 20 1
tune slalom-b slalom 10102 24 36 0.5
tune mixed-a mixed 11111 48 16 1
report mixed-b mixed 11112 16 40 1.5
report rings-a rings 12121 30 30 1
tune rings-b rings 12122 17 17 1.5
tune-long serpentine-c serpentine 6063 24 24 1
tune-long corridor-c corridor 7073 26 26 1
tune-long slalom-c slalom 10103 60 20 1
tune-long rings-c rings 12123 23 23 1
report-fresh rocks-d rocks 1014 40 20 0.5
report-fresh rocks-e rocks 1015 30 30 1
report-fresh orchard-d orchard 2024 24 36 1
report-fresh orchard-e orchard 2025 20 20 1.5
report-fresh maze-d maze 3034 35 35 0.5
report-fresh maze-e maze 3035 26 26 1
report-fresh rooms-d rooms 4044 32 32 1
report-fresh rooms-e rooms 4045 36 24 1.5
report-fresh u-traps-d u-traps 5054 24 24 1.5
report-fresh u-traps-e u-traps 5055 40 40 0.5
report-fresh serpentine-d serpentine 6064 20 20 1
report-fresh serpentine-e serpentine 6065 16 24 1.5
report-fresh corridor-d corridor 7074 29 20 0.5
report-fresh corridor-e corridor 7075 20 20 1
report-fresh open-d open 8084 10 10 1
report-fresh open-e open 8085 50 50 0.5
report-fresh dense-d dense 9094 30 30 1.5
report-fresh dense-e dense 9095 25 25 1
report-fresh slalom-d slalom 10104 40 20 1
report-fresh slalom-e slalom 10105 24 36 0.5
report-fresh mixed-d mixed 11114 16 40 1.5
report-fresh mixed-e mixed 11115 48 16 1
report-fresh rings-d rings 12124 30 30 1
report-fresh rings-e rings 12125 17 17 1.5
TABLE
