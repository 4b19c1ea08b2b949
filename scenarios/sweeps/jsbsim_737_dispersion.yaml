# yaml-language-server: $schema=../../schemas/sweep.schema.json
# How often does it fail over a dispersed population? A Monte Carlo over what the JSBSim
# plant can vary: the flight condition, the aerodynamics (factors on the model's own
# coefficient functions), a Dryden gust, the reference and a gain.
# Run: ailc sweep scenarios/sweeps/jsbsim_737_dispersion.yaml
name: jsbsim_737_dispersion
description: >
  jsbsim_737 (50 trials) over 30 dispersed airframes and conditions: V_T, altitude, CLalpha,
  Cmalpha, Cmde, a light repeated vertical gust, the reference amplitude and c1.
base: ../jsbsim_737.yaml
monte_carlo:
  samples: 30
  seed: 2026
  keys:
    plant.overrides.flight_condition.VT_mps: {uniform: [185.0, 215.0]}
    plant.overrides.flight_condition.altitude_ft: {uniform: [15000.0, 25000.0]}
    plant.overrides.aero_scale.CLalpha: {truncated_normal: [1.0, 0.05, 0.85, 1.15]}
    plant.overrides.aero_scale.Cmalpha: {truncated_normal: [1.0, 0.10, 0.70, 1.30]}
    plant.overrides.aero_scale.Cmde: {truncated_normal: [1.0, 0.10, 0.70, 1.30]}
    disturbances.gust.sigma_mps: {uniform: [0.0, 0.5]}
    disturbances.gust.seed: {choice: [1, 2, 3, 4, 5]}
    reference.amplitude: {uniform: [0.035, 0.07]}    # 2 to 4 deg
    controller.c1: {uniform: [1.5, 2.5]}
pass: {rms_ratio: 0.1, max_ratio: 0.2, max_abs_dV: 1.0}
