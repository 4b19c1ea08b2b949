# Does paper_tuned's learned control stay within a limit on u in its last trial? A box where
# the worst case is inside, not at a corner: |u| in trial 20 peaks near a reference frequency of
# 1.1 rad/s with a large amplitude, and 2.5% of the box (5 of 200 uniform Monte Carlo cases,
# 95%: 0.8-5.7%: benchmarks/falsify_search.py) exceeds |u| <= 870; none of the 8 corners does
# (the least corner's robustness is +0.45). First violation, median of seeds 1-5 / 6-10 (80
# evaluations, corners off): tpe (the default) 13 / 23, gp 25 / 5, random 22 / 48: the band is
# narrow, and a model finds it by chance as random sampling does.
# Run: ailc falsify paper_tuned_elevator_box
name: paper_tuned_elevator_box
description: >
  paper_tuned (20 trials) over the reference frequency and amplitude and the gain c3: the worst
  case for "in the last trial |u| <= 870 (the reduced model's control input), and no trial
  diverges", where 2-4% of the box fails and no corner does; a search compared with uniform
  random sampling of the same budget.
base: ../paper_tuned.yaml
trials: 20
keys:
  reference.omega: {uniform: [0.3, 4.0]}              # rad/s; the paper's 1
  reference.amplitude: {uniform: [0.6, 1.4]}          # rad; the paper's 1
  controller.c3: {uniform: [30, 50]}                  # the paper's 40
requirements:
  elevator:
    over: trace
    trials: last
    formula: always(abs(u) <= 870)
    scale: 870                                        # robustness in units of the limit
  no_divergence:
    over: trials
    formula: always(diverged < 0.5)
    scale: 0.5
budget: 80
compare: random
