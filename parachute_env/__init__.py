"""parachute_env: a round parachute after deployment, as a Gymnasium environment.

The model is that of "Model for Parachute Canopy Deformation and Feedback on Descent
Properties": an inextensible elastic rod (the canopy's cross-section), two elastic cords and
a cargo, coupled to the air by lumped drag or by a 2D discrete vortex method.
"""

from .errors import ConvergenceError, InvalidParameterError, ParachuteError, SimulationError
from .params import InitialState, ParachuteParams, SolverOptions, paper_initial_state, paper_params

__version__ = "0.1.0"

__all__ = [
    "ConvergenceError",
    "InitialState",
    "InvalidParameterError",
    "ParachuteError",
    "ParachuteParams",
    "SimulationError",
    "SolverOptions",
    "__version__",
    "paper_initial_state",
    "paper_params",
]
