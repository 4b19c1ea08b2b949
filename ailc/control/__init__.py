"""Controllers: the contract (:mod:`.base`) and the paper's AILC (:mod:`.ailc`, with its compiled
kernel in :mod:`.ailc_kernel` and its report texts in :mod:`.ailc_findings`)."""

from .base import COMMON_TRACE, Controller, check_controller

__all__ = ["Controller", "COMMON_TRACE", "check_controller"]
