# Where in this box does paper_tuned learn worst? A box where the answer is inside, not at a
# corner: the learning ratio is worst near a reference frequency of 1.8 rad/s and at the box's
# low lift slope, and 3.5% of the box (7 of 200 uniform Monte Carlo cases, 95%: 1.4-7.1%:
# benchmarks/falsify_search.py) fails "by trial 20, rms z1 <= 24% of trial 1's"; none of the
# 16 corners does (the least corner's robustness is +0.67). First violation, median of seeds 1-5 /
# 6-10 (80 evaluations, corners off): tpe (the default) 10 / 16, gp 9 / 13, random 41 / 41.
# Run: ailc falsify paper_tuned_learning_box
name: paper_tuned_learning_box
description: >
  paper_tuned (20 trials) over the reference frequency, the control effectiveness M_delta, the
  lift slope Lbar_a and the gain c1: the worst case for "by the last trial rms z1 <= 24% of
  trial 1's, and no trial diverges", where 2-4% of the box fails and no corner does; a
  search compared with uniform random sampling of the same budget.
base: ../paper_tuned.yaml
trials: 20
keys:
  reference.omega: {uniform: [0.3, 4.0]}              # rad/s; the paper's 1
  plant.params.M_delta: {uniform: [1.0, 2.0]}         # 1/s^2; the paper's 1.36
  plant.params.Lbar_a: {uniform: [0.55, 1.0]}         # 1/s; the paper's 0.74
  controller.c1: {uniform: [18, 30]}                  # the paper's 23
requirements:
  learned:
    over: trials
    at: last
    normalise: [rms_z1]
    formula: always(rms_z1 <= 0.24)
    scale: 0.24                                       # robustness in units of the bound
  no_divergence:
    over: trials
    formula: always(diverged < 0.5)
    scale: 0.5                                        # +1 when no trial diverged, -1 else
budget: 80
compare: random
