#!/usr/bin/env bash
# Issue 22: the muscle-tendon and reflex human at the six prescribed speeds, each a CMA-ES
# search for the least Umberger fibre cost at that speed (config/search/human_reflex_cost_at_speed.yaml,
# walking test inside), chained outwards from the 1.3 m/s gait (1.2 -> 1.0 -> 0.8 -> 0.6, and
# 1.4 -> 1.6), each starting from its neighbour's best. Resumable: evolve keeps a checkpoint per
# search under results/checkpoints/; re-running the script resumes where it stopped.
#   bash bench/reflex_speed_searches.sh START.json GENERATIONS
set -euo pipefail
cd "$(dirname "$0")/.."
start=${1:-results/search/reflex_speed_1.3_s13/best.json}
generations=${2:-60}
mkdir -p results/search/reflex_speeds
search() {  # search SPEED FROM.json
    local speed=$1 from=$2 out=results/search/reflex_speeds/speed_$1
    local config=results/search/reflex_speeds/speed_$1.yaml
    sed "s/target_speed_m_per_s: 1.3/target_speed_m_per_s: $speed/" config/search/human_reflex_cost_at_speed.yaml > "$config"
    if [ ! -f "$out/best.json" ]; then
        .venv/bin/python -m pipeline evolve morphologies/human --config "$config" --genome "$from" \
            --seed "$(echo "$speed" | tr -d .)" --generations "$generations" --workers 2 --out "$out" --quiet
    fi
    echo "$out/best.json"
}
prev=$start
for v in 1.2 1.0 0.8 0.6; do prev=$(search $v "$prev"); done
prev=$start
for v in 1.4 1.6; do prev=$(search $v "$prev"); done
