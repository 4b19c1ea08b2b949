"""Controllers: the contract (:mod:`.base`: :class:`~ailc.control.base.Controller`,
``check_controller``), the paper's AILC (:mod:`.ailc`, its settings in :mod:`.ailc_config`, its
compiled kernel in :mod:`.ailc_kernel` with its slots in :mod:`.ailc_layout`, its report texts in
:mod:`.ailc_findings`) and the baselines (:mod:`.no_learning`, :mod:`.pd_ilc`, :mod:`.lqr`).
Nothing is imported here: a kernel module of this package is imported without the contract."""
