# Issue 22: the activation floor 0.001 (model.minimum_activation) and the muscle masses of GH's own muscles
# (model.muscle_mass_basis: muscle_force; docs/muscle_tendon.md, "Muscle mass"), graded walking test inside, sigma0 0.01.
# For bench/muscle_mass_refine.sh (GENOMES=morphologies/human/genomes/floor_0.001) and
# bench/activation_floor_continuation.sh (CONFIG=this file).
# Issue 22, stage B: the cost-at-speed objective with the walking test inside, graded (a failed condition
# credited by how far it got: pipeline.cost_at_speed.condition_credit), so CMA-ES can climb back to a
# gait that passes from a cheap fragile one (stage A: human_reflex_cost_at_speed_no_walking_test.yaml).
# Issue 22: the muscle-tendon and reflex human at a prescribed speed: the least muscle-only
# cost per metre (Umberger et al. 2003 on the fibres, as Uchida et al. 2016 state it) at a target
# mean speed (pipeline.cost_at_speed, feasibility first: the window's mean speed within 5 %
# of the target, the energy limit reached and the walking test passed inside the objective),
# CMA-ES over every reflex component's parameters (pipeline.reflex, body units), on the speed
# grid's budget (88.18 J/kg: 6000 J). Give --genome (the start), --seed, --generations, --out;
# the target speed is factory_kwargs.target_speed_m_per_s.
encoding: reflex
optimiser: cmaes
population: 16
cmaes: {sigma0: 0.01}  # 0.04 (the floor-0.01 configs') left most offspring falling at this floor
factory: pipeline.cost_at_speed:make_cost_at_speed_fitness
factory_kwargs: {target_speed_m_per_s: 1.3, window_start_s: 3.0, speed_tolerance: 0.05, walking_test: true, walking_test_grade: true,
                 start_up_grade: true}
simulation:
  step_s: 0.002
  energy_limit_J_per_kg: 88.18
  time_limit_s: 60.0
  time_limit_sqrt_L_over_g: 201
  model: {muscle_model: muscle_tendon, energetics: umberger2003, minimum_activation: 0.001, muscle_mass_basis: muscle_force}
  controller: {kind: reflex}
