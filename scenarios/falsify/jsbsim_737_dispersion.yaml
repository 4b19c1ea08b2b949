# Is there a 737 inside the shipped dispersion box for which the design misses the learning bar?
# The box of scenarios/sweeps/jsbsim_737_dispersion.yaml (the supports of its distributions),
# searched for the worst case instead of sampled.
# Run: ailc falsify jsbsim_737_dispersion
name: jsbsim_737_dispersion
description: >
  jsbsim_737 (50 trials) over the dispersion box of the shipped Monte Carlo sweep: V_T,
  altitude, CLalpha, Cmalpha, Cmde, a light repeated vertical gust and its seed, the reference
  amplitude and c1. Requirements: the sweep's pass criteria (last rms z1 <= 10% and max|z1| <=
  20% of trial 1's, |V_T - trim| <= 1 m/s in every trial), no divergence, and the elevator
  within its +-0.3 rad limits in every trial.
base: ../jsbsim_737.yaml
keys:
  plant.overrides.flight_condition.VT_mps: {uniform: [185.0, 215.0]}
  plant.overrides.flight_condition.altitude_ft: {uniform: [15000.0, 25000.0]}
  plant.overrides.aero_scale.CLalpha: {uniform: [0.85, 1.15]}
  plant.overrides.aero_scale.Cmalpha: {uniform: [0.70, 1.30]}
  plant.overrides.aero_scale.Cmde: {uniform: [0.70, 1.30]}
  disturbances.gust.sigma_mps: {uniform: [0.0, 0.5]}
  disturbances.gust.seed: {choice: [1, 2, 3, 4, 5]}
  reference.amplitude: {uniform: [0.035, 0.07]}       # 2 to 4 deg
  controller.c1: {uniform: [1.5, 2.5]}
requirements:
  rms_learned:
    over: trials
    at: last
    normalise: [rms_z1]
    formula: always(rms_z1 <= 0.1)
    scale: 0.1
  max_learned:
    over: trials
    at: last
    normalise: [max_abs_z1]
    formula: always(max_abs_z1 <= 0.2)
    scale: 0.2
  airspeed_held:
    over: trials
    formula: always(max_abs_dV <= 1.0)               # m/s, in every trial
    scale: 1.0
  elevator:
    over: trace
    trials: all
    formula: always(abs(u) <= 0.3)                   # rad, the 737's elevator limits
    scale: 0.3
  no_divergence:
    over: trials
    formula: always(diverged < 0.5)
    scale: 0.5
optimizer: {method: differential_evolution, seed: 1, popsize: 2, init: latinhypercube}
budget: 60
compare: random
