# Issue 22, session 13 (stage A, no walking test: with it at sigma0 0.02 most offspring fell and the best
# moved 0.01 % in 14 generations): a start-finding search (pipeline.cost_at_speed, "A kinematic term"): the
# floor-0.001, GH-muscle-mass objective (human_reflex_floor_muscle_mass_cost_at_speed_graded.yaml)
# with the right leg's mean hip/knee/ankle RMS from Winter's pattern added to the cost,
# 0.1 J/kg/m per degree (the shipped 1.3 m/s gait: R 15.8 deg against C 2.95). Never a result: its
# best is searched again without the term (the graded config) before it is judged or shipped.
# The gait has far to go (the shipped human's stride frequency 0.77 Hz, Winter's 1.03).
encoding: reflex
optimiser: cmaes
population: 16
cmaes: {sigma0: 0.01}  # 0.02: most offspring fell before the window (median score 0.3-0.5)
factory: pipeline.cost_at_speed:make_cost_at_speed_fitness
factory_kwargs: {target_speed_m_per_s: 1.3, window_start_s: 3.0, speed_tolerance: 0.05, walking_test: false,
                 start_up_grade: true, kinematic_weight: 0.1}
simulation:
  step_s: 0.002
  energy_limit_J_per_kg: 88.18
  time_limit_s: 60.0
  time_limit_sqrt_L_over_g: 201
  model: {muscle_model: muscle_tendon, energetics: umberger2003, minimum_activation: 0.001, muscle_mass_basis: muscle_force}
  controller: {kind: reflex}
