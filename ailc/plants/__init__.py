"""Plants (layer 2): the contract (:mod:`.base`: :class:`~ailc.plants.base.Plant`, ``check_plant``),
typed facts (:mod:`.facts`), what a plant adds to judging and reporting (:mod:`.companion`), the
paper's reduced model (:mod:`.reduced`, eq. 2/39; its compiled step in :mod:`ailc.kernels.reduced`),
wrappers between a controller and any plant (:mod:`.wrappers`), the scenario's disturbances
(:mod:`.disturbances`) around any plant (:mod:`.disturbed`). The JSBSim plant is the
``jsbsim_bridge`` package, a plug-in at this layer. Nothing is imported here."""
