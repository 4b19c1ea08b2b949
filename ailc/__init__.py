"""Adaptive iterative learning control (Zhang, Tian, Yan 2022) and its flight validation.

Modules, one concept each:

- :mod:`ailc.reduced_model` - the paper's strict-feedback model (eq. 2/39) as a Plant
- :mod:`ailc.plant` - the Plant contract shared with ``jsbsim_bridge``
- :mod:`ailc.rbf` - Gaussian radial-basis-function networks
- :mod:`ailc.laws` - the paper's equations (4), (21)-(26) as plain functions
- :mod:`ailc.controller` - the sampled-data AILC controller (holds the learned estimates)
- :mod:`ailc.reference` - reference trajectories y_r(t)
- :mod:`ailc.trial` - the one per-sample trial loop
- :mod:`ailc.campaign` - trials k = 1..K, divergence handling, checkpoints, resume
- :mod:`ailc.results` - the result type, saved and loaded
- :mod:`ailc.scenario` - scenario YAML schema and validation
- :mod:`ailc.plots`, :mod:`ailc.report` - figures and the Markdown report
- :mod:`ailc.cli` - the ``ailc`` command
"""

__version__ = "0.1.0"
