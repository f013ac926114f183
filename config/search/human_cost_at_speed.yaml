# The human at a prescribed speed (issue 15): the least muscle-only cost per metre at a target
# mean speed (pipeline.cost_at_speed, feasibility first: the window's mean speed within 5 % of
# the target, the energy limit reached and the walking test passed inside the objective, then
# cheaper is better), over the servo heel-toe recipe in body units, CMA-ES, on the speed grid's
# budget (88.18 J/kg: 6000 J). Give --genome (the start), --seed, --generations, --out; the
# target speed is factory_kwargs.target_speed_m_per_s (here 1.3 m/s). The shipped
# morphologies/human/genomes/walk_1.3_rigid_2003.json (walk_1.3.json until session 13) came from this file (see its provenance).
encoding: servo_heel_toe
scaling: body
optimiser: cmaes
population: 12
cmaes: {sigma0: 0.05}
factory: pipeline.cost_at_speed:make_cost_at_speed_fitness
factory_kwargs: {target_speed_m_per_s: 1.3, window_start_s: 3.0, speed_tolerance: 0.05, walking_test: true}
simulation:
  step_s: 0.002
  energy_limit_J_per_kg: 88.18
  time_limit_s: 60.0
  time_limit_sqrt_L_over_g: 201
