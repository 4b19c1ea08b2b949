# yaml-language-server: $schema=../../schemas/sweep.schema.json
# Which uncertainty matters? paper_tuned's airframe dispersed inside the part of the
# Assumption-3 box where it does not diverge (scenarios/sweeps/paper_tuned_assumption3.yaml),
# drawn by Saltelli's design: the Sobol' indices of the learning ratio and of pass/fail.
# Run: ailc sweep scenarios/sweeps/paper_tuned_sobol.yaml
name: paper_tuned_sobol
description: >
  paper_tuned (150 trials) with its control effectiveness M_delta, lift slope Lbar_a and pitch
  damping M_q drawn uniformly (N = 16 Saltelli samples x 5 = 80 campaigns): which of the three
  decides how far it learns?
base: ../paper_tuned.yaml
trials: 150
sensitivity: sobol
monte_carlo:
  samples: 16                                      # Saltelli's N (a power of two): N (3 + 2) cases
  seed: 1
  keys:
    plant.params.M_delta: {uniform: [1.0, 2.72]}   # 1/s^2; the paper's 1.36
    plant.params.Lbar_a: {uniform: [0.5, 1.48]}    # 1/s; the paper's 0.74
    plant.params.M_q: {uniform: [-0.2, 0.0]}       # 1/s; the paper's -0.02
pass: {rms_ratio: 0.1}                             # last rms z1 <= 10% of trial 1's, nothing diverged
