# yaml-language-server: $schema=../schemas/scenario.schema.json
# The AILC on JSBSim's Boeing 737 at 200 m/s, 20,000 ft (aircraft/737.yaml).
name: jsbsim_737
description: >
  The paper's AILC flown on JSBSim's 737 (6-DOF), trimmed at 200 m/s and 20,000 ft, with a PI
  autothrottle holding V_T (Assumption 1) and every trial started from that trim restored, bit
  for bit (Assumption 5). Reference gamma_trim + 3 deg sin(2 pi t / 20 s), faded in.
plant:
  type: jsbsim
  aircraft: "737"        # the shipped aircraft/737.yaml (a path of your own is read from this file's folder)
reference: {amplitude: 0.05236, period: 20.0, offset: initial, ramp_tau: 2.0}
time: {T: 20.0, dt: 0.008333333333333333}
controller:
  c1: 2.0
  c2: 4.0
  c3: 1.0
  G1: 0.5
  G2: 1.0
  G3: 5.0
  G4: 0.5
  G5: 1.0
  G6: 0.5
  G7: 1.0
  G8: 0.5
  rbf:
    nodes: 21
    gamma: {range: [-0.06, 0.06], width: 1.0}
    alpha: {range: [-0.05, 0.05], width: 1.0}
    q: {range: [-0.05, 0.05], width: 1.0}
    time: {range: [0.0, 20.0], width: 1.0}
  initial: {w1: 0.0, w2: 0.0, w3: 0.0, S1: 0.01, S2: 0.01, S3: 0.01, P1: 0.01, P2: 0.01}
  delta_k: {a: 1.0, l: 2, floor: 0.2}
  p_law_sign: lyapunov
  derivative: {method: filter, tau: 0.05}
  projection: {P_from_assumption3: true, S_max: [1.0, 1.0, 1.0]}   # P1, P2 in [1/a_iM, 1/a_im], bounds from the profile
trials: 50
traces: {keep: [5, 10]}
divergence: {max_abs_u: 1.0, max_abs_state: [0.5, 0.3, 1.0]}
output: runs/jsbsim_737
