# yaml-language-server: $schema=../../schemas/sweep.schema.json
# Where does learning stop? The reduced model of paper_tuned over a grid of its control
# effectiveness a3 = M_delta and lift slope a1 = Lbar_a that crosses the controller's
# Assumption-3 bounds (paper_tuned keeps the paper's printed bounds a1 <= 0.74, a3 <= 0.36).
# Run: ailc sweep scenarios/sweeps/paper_tuned_assumption3.yaml
name: paper_tuned_assumption3
description: >
  paper_tuned (150 trials) over M_delta x Lbar_a, from a fifth to twice the paper's values:
  does the design learn when the airframe is not the one it was tuned for, and where do the
  Assumption-3 bounds of the paper stand?
base: ../paper_tuned.yaml
trials: 150
grid:
  plant.params.M_delta: [0.27, 0.68, 1.36, 2.72]     # 1/s^2; the paper's is 1.36, its bound a3M 0.36
  plant.params.Lbar_a: [0.37, 0.74, 1.48]            # 1/s; the paper's is 0.74 = its bound a1M
pass: {rms_ratio: 0.1}                               # last rms z1 <= 10% of trial 1's, nothing diverged
