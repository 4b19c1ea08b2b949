# yaml-language-server: $schema=../schemas/scenario.schema.json
# The paper's controller (paper_tuned's: the closest variant that learns on the reduced model,
# gains, networks and initial estimates as printed) flown on JSBSim's 737. Everything else as in
# scenarios/jsbsim_737.yaml, but u may go anywhere: the bridge's elevator limiter clips it.
name: jsbsim_737_paper_gains
description: >
  Does the paper's design survive a real airframe? The controller of scenarios/paper_tuned.yaml
  (the paper's gains, RBF networks on [-1, 1] with width 5.3, initial weights 11.6 / 1 / 30, with
  the five changes that make it learn on the reduced model) on JSBSim's 737 at 200 m/s and
  20,000 ft, tracking gamma_trim + 3 deg sin(2 pi t / 20 s), faded in. The elevator is limited to
  the 737's travel; the campaign stops when the aircraft leaves its envelope.
plant:
  type: jsbsim
  aircraft: "737"        # the shipped aircraft/737.yaml
reference: {amplitude: 0.05236, period: 20.0, offset: initial, ramp_tau: 2.0}
time: {T: 20.0, dt: 0.008333333333333333}
controller:
  c1: 23
  c2: 3
  c3: 40
  G1: [42, 0.1, 0.1, 2, 2, 0.1, 0.1, 0.1, 0.1]
  G2: 70
  G3: 0.1
  G4: [37, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1]
  G5: 1
  G6: [40, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1]
  G7: 1000
  G8: 0.1
  rbf: {nodes: 9, range: [-1.0, 1.0], width: 5.3}
  initial:
    w1: [11.6, 0.1, 0.1, 0.1, 0.1, 0.01, 0.01, 0.01, 0.01]
    w2: [1, 0.001, 0.01, 0.01, 0.001, 0.01, 0.01, 0.01, 0.001]
    w3: [30, 0.01, 0.1, 0.01, 0.01, 0.01, 0.00, 0.01, 0.009]
    S1: 0.1
    S2: 0.1
    S3: 0.1
    P1: 0.01
    P2: 0.01
  delta_k: {a: 1.0, l: 2, floor: 0.1}            # CHANGED: floor 0.1, so 1/Delta_k <= 10
  p_law_sign: lyapunov                           # CHANGED: the sign the Lyapunov proof needs (docs/DESIGN.md)
  derivative: {method: filter, tau: 0.05}        # CHANGED from 10 ms: (open) how alpha_i_dot is obtained
  projection: {S_max: [1.0, 1.0, 1.0]}           # CHANGED: S_hat_i <= 1 (S_hat only ever grows)
trials: 50
traces: {keep: [5, 10]}
divergence: {max_abs_u: 1.0e+6, max_abs_state: [0.5, 0.3, 1.0]}
output: runs/jsbsim_737_paper_gains
