"""Controllers (layer 3): the contract (:mod:`.base`: :class:`~ailc.controllers.base.Controller`,
``check_controller``), the paper's AILC (:mod:`.ailc`, its settings in :mod:`.ailc_config`, its
report texts in :mod:`.ailc_findings`, its networks in :mod:`.rbf`; its compiled step is
:mod:`ailc.kernels.ailc`) and the baselines (:mod:`.no_learning`, :mod:`.pd_ilc`, :mod:`.lqr`,
:mod:`.pid`, on the linear design model of :mod:`.linear_design`). Nothing is imported here."""
