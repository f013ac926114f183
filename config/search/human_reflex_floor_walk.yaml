# Issue 22 with the muscle-tendon units' activation floor at 0.001 (model.minimum_activation; GH's 0.01 is the
# default): see config/search/human_reflex_floor_cost_at_speed.yaml.
# Issue 22, stage 1: a first walking gait of the muscle-tendon and reflex human. CMA-ES over
# every reflex component's parameters (pipeline.reflex, body units), from Geyer & Herr 2010's
# gains (morphologies/human/genomes/reflex_gh2010.json), for the longest walk on 88.18 J/kg
# (6000 J) under Umberger energetics on the fibres, a 20 s cap.
encoding: reflex
optimiser: cmaes
population: 16
cmaes: {sigma0: 0.15}
fitness: distance
simulation:
  step_s: 0.002
  energy_limit_J_per_kg: 88.18
  time_limit_s: 20.0
  model: {muscle_model: muscle_tendon, energetics: umberger2003, minimum_activation: 0.001}
  controller: {kind: reflex}
