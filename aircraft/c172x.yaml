# yaml-language-server: $schema=../schemas/profile.schema.json
# Aircraft profile: Cessna 172 (JSBSim model "c172x" from the jsbsim wheel), a light propeller
# aircraft whose elevator has an actuator: a bias, a first-order lag, hysteresis and a clip.
#
# Written as aircraft/737.yaml is (read that one first). The differences: the elevator keys
# bias_rad, clip_rad, lag_per_s and hysteresis_rad describe the actuator after the mapping
# (the plant checks the mapping statically and, because a lag and a hysteresis are declared,
# also the steady state after holding commands in flight), and the speed band is relative
# to the condition (speed_band_mps), so that it follows flight_condition.VT_mps.
#
# Flying it (measured, jsbsim_737.yaml's scenario on this profile): the hysteresis (0.05 rad
# wide: the surface moves only once the command is 0.025 rad past it, twice the whole
# control this reference needs) and the 737's settings give a limit cycle at ~5 Hz in trial
# 1-2. With derivative tau 0.2 s and the adaptation gains halved (G1 0.25, G3 2.5, G5 0.5,
# G7 0.5) the learning bar is met at 50 trials (rms z1 10.0%, max|z1| 12.1% of trial 1's),
# but the limit cycle still sets in between trials 61 and 71 (max|u| 0.69 rad). The
# least-squares fit of `ailc identify` needs --amplitude above the hysteresis (0.01 rad
# never moves the surface: M_delta ~ 0) and is poor even then (the hysteresis is not in the
# reduced model); JSBSim's linearisation (the twin's source) is unaffected.

model: c172x
description: Cessna 172, one Lycoming IO-320 and a fixed-pitch propeller, JSBSim's c172x

# Trim point; every trial starts here (Assumption 5). `ailc trim c172x` maps where it trims.
flight_condition:
  VT_mps: 50.0               # true airspeed, m/s (97 kt)
  altitude_ft: 4000.0        # above sea level, ft
  gamma_deg: 0.0             # flight-path angle, deg

# The wing leveler of the model's autopilot (c172ap.xml) holds the wings level on the ailerons:
# a longitudinal trim leaves the propeller's torque untrimmed, and without it the aircraft
# rolls off into a spiral dive within 10 s (gamma -0.2 rad at 9 s, u = 0).
properties:
  ap/attitude_hold: 1.0

# Pitch channel: s = ap/elevator_cmd (0: autopilot off) + fcs/elevator-cmd-norm +
# fcs/pitch-trim-cmd-norm, clipped to [-1, 1]; aerosurface_scale to [-28, +23] deg
# (x 0.01745 rad/deg); then the actuator: bias 0.002 rad, lag 60 1/s, hysteresis width
# 0.05 rad, clipped to +-0.34 rad (fcs/elevator-pos-rad).
elevator:
  sign: -1                   # nose-up deflection = sign * fcs/elevator-pos-rad
  rad_per_norm_neg: 0.4886   # 28 deg x 0.01745
  rad_per_norm_pos: 0.40135  # 23 deg x 0.01745
  norm_sum_min: -1.0
  norm_sum_max: 1.0
  bias_rad: 0.002            # actuator bias, rad added to the mapped position
  clip_rad: [-0.34, 0.34]    # actuator clip of fcs/elevator-pos-rad, rad
  lag_per_s: 60.0            # actuator lag, 1/s (time constant 1/60 s)
  hysteresis_rad: 0.05       # actuator hysteresis width, rad: the surface moves only once the
                             # command is 0.025 rad past it
  nose_up_limit_rad: 0.34    # rad from neutral, at most what the actuator reaches
  nose_down_limit_rad: 0.34
  rate_limit_radps: null

# Assumption 1: PI autothrottle on the one engine (a propeller answers slower than a jet).
autothrottle:
  kp: 0.2                    # throttle per m/s
  ki: 0.05                   # throttle per m
  k_sin_gamma: 0.0

envelope:
  alpha_min_rad: -0.10       # absolute alpha, rad
  alpha_max_rad: 0.25        # the model's CL peaks at alpha 0.28 rad (aero/alpha-max-rad)
  min_agl_m: 300.0           # height above ground, m
  speed_band_mps: [-15.0, 15.0]   # m/s about flight_condition.VT_mps: follows the condition


# Assumption 3 (optional: only a controller that uses them needs them, e.g. with
# projection.P_from_assumption3): JSBSim's linearisation at the condition gives
# Lbar_a 3.86 1/s, M_delta 19.9 1/s^2; the bounds are those +-40%.
bounds:
  a1_min: 2.32
  a1_max: 5.40
  a3_min: 11.9
  a3_max: 27.8
