# yaml-language-server: $schema=../../schemas/sweep.schema.json
# Does one tuning learn across the envelope? jsbsim_737 unchanged but for its trim point.
# Run: ailc sweep scenarios/sweeps/jsbsim_737_envelope.yaml
name: jsbsim_737_envelope
description: >
  The 737 scenario (50 trials) trimmed over a 3 x 3 grid of true airspeed and altitude, with
  the gains, networks and Assumption-3 bounds tuned at 200 m/s and 20,000 ft.
base: ../jsbsim_737.yaml
grid:
  plant.overrides.flight_condition.VT_mps: [170.0, 200.0, 230.0]
  plant.overrides.flight_condition.altitude_ft: [10000.0, 20000.0, 30000.0]
# default pass: the JSBSim learning bar of every run report
