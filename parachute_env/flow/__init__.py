"""2D discrete vortex method for thin bodies (paper Sec. IV), usable on its own.

- :class:`VortexFlow` with :class:`FlowConfig`: the solver; ``advance`` returns
  :class:`FlowLoads`.
- :func:`fixed_body_history`: loads on a fixed body in a uniform stream over time.
"""

from .history import fixed_body_history
from .solver import FlowConfig, FlowLoads, VortexFlow

__all__ = ["FlowConfig", "FlowLoads", "VortexFlow", "fixed_body_history"]
