# Is there an airframe inside the Assumption-3 box of the shipped sweep for which paper_tuned
# does not learn? The same box as scenarios/sweeps/paper_tuned_assumption3.yaml (M_delta from a
# fifth to twice the paper's, Lbar_a from half to twice), searched instead of gridded.
# Run: ailc falsify paper_tuned_assumption3
name: paper_tuned_assumption3
description: >
  paper_tuned (150 trials) over its control effectiveness M_delta and lift slope Lbar_a: the
  worst case for "by the last trial rms z1 <= 10% of trial 1's, and no trial diverges", found by
  differential evolution and compared with uniform random sampling of the same budget.
base: ../paper_tuned.yaml
trials: 150
keys:
  plant.params.M_delta: {uniform: [0.27, 2.72]}       # 1/s^2; the paper's 1.36
  plant.params.Lbar_a: {uniform: [0.37, 1.48]}        # 1/s; the paper's 0.74
requirements:
  learned:                                            # the sweep's pass criterion, as a requirement
    over: trials
    at: last
    normalise: [rms_z1]
    formula: always(rms_z1 <= 0.1)
    scale: 0.1                                        # robustness in units of the bound: 1 = no error left
  no_divergence:
    over: trials
    formula: always(diverged < 0.5)
    scale: 0.5                                        # +1 when no trial diverged, -1 else
optimizer: {method: differential_evolution, seed: 1, popsize: 6, init: corners}
budget: 30
compare: random
