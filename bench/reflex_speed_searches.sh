#!/usr/bin/env bash
# Issue 22: the muscle-tendon and reflex human at the six prescribed speeds. First a walking gait
# (config/search/human_reflex_walk.yaml from GH2010's gains), then the 1.3 m/s gait from it, then
# the six speeds, each a CMA-ES
# search for the least Umberger fibre cost at that speed (config/search/human_reflex_cost_at_speed.yaml,
# walking test inside), chained outwards from the 1.3 m/s gait (1.2 -> 1.0 -> 0.8 -> 0.6, and
# 1.4 -> 1.6), each starting from its neighbour's best. Resumable: evolve keeps a checkpoint per
# search under results/checkpoints/; re-running the script resumes where it stopped.
#   bash bench/reflex_speed_searches.sh [GENERATIONS] [WORKERS]
set -euo pipefail
cd "$(dirname "$0")/.."
generations=${1:-60}
workers=${2:-2}
mkdir -p results/search/reflex_speeds
walk=results/search/reflex_speeds/walk
if [ ! -f "$walk/best.json" ]; then
    .venv/bin/python -m pipeline evolve morphologies/human --config config/search/human_reflex_walk.yaml \
        --genome morphologies/human/genomes/reflex_gh2010.json --seed 1 --generations 60 --workers "$workers" \
        --out "$walk" --quiet
fi
search() {  # search SPEED FROM.json
    local speed=$1 from=$2 out=results/search/reflex_speeds/speed_$1
    local config=results/search/reflex_speeds/speed_$1.yaml
    sed "s/target_speed_m_per_s: 1.3/target_speed_m_per_s: $speed/" config/search/human_reflex_cost_at_speed.yaml > "$config"
    if [ ! -f "$out/best.json" ]; then
        .venv/bin/python -m pipeline evolve morphologies/human --config "$config" --genome "$from" \
            --seed "$(echo "$speed" | tr -d .)" --generations "$generations" --workers "$workers" --out "$out" --quiet >&2
    fi
    echo "$out/best.json"
}
start=$(search 1.3 "$walk/best.json")
prev=$start
for v in 1.2 1.0 0.8 0.6; do prev=$(search $v "$prev"); done
prev=$start
for v in 1.4 1.6; do prev=$(search $v "$prev"); done
