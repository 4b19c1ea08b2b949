"""Plants: the contract (:mod:`.base`: :class:`~ailc.plants.base.Plant`, ``check_plant``), typed
facts (:mod:`.facts`), the paper's reduced model (:mod:`.reduced`, its compiled functions in
:mod:`.reduced_kernel`), wrappers between a controller and any plant (:mod:`.wrappers`), the
scenario's disturbances around any plant (:mod:`.disturbed`). The JSBSim plant lives in the
``jsbsim_bridge`` package. Nothing is imported here: a kernel module of this package is
imported without the contract."""
