# yaml-language-server: $schema=../../schemas/sweep.schema.json
# The learned error floor against turbulence severity, repeated against drawn anew.
# Run: ailc sweep scenarios/sweeps/jsbsim_737_turbulence.yaml
name: jsbsim_737_turbulence
description: >
  jsbsim_737_turbulence_repeat (30 trials) over JSBSim's milspec severity 1..4 (3 is light,
  4 moderate), each with the same realisation every trial and with a new one every trial.
base: ../jsbsim_737_turbulence_repeat.yaml
trials: 30
grid:
  disturbances.turbulence.severity: [1, 2, 3, 4]
  disturbances.turbulence.per_trial: [repeat, vary]
pass: {rms_ratio: 0.1}
