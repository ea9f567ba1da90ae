"""parachute_env: a round parachute after deployment, as a Gymnasium environment.

The model is that of "Model for Parachute Canopy Deformation and Feedback on Descent
Properties": an inextensible elastic rod (the canopy's cross-section), two elastic cords and
a cargo, coupled to the air by lumped drag or by a 2D discrete vortex method.
"""

import os as _os

if "NUMBA_THREADING_LAYER" not in _os.environ:
    # the parallel kernels must survive a fork (gymnasium's AsyncVectorEnv forks workers on
    # Linux): GNU OpenMP, numba's usual choice there, is not fork-safe. "forksafe" picks TBB
    # if installed, else numba's own workqueue (as fast here). NUMBA_THREADING_LAYER wins.
    import numba as _numba

    _numba.config.THREADING_LAYER = "forksafe"

from .errors import ConvergenceError, InvalidParameterError, ParachuteError, SimulationError
from .params import InitialState, ParachuteParams, SolverOptions, paper_initial_state, paper_params

__version__ = "0.1.0"

ENV_ID = "ParachuteDescent-v0"


def _register():
    import gymnasium

    if ENV_ID not in gymnasium.registry:
        gymnasium.register(id=ENV_ID, entry_point="parachute_env.envs:ParachuteDescentEnv",
                           max_episode_steps=300)


_register()

__all__ = [
    "ENV_ID",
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
