"""Every compiled (numba) function (layer 1): the paper's laws (eq. 4, 21-26), the RBF layer, the
reduced model's step (eq. 2/39), the disturbed and metered steps, the controllers' per-sample steps and
their data layouts, the one trial loop's template, the continuous closed loop, the types a trial is
flown with, and the JIT toolbox with its cached fast paths. Imported when a trial flies, never when
a scenario is read. Nothing is imported here."""
