# Issue 3's 1000-generation shaped GA trial with the brood the issue describes: "each
# generation keeps the best unique half and fills the rest with offspring" — 25 best unique
# parents + 25 new offspring a generation (about 21 evaluations a generation once the
# offspring that copy a parent come from the cache). The GA's default brood, as in the 2003
# code (GaitSym_dynamechs ga/GA.cc), is a whole population of offspring (50) of which the best
# fill the free half: bench_shaped_ga.yaml with --generations 1000. Both are timed in
# bench/RESULTS.md ("1000-generation shaped GA trial").
#   python -m pipeline evolve morphologies/human --config config/search/ga1000_shaped_half_brood.yaml \
#       --out results/ga1000_half_brood
optimiser: ga
start: shaped
genome: morphologies/human/genomes/hand_crafted.json
seed: 11
generations: 1000
population: 50
energy_limit: 3000
workers: 2
ga:
  offspring: 25
simulation:
  step_s: 0.002
  time_limit_s: 60
