# yaml-language-server: $schema=../schemas/scenario.schema.json
# The closest variant of the paper's simulation in which learning works (see README,
# "What differs from the paper"). Every change from scenarios/paper.yaml is marked CHANGED;
# each one was found necessary by removing it (docs/DESIGN.md, "Ablation").
name: paper_tuned
description: >
  The paper's section-4 model, gains, RBF networks and initial estimates, with five changes
  that make the sampled design learn over 400 trials: the Lyapunov-consistent P-law sign, a
  floor on Delta_k (1/Delta_k <= 10), an upper bound S_hat <= 1 (projection), a reference
  faded in so that y_r_dot(0) = 0 matches the resting initial state, and a slower command
  filter (tau = 50 ms); sampled at 1 kHz.
plant:
  type: reduced
  params: {Lbar_0: -0.1, Lbar_a: 0.74, M_alpha: 0.1, M_q: -0.02, M_delta: 1.36, VT: 200.0, g: 9.8}
  uncertainty:
    Delta1: [{amp: 0.01, sin: 2.0}]              # 0.01 sin 2t
    Delta2: [{amp: 0.1, cos: 2.0}]               # 0.1 cos 2t
    Delta3: [{amp: 0.05, sin: 1.0, cos: 2.0}]    # 0.05 sin t cos 2t
  substeps: 1                                    # RK4 at 1 ms: error < 1e-10 rad per trial (tests)
  initial_state: [0.0, 0.0, 0.0]
reference: {amplitude: 1.0, omega: 1.0, ramp_tau: 0.3}   # CHANGED: y_r = (1 - exp(-t/0.3))^2 sin t (rad)
time:
  T: 6.283185307179586                           # (open) one period of sin t, s
  dt: 0.001                                      # (open) 1 kHz sampled controller, s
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
  bounds: {a1_max: 0.74, a3_max: 0.36}           # Assumption 3 as printed (a3M contradicts M_delta = 1.36)
trials: 400
traces: {keep: [10, 100]}
divergence: {max_abs_u: 1.0e+6, max_abs_state: [10.0, 10.0, 100.0]}
output: runs/paper_tuned
