# yaml-language-server: $schema=../schemas/profile.schema.json
# Aircraft profile: General Dynamics F-16 (JSBSim model "f16"). See 737.yaml for what each
# key means and how to add an aircraft.
#
# The F-16's fly-by-wire pitch loop (g-load / pitch-rate PID, alpha limiter) normally sits
# between the stick (fcs/elevator-cmd-norm) and the surface. With fcs/fbw-override = 1 the
# model's switch fcs/pitch-scheduler-switch bypasses it and feeds the clipped stick + trim
# straight to the elevator actuator, so the AILC controller's u is the elevator deflection,
# as the paper assumes. It is set after every reset (a reset clears it), before the trim.

model: f16
description: F-16, one F100-PW-229, JSBSim model, fly-by-wire pitch loop bypassed

flight_condition:
  VT_mps: 200.0              # m/s
  altitude_ft: 20000.0       # ft
  gamma_deg: 0.0             # deg

properties:
  fcs/fbw-override: 1        # bypass the fly-by-wire pitch loop (see above)

# F-16 pitch channel with the override: fcs/elevator-cmd-limiter clips cmd + trim to
# [-1, 0.44] (the 9 g / 4 g stick limit), a kinematic actuator moves the normalised surface
# at 2/0.3 per s, and an aerosurface_scale maps it to +-0.436 rad. So the surface reaches
# 0.436 rad nose-up but only 0.44 * 0.436 = 0.192 rad nose-down, at 2.907 rad/s at most.
elevator:
  sign: -1                   # nose-up = -fcs/elevator-pos-rad
  rad_per_norm_neg: 0.436
  rad_per_norm_pos: 0.436
  norm_sum_min: -1.0
  norm_sum_max: 0.44
  nose_up_limit_rad: 0.436   # rad from neutral
  nose_down_limit_rad: 0.19184
  rate_limit_radps: 2.9      # just under the actuator's 2.907 rad/s, so the surface follows u exactly

autothrottle:
  kp: 0.8                    # 1/(m/s)
  ki: 0.1                    # 1/m
  k_sin_gamma: 0.0

envelope:
  alpha_min_rad: -0.20
  alpha_max_rad: 0.35        # the bypassed FBW would limit alpha near 0.5 rad
  min_agl_m: 1000.0
  speed_min_mps: 150.0
  speed_max_mps: 250.0

# Linearisation: Lbar_a 0.708 1/s, M_delta 8.62 1/s^2; bounds +-40%.
bounds:
  a1_min: 0.425
  a1_max: 0.991
  a3_min: 5.17
  a3_max: 12.07
