# yaml-language-server: $schema=../schemas/profile.schema.json
# Aircraft profile: Airbus A320 (JSBSim model "A320"). See 737.yaml for what each key means
# and how to add an aircraft.

model: A320
description: Airbus A320, two CFM56-5, JSBSim model

flight_condition:
  VT_mps: 200.0              # m/s
  altitude_ft: 20000.0       # ft
  gamma_deg: 0.0             # deg

properties: {}

# A320 pitch channel: summer clipped to [-1, 1], then an aerosurface_scale with range
# -25..35 (deg) and gain 0.018 rad/deg: -0.45 rad at s = -1, +0.63 rad at s = +1, linear on
# each side of 0 (asymmetric: 0.45 rad per unit nose-up, 0.63 rad per unit nose-down).
elevator:
  sign: -1                   # nose-up = -fcs/elevator-pos-rad
  rad_per_norm_neg: 0.45
  rad_per_norm_pos: 0.63
  norm_sum_min: -1.0
  norm_sum_max: 1.0
  nose_up_limit_rad: 0.45    # rad from neutral
  nose_down_limit_rad: 0.63
  rate_limit_radps: null

autothrottle:
  kp: 0.8                    # 1/(m/s)
  ki: 0.1                    # 1/m
  k_sin_gamma: 0.0

envelope:
  alpha_min_rad: -0.15
  alpha_max_rad: 0.26        # CL peaks near alpha 0.30 rad (flaps up)
  min_agl_m: 1000.0
  speed_min_mps: 150.0
  speed_max_mps: 250.0

# Linearisation: Lbar_a 0.671 1/s, M_delta 2.76 1/s^2 (nose-up side); bounds +-40%.
bounds:
  a1_min: 0.403
  a1_max: 0.939
  a3_min: 1.66
  a3_max: 3.86
