# yaml-language-server: $schema=../../schemas/probability.schema.json
# How likely is paper_tuned to miss its second-trial tracking bound when its control
# effectiveness M_delta and lift slope Lbar_a are each known to 10% (one standard deviation)?
# The failure lies beyond -3.7 sd of Lbar_a: P(violation) near 1e-4, about 1e5 campaigns for
# crude Monte Carlo at a c.o.v. of 0.3; importance sampling around FORM's design point needs a
# few hundred (benchmarks/probability.py checks it against a quadrature of the boundary).
# Run: ailc probability paper_tuned_learning
name: paper_tuned_learning
description: >
  paper_tuned (2 trials of 2 pi s) with M_delta ~ N(1.36, 0.136) 1/s^2 and Lbar_a ~ N(0.74,
  0.074) 1/s, independent: the probability that the rms flight-path error of trial 2 exceeds
  0.0298 rad (1.7 deg).
base: ../paper_tuned.yaml
trials: 2
keys:
  plant.params.M_delta: {normal: [1.36, 0.136]}      # 1/s^2; the paper's 1.36, 10%
  plant.params.Lbar_a: {normal: [0.74, 0.074]}       # 1/s; the paper's 0.74, 10%
requirements:
  tracking:
    over: trials
    at: last
    formula: always(rms_z1 <= 0.0298)                # rad, trial 2's rms z1
    scale: 0.0298
method: form_is
budget: 4000
seed: 1
batch: 100
target_cov: 0.1
