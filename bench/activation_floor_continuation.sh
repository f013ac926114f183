#!/usr/bin/env bash
# Issue 22: carry a muscle-tendon gait down to a lower activation floor (model.minimum_activation) step
# by step. A gait found at one floor falls at a floor 10 % lower (the shipped 1.3 m/s gait, found at
# GH's 0.01, falls within 2 s at 0.009), so each step searches from the last step's best, until its
# best is feasible (score > 2; with the graded walking test inside: a gait that passes it), adding
# 15 generations at a time, up to four tries; a step that never passes stops the run (exit 1), its
# best left in its folder to resume from.
#   bash bench/activation_floor_continuation.sh [GENERATIONS] [WORKERS]
# START (default morphologies/human/genomes/speed_1.3.json), FLOORS (default "0.009 0.007 0.005
# 0.0035 0.0025 0.0018 0.0013 0.001"), SPEED (default 1.3), SEED (default 9), OUT (default
# results/search/floor), PREFIX (default contG) and CONFIG (default
# config/search/human_reflex_floor_cost_at_speed_graded.yaml: floor 0.001, sigma0 0.01; each step's
# config is it with the step's floor and speed) override. Resumable: each step is an evolve run with
# its checkpoint; re-running resumes where it stopped. The last step's best is
# $OUT/${PREFIX}_<last floor>/best.json.
set -euo pipefail
cd "$(dirname "$0")/.."
source bench/lib/evolve_until_passes.sh
generations=${1:-10}
workers=${2:-2}
root=${OUT:-results/search/floor}
mkdir -p "$root"
prev=${START:-morphologies/human/genomes/speed_1.3.json}
for floor in ${FLOORS:-0.009 0.007 0.005 0.0035 0.0025 0.0018 0.0013 0.001}; do
    out=$root/${PREFIX:-contG}_$floor
    sed -e "s/minimum_activation: 0.001/minimum_activation: $floor/" \
        -e "s/target_speed_m_per_s: 1.3/target_speed_m_per_s: ${SPEED:-1.3}/" \
        "${CONFIG:-config/search/human_reflex_floor_cost_at_speed_graded.yaml}" > "$out.yaml"
    evolve_until_passes "floor $floor" "$out.yaml" "$prev" "${SEED:-9}" "$generations" "$workers" "$out" \
        || { echo "floor $floor: stopping" >&2; exit 1; }
    prev=$out/best.json
done
