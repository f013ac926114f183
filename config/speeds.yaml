# The speed grid (issue 15) on top of config/default.yaml:
#   snakemake --cores 2 --configfile config/speeds.yaml
# per species and target speed, a CMA-ES search for the least muscle-only cost at that mean
# speed (held within 5 %, the walking test inside the objective), then the comparison report's
# cost-speed curves. The human at six speeds 0.6-1.6 m/s, the other species at the Froude
# numbers of five (70 generations each, the human 150). Measured on the project's
# 2-core VM: see bench/RESULTS.md.
speed_grid:
  run: true
  human_speeds_m_per_s: [0.6, 0.8, 1.0, 1.2, 1.4, 1.6]
  other_species_at_human_speeds_m_per_s: [0.6, 1.0, 1.4, 0.45, 1.1]  # 0.45 and 1.1: the orang-utan's and the chimpanzee's own gaits' Froude numbers (appended: the points are numbered in this order)
  generations: 70
  baseline_generations: 150  # the human's curve is the validated one: 1812 evaluations per speed
  generations_by_species:  # after 70, the orang-utan held only its own gait's speed (0.39 m/s): 80 more, resumed
    orangutan: 150
  popsize: 12
  sigma0: 0.15
  window_start_s: 3.0
  speed_tolerance: 0.05
  walking_test: true
  energy_limit_J_per_kg: 88.18
  simulation_by_species:  # the orang-utan's own gait (0.39 m/s, 128 W) needs about 83 s for 88 J/kg: twice the cap
    orangutan: {time_limit_sqrt_L_over_g: 402}
