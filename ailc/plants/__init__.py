"""Plants: the contract (:mod:`.base`), typed facts (:mod:`.facts`), the paper's reduced model
(:mod:`.reduced`) and wrappers that sit between a controller and any plant (:mod:`.wrappers`).
The JSBSim plant lives in the ``jsbsim_bridge`` package."""

from .base import STATE_LABELS, Kernel, Plant, check_plant
from .facts import PARAM_NAMES, Assumption3, ModelParams, PlantFacts

__all__ = ["Plant", "Kernel", "check_plant", "STATE_LABELS", "PlantFacts", "ModelParams", "Assumption3",
           "PARAM_NAMES"]
