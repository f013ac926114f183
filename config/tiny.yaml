# Tiny: the whole graph in a couple of minutes (tests and CI). Two species, both search
# starts that need extra jobs (screened: scatter + merge; shaped: the shipped genome), one
# generation of a population of 4, short energy budgets, no animation.
morphologies: morphologies
species: [human, al288-1]
baseline: human
results: results/tiny
seed: 2003
genomes:
  hand_crafted: morphologies/human/genomes/hand_crafted.json
  shipped: genomes/best.json
  transfer_from: human
  shaped_from: shipped
  try_shipped_best: true
search:
  starts: [shaped, screened]
  optimisers: [ga]
  encoding: genome
  scaling: none
  fitness: distance
  factory_kwargs: {}
  trials: 1
  generations: 1
  population: {random: 4, screened: 4, shaped: 4}
  cmaes_popsize: null
  energy_limit_J: {random: 1000, screened: 1000, shaped: 1000}
  ga: {}
  cmaes: {}
  threads: 1
  seconds_per_evaluation: 3.0
screen:
  size: 8
  chunk_size: 4
  keep: 4
  threads: 1
  seconds_per_evaluation: 0.4
simulation:
  step_s: 0.002
  time_limit_s: 30.0
simulation_from_genome: true
walking_test:
  run: true
human_speeds:  # off: the tests' and CI's end-to-end runs skip replaying the shipped speed_<v>.json gaits
  run: false
analysis:
  animation: false
  fps: 10
speed_grid:  # cost at prescribed speeds, the human at these, the others at the same Froude numbers
  run: false
  human_speeds_m_per_s: [0.6, 0.8, 1.0, 1.2, 1.4, 1.6]
  generations: 10
  popsize: 8
  sigma0: 0.05
  window_start_s: 3.0
  speed_tolerance: 0.05
validation:
  cost_tolerance: 0.15
  speed_tolerance: null
  references: [net]  # like for like: the net human cost at the model's own speed
  require_robust: true
