# yaml-language-server: $schema=../../schemas/probability.schema.json
# How likely does the 737's elevator exceed 0.06 rad (3.4 deg) in the first two trials when its
# elevator effectiveness Cmde is known to 10% and the trim airspeed to 5 m/s (one sd each)?
# Small on purpose (2 trials of 20 s, a few hundred campaigns at most): importance sampling
# around FORM's design point. Run: ailc probability jsbsim_737_elevator
name: jsbsim_737_elevator
description: >
  jsbsim_737 (2 trials) with the elevator effectiveness scale Cmde ~ N(1, 0.1) and the trim
  airspeed V_T ~ N(200, 5) m/s, independent: the probability that |elevator| exceeds 0.06 rad
  in trial 1 or 2.
base: ../jsbsim_737.yaml
trials: 2
keys:
  plant.overrides.aero_scale.Cmde: {normal: [1.0, 0.1]}
  plant.overrides.flight_condition.VT_mps: {normal: [200.0, 5.0]}
requirements:
  elevator:
    over: trials
    formula: always(max_abs_u <= 0.06)               # rad, every trial's largest |elevator|
    scale: 0.06
method: form_is
budget: 400
seed: 1
batch: 20
target_cov: 0.15
form_calls: 80
