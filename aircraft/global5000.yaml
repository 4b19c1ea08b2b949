# yaml-language-server: $schema=../schemas/profile.schema.json
# Aircraft profile: Bombardier Global 5000 (JSBSim model "global5000"). See 737.yaml for
# what each key means and how to add an aircraft.
#
# The model carries an autopilot (global5000ap.xml) whose ap/elevator_cmd is summed into the
# pitch channel; it is disengaged by default (ap/elevator_cmd = 0), which the plant's
# elevator-mapping check at start-up confirms. The model's CSV <output> is stripped with
# every other I/O element, so it writes no global5000.csv.

model: global5000
description: Bombardier Global 5000, two BR710, JSBSim model

flight_condition:
  VT_mps: 200.0              # m/s
  altitude_ft: 20000.0       # ft
  gamma_deg: 0.0             # deg

properties: {}

# Pitch channel: summer (ap/elevator_cmd + cmd + trim) clipped to [-1, 1], aerosurface_scale
# to +-0.35 rad.
elevator:
  sign: -1                   # nose-up = -fcs/elevator-pos-rad
  rad_per_norm_neg: 0.35
  rad_per_norm_pos: 0.35
  norm_sum_min: -1.0
  norm_sum_max: 1.0
  nose_up_limit_rad: 0.35    # rad from neutral
  nose_down_limit_rad: 0.35
  rate_limit_radps: null

autothrottle:
  kp: 0.8                    # 1/(m/s)
  ki: 0.1                    # 1/m
  k_sin_gamma: 0.0

envelope:
  alpha_min_rad: -0.15
  alpha_max_rad: 0.20        # CL peaks at alpha 0.23 rad in this model
  min_agl_m: 1000.0
  speed_min_mps: 150.0
  speed_max_mps: 250.0

# Linearisation: Lbar_a 0.748 1/s, M_delta 4.89 1/s^2; bounds +-40%.
bounds:
  a1_min: 0.449
  a1_max: 1.047
  a3_min: 2.93
  a3_max: 6.85
