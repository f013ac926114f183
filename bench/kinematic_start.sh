#!/usr/bin/env bash
# Issue 22, session 13: move a human reflex gait towards Winter's joint angles with the cost-at-speed
# objective's start-finding kinematic term (pipeline.cost_at_speed, "A kinematic term"), then search it
# again on the plain objective, which alone gives a result. Three CMA-ES stages, each from the last's best:
#   a  no walking test, kinematic weight 0.1 J/kg/m per degree (config/search/human_reflex_kinematic_start_no_walking_test.yaml;
#      session 13: 80 generations took the 1.3 m/s gait from 2.76 to 2.68 J/kg/m and its RMS from 17.9/12.1/15.7
#      to 12.8/10.6/14.9 deg, but irregular strides; at weight 0.2 (..._w02.yaml) 40 more did nothing)
#   c  graded walking test inside, weight 0.1       (config/search/human_reflex_kinematic_start.yaml)
#   d  graded walking test, no kinematic term: the result
#      (config/search/human_reflex_floor_muscle_mass_cost_at_speed_graded.yaml)
# c and d add 15 generations at a time until their best passes (bench/lib/evolve_until_passes.sh).
#   bash bench/kinematic_start.sh [GENERATIONS_A] [GENERATIONS_C] [GENERATIONS_D]
# START (default morphologies/human/genomes/floor_0.001_muscle_force/session12/speed_1.3.json, the gait session 13 started from), SPEED (default 1.3),
# SEED (default 41; stage k uses SEED + k), OUT (default results/search/kinematic) override. Resumable:
# each stage is an evolve run with its checkpoint. The result: $OUT/d/best.json.
set -euo pipefail
cd "$(dirname "$0")/.."
source bench/lib/evolve_until_passes.sh
gens_a=${1:-80}
gens_c=${2:-30}
gens_d=${3:-20}
root=${OUT:-results/search/kinematic}
seed=${SEED:-41}
speed=${SPEED:-1.3}
mkdir -p "$root"
at_speed() {  # at_speed CONFIG OUT.yaml: the config at $speed
    sed "s/target_speed_m_per_s: 1.3/target_speed_m_per_s: $speed/" "$1" > "$2"
}
at_speed config/search/human_reflex_kinematic_start_no_walking_test.yaml "$root/a.yaml"
at_speed config/search/human_reflex_kinematic_start.yaml "$root/c.yaml"
at_speed config/search/human_reflex_floor_muscle_mass_cost_at_speed_graded.yaml "$root/d.yaml"
prev=${START:-morphologies/human/genomes/floor_0.001_muscle_force/session12/speed_1.3.json}
.venv/bin/python -m pipeline evolve morphologies/human --config "$root/a.yaml" --genome "$prev" \
    --seed "$seed" --generations "$gens_a" --workers 1 --out "$root/a" --quiet
evolve_until_passes "stage c" "$root/c.yaml" "$root/a/best.json" $((seed + 2)) "$gens_c" 1 "$root/c" || exit 1
evolve_until_passes "stage d" "$root/d.yaml" "$root/c/best.json" $((seed + 3)) "$gens_d" 1 "$root/d" || exit 1
echo "the result: $root/d/best.json"
