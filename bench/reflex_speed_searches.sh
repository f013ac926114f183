#!/usr/bin/env bash
# Issue 22: the muscle-tendon and reflex human at the six prescribed speeds. First a walking gait
# (config/search/human_reflex_walk.yaml from GH2010's gains), then the 1.3 m/s gait from it, then
# the six speeds, each a CMA-ES
# search for the least Umberger fibre cost at that speed (config/search/human_reflex_cost_at_speed.yaml,
# walking test inside), chained outwards from the 1.3 m/s gait (1.2 -> 1.0 -> 0.8 -> 0.6, and
# 1.4 -> 1.6), each starting from its neighbour's best. Resumable: evolve keeps a checkpoint per
# search under results/checkpoints/; re-running the script resumes each where it stopped (a
# finished search returns at once).
#   bash bench/reflex_speed_searches.sh [GENERATIONS] [WORKERS]
# MORPHOLOGY (default morphologies/human), OUT (default results/search/reflex_speeds) and SPEEDS
# (default "1.2 1.0 0.8 0.6 / 1.4 1.6": the chains down and up from 1.3; SPEEDS= runs 1.3 only)
# override; CONFIG (default config/search/human_reflex_cost_at_speed.yaml) is the speed searches' config,
# START a 1.3 m/s gait to chain from instead of the stage-1 walk and its 1.3 m/s search.
# WALK_CONFIG (default config/search/human_reflex_walk.yaml) and WALK_GENERATIONS (default 60): the stage-1 walk.
# Two stages per speed: with STAGE_A_CONFIG set (e.g. ..._no_walking_test.yaml) each speed first
# runs that config for STAGE_A_GENERATIONS (default = GENERATIONS) into speed_<v>_a/, then CONFIG
# (e.g. ..._graded.yaml) from stage A's best into speed_<v>/.
set -euo pipefail
cd "$(dirname "$0")/.."
generations=${1:-60}
workers=${2:-2}
morphology=${MORPHOLOGY:-morphologies/human}
root=${OUT:-results/search/reflex_speeds}
mkdir -p "$root"
walk=$root/walk
config_file=${CONFIG:-config/search/human_reflex_cost_at_speed.yaml}
if [ -z "${START:-}" ]; then
    .venv/bin/python -m pipeline evolve "$morphology" --config "${WALK_CONFIG:-config/search/human_reflex_walk.yaml}" \
        --genome morphologies/human/genomes/reflex_gh2010.json --seed 1 --generations "${WALK_GENERATIONS:-60}" --workers "$workers" \
        --out "$walk" --quiet
fi
evolve_at() {  # evolve_at SPEED CONFIG FROM.json OUT GENERATIONS SEED
    local config=$4.yaml
    sed "s/target_speed_m_per_s: 1.3/target_speed_m_per_s: $1/" "$2" > "$config"
    .venv/bin/python -m pipeline evolve "$morphology" --config "$config" --genome "$3" \
        --seed "$6" --generations "$5" --workers "$workers" --out "$4" --quiet >&2
}
search() {  # search SPEED FROM.json
    local speed=$1 from=$2 out=$root/speed_$1 seed
    seed=$(echo "$speed" | tr -d .)
    if [ -n "${STAGE_A_CONFIG:-}" ]; then
        evolve_at "$speed" "$STAGE_A_CONFIG" "$from" "${out}_a" "${STAGE_A_GENERATIONS:-$generations}" "$seed"
        from=${out}_a/best.json
    fi
    evolve_at "$speed" "$config_file" "$from" "$out" "$generations" "$seed"
    echo "$out/best.json"
}
if [ -n "${START:-}" ]; then start=$START; else start=$(search 1.3 "$walk/best.json"); fi
speeds=${SPEEDS-1.2 1.0 0.8 0.6 / 1.4 1.6}
prev=$start
for v in $speeds; do
    if [ "$v" = / ]; then prev=$start; else prev=$(search "$v" "$prev"); fi
done
