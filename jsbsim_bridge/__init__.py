"""JSBSim side of the AILC flight validation: jets from the jsbsim wheel as AILC plants.

- :mod:`jsbsim_bridge.profile` - aircraft profiles (``aircraft/*.yaml``): loading and validation
- :mod:`jsbsim_bridge.fdm` - a quiet, socket-free FDM; initial condition, trim, elevator probe
- :mod:`jsbsim_bridge.kernel` - the per-sample step (elevator limiter, autothrottle, run)
- :mod:`jsbsim_bridge.native` - JSBSim's C++ entry points (Run, property values) for compiled code
- :mod:`jsbsim_bridge.envelope` - envelope-exit status codes and messages
- :mod:`jsbsim_bridge.plant` - :class:`JSBSimPlant`, the ``jsbsim`` plant
"""

from jsbsim_bridge.plant import JSBSimPlant
from jsbsim_bridge.profile import AircraftProfile, load_profile

__all__ = ["JSBSimPlant", "AircraftProfile", "load_profile"]
