# yaml-language-server: $schema=../schemas/profile.schema.json
# Aircraft profile: Boeing 737 (JSBSim model "737" from the jsbsim wheel).
#
# One file per aircraft. To add a jet, copy this file, set `model` to a folder name under
# the jsbsim package's aircraft/ directory (python -c "import jsbsim; print(jsbsim.get_default_root_dir())"),
# read the model's <channel name="Pitch"> to fill in `elevator`, and check that it trims at
# the flight condition (`ailc validate` checks the keys; building the plant checks the
# elevator mapping against the model and the trim). `ailc trim PROFILE` maps where it trims
# (and why not), `ailc envelope PROFILE` the reduced model and the Assumption-3 box over a
# grid of conditions. A model folder of your own: `model_dir: path/to/folder` (holding
# <model>.xml, relative to this file). Units are in the key names.

model: "737"                 # JSBSim model name (quote it: YAML reads 737 as a number)
description: Boeing 737, two CFM56, JSBSim's Aeromatic-based model

# Trim point; every trial starts here (Assumption 5).
flight_condition:
  VT_mps: 200.0              # true airspeed, m/s
  altitude_ft: 20000.0       # above sea level, ft (the ground is at sea level)
  gamma_deg: 0.0             # flight-path angle, deg

# JSBSim properties set after every reset, before the trim (none needed for the 737).
# (Optional, for dispersion: aero_scale: {CLalpha: 1.1} multiplies a named aerodynamic function.)
properties: {}

# The model's pitch channel: s = fcs/elevator-cmd-norm + fcs/pitch-trim-cmd-norm is clipped
# to [norm_sum_min, norm_sum_max], then fcs/elevator-pos-rad = rad_per_norm_neg * s (s < 0)
# or rad_per_norm_pos * s (s >= 0). 737: summer clipped to [-1, 1], aerosurface_scale to
# +-0.30 rad. The plant checks this against the model at start-up.
elevator:
  sign: -1                   # nose-up deflection = sign * fcs/elevator-pos-rad (JSBSim: + is nose down)
  rad_per_norm_neg: 0.30
  rad_per_norm_pos: 0.30
  norm_sum_min: -1.0
  norm_sum_max: 1.0
  # Limits the bridge applies to the surface, rad from neutral (not from trim); at most
  # what the mapping reaches. The controller's u is a deviation from the trimmed elevator,
  # so its own range is [-nose_down_limit - up_trim, nose_up_limit - up_trim].
  nose_up_limit_rad: 0.30
  nose_down_limit_rad: 0.30
  rate_limit_radps: null     # rad/s, or null for none (the model's elevator has no actuator lag)
  # An actuator after the mapping (none here; see aircraft/c172x.yaml): bias_rad, clip_rad
  # [min, max], lag_per_s, hysteresis_rad; checked against the model in its steady state.

# Assumption 1: PI autothrottle holding the trimmed true airspeed on all engines,
# throttle = trim + kp (V0 - V) + ki int(V0 - V) dt + k_sin_gamma (sin gamma - sin gamma_trim),
# clipped to [0, 1] with anti-windup.
autothrottle:
  kp: 0.8                    # throttle per m/s
  ki: 0.1                    # throttle per m (per m/s of error per s)
  k_sin_gamma: 0.0           # feed-forward, throttle per unit sin(gamma)

# A trial is stopped (diverged) when it leaves this envelope.
envelope:
  alpha_min_rad: -0.15       # absolute alpha, rad
  alpha_max_rad: 0.20        # CL peaks at alpha 0.23 rad in this model
  min_agl_m: 1000.0          # height above ground, m
  speed_min_mps: 150.0       # true airspeed band, m/s (absolute: move it with VT_mps, or give
  speed_max_mps: 250.0       # speed_band_mps: [-50, 50] instead, m/s about VT_mps, to follow it)

# Assumption 3 bounds the controller may use: a1 = Lbar_a (1/s), a3 = M_delta (1/s^2, per rad
# of nose-up elevator). Optional: needed only by a controller that uses them
# (projection.P_from_assumption3); they go with the flight condition. JSBSim's linearisation
# at the flight condition gives Lbar_a 0.641, M_delta 2.44; the bounds are those +-40%.
bounds:
  a1_min: 0.385
  a1_max: 0.897
  a3_min: 1.46
  a3_max: 3.42
