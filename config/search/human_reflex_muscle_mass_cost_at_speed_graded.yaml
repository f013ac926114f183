# Issue 22: the cost-at-speed objective with the walking test inside, graded, on the muscle masses of
# GH's own muscles (model.muscle_mass_basis: muscle_force, F_max x rho; the default, fibre_force,
# takes the mass from the table's fibre force F_max = GH's / rho and so doubles the soleus', hip
# flexor's and gluteus' masses: docs/muscle_tendon.md, "Muscle mass"). GH's activation floor 0.01.
# A refinement: each speed starts from the shipped gait for it (found on the fibre-force masses;
# the dynamics are the same, only the cost and so the run's length on the energy budget change),
# sigma0 0.02. bench/muscle_mass_refine.sh runs it at every speed.
# The objective (pipeline.cost_at_speed, feasibility first): the least muscle-only cost per metre
# (Umberger et al. 2003 on the fibres, as Uchida et al. 2016 state it) at a target mean speed
# (factory_kwargs.target_speed_m_per_s), the window's mean speed within 5 % of the target, the
# energy limit reached and the walking test passed; CMA-ES over every reflex component's parameters
# (pipeline.reflex, body units), on the speed grid's budget (88.18 J/kg: 6000 J).
encoding: reflex
optimiser: cmaes
population: 16
cmaes: {sigma0: 0.02}
factory: pipeline.cost_at_speed:make_cost_at_speed_fitness
factory_kwargs: {target_speed_m_per_s: 1.3, window_start_s: 3.0, speed_tolerance: 0.05, walking_test: true, walking_test_grade: true,
                 start_up_grade: true}
simulation:
  step_s: 0.002
  energy_limit_J_per_kg: 88.18
  time_limit_s: 60.0
  time_limit_sqrt_L_over_g: 201
  model: {muscle_model: muscle_tendon, energetics: umberger2003, muscle_mass_basis: muscle_force}
  controller: {kind: reflex}
