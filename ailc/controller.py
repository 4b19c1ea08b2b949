# TEMPORARY shim while tests move to the new layout; removed before commit.
from .control.ailc import AILC, TRACE_LABELS  # noqa: F401
from .control.ailc import AILCConfig as ControllerConfig  # noqa: F401
from .control.ailc_kernel import controller_step  # noqa: F401
