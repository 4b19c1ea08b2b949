# yaml-language-server: $schema=../schemas/scenario.schema.json
# The paper's simulation (Zhang, Tian, Yan 2022, section 4), every printed value as printed.
# What the paper does not give is chosen here and marked "(open)"; see docs/DESIGN.md.
name: paper
description: >
  The paper's section-4 simulation as printed: reduced model (eq. 2/39) with its parameters
  and uncertainties, reference y_r = sin t, x(0) = 0, 9-node RBF networks, the printed gains,
  initial estimates and P-law sign. Open choices: T = 2 pi s (one period of the reference),
  Delta_k = 1/k^2 (a = 1, the smallest admissible l = 2, no floor), a 10 kHz sampled
  controller, a command filter (tau = 10 ms) for alpha1_dot and alpha2_dot. As printed it
  diverges in trial 2; scenarios/paper_tuned.yaml is the closest variant that learns.
plant:
  type: reduced
  params: {Lbar_0: -0.1, Lbar_a: 0.74, M_alpha: 0.1, M_q: -0.02, M_delta: 1.36, VT: 200.0, g: 9.8}
  uncertainty:
    Delta1: [{amp: 0.01, sin: 2.0}]              # 0.01 sin 2t
    Delta2: [{amp: 0.1, cos: 2.0}]               # 0.1 cos 2t
    Delta3: [{amp: 0.05, sin: 1.0, cos: 2.0}]    # 0.05 sin t cos 2t
  substeps: 1                                    # RK4 at 0.1 ms: error ~1e-12 rad per trial
  initial_state: [0.0, 0.0, 0.0]
reference: {amplitude: 1.0, omega: 1.0}          # y_r = sin t (rad)
time:
  T: 6.283185307179586                           # (open) one period of sin t, s
  dt: 0.0001                                     # (open) 10 kHz sampled controller, s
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
  delta_k: {a: 1.0, l: 2, floor: 0.0}            # (open) a and l
  p_law_sign: as_printed                         # eq. 24/26 as printed (+); see docs/DESIGN.md
  derivative: {method: filter, tau: 0.01}        # (open) how alpha_i_dot is obtained
  bounds: {a1_max: 0.74, a3_max: 0.36}           # Assumption 3 as printed (a3M contradicts M_delta = 1.36)
trials: 400
traces: {keep: [10, 100]}
divergence: {max_abs_u: 1.0e+6, max_abs_state: [10.0, 10.0, 100.0]}
output: runs/paper
