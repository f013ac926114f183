#!/usr/bin/env bash
# Issue 22: refine each shipped human gait (morphologies/human/genomes/speed_<v>.json) on the muscle
# masses of GH's own muscles (config/search/human_reflex_muscle_mass_cost_at_speed_graded.yaml,
# model.muscle_mass_basis: muscle_force): a CMA-ES search at that speed from that gait, adding 15
# generations at a time until its best passes the walking test (score > 2), up to four tries.
#   bash bench/muscle_mass_refine.sh [GENERATIONS] [WORKERS]
# SPEEDS (default "0.6 0.8 1.0 1.2 1.3 1.4 1.6"), GENOMES (default morphologies/human/genomes: the
# start of speed v is $GENOMES/speed_<v>.json), SEED (default: the speed's digits, 13 for 1.3),
# OUT (default results/search/muscle_mass) and CONFIG override. Resumable: each search is an evolve
# run with its checkpoint; re-running resumes where it stopped. Speed v's best: $OUT/speed_<v>/best.json.
set -euo pipefail
cd "$(dirname "$0")/.."
source bench/lib/evolve_until_passes.sh
generations=${1:-20}
workers=${2:-2}
root=${OUT:-results/search/muscle_mass}
mkdir -p "$root"
for v in ${SPEEDS:-0.6 0.8 1.0 1.2 1.3 1.4 1.6}; do
    out=$root/speed_$v
    sed "s/target_speed_m_per_s: 1.3/target_speed_m_per_s: $v/" \
        "${CONFIG:-config/search/human_reflex_muscle_mass_cost_at_speed_graded.yaml}" > "$out.yaml"
    evolve_until_passes "speed $v" "$out.yaml" "${GENOMES:-morphologies/human/genomes}/speed_$v.json" \
        "${SEED:-$(echo "$v" | tr -d .)}" "$generations" "$workers" "$out" || true
done
