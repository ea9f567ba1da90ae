"""Classical controllers for ParachuteDescent-v0 with the SB3 ``predict`` interface.

Both act on the observation vector of :class:`parachute_env.envs.ParachuteDescentEnv`
(index 0 pitch, 1 pitch rate, 2 swing, 3 swing rate) and return actions in [-1, 1]^2.
"""

from __future__ import annotations

import numpy as np

__all__ = ["DEFAULT_PD_GAINS", "LUMPED_PD_GAINS", "PDController", "PassiveController",
           "pd_for"]

#: PD gains (pitch, pitch rate, swing, swing rate) from ``python -m agents.tune_pd`` in the
#: env's default mode (vortex aerodynamics; random search, 50 candidates, random scenario,
#: seeds 1000-1003, 30 s episodes)
DEFAULT_PD_GAINS = (-7.51, -4.23, 1.72, 1.08)
#: the same in lumped mode (``--env-kwargs aero=lumped --candidates 80 --seeds 1000 ...
#: 1007``)
LUMPED_PD_GAINS = (-0.48, -1.43, -1.53, 1.73)


class _Controller:
    def _act(self, obs: np.ndarray) -> np.ndarray:
        raise NotImplementedError

    def predict(self, observation, state=None, episode_start=None, deterministic=True):
        """SB3-style: actions for one observation (12,) or a batch (n, 12); returns
        (actions, None)."""
        obs = np.asarray(observation, dtype=np.float64)
        single = obs.ndim == 1
        batch = obs[None, :] if single else obs
        actions = np.array([self._act(o) for o in batch], dtype=np.float32)
        return (actions[0] if single else actions), None


class PassiveController(_Controller):
    """Risers held at their rest length (action 0)."""

    def _act(self, obs):
        return np.zeros(2)


class PDController(_Controller):
    """Differential riser command u = kp psi + kd psi' + ks swing + kds swing', applied as
    (u, -u): one riser shortens while the other lengthens, tilting the canopy.

    Parameters
    ----------
    gains : (kp, kd, ks, kds)
        Per rad and per rad/s; default :data:`DEFAULT_PD_GAINS`.
    """

    def __init__(self, gains=DEFAULT_PD_GAINS):
        self.gains = np.asarray(gains, dtype=float)
        if self.gains.shape != (4,) or not np.all(np.isfinite(self.gains)):
            from parachute_env import InvalidParameterError

            raise InvalidParameterError("gains", gains, "must be four finite numbers")

    def _act(self, obs):
        u = float(self.gains @ obs[:4])
        return np.clip(np.array([u, -u]), -1.0, 1.0)


def pd_for(env_kwargs=None) -> PDController:
    """The PD controller tuned for the env that ``env_kwargs`` make: the lumped gains for
    ``aero="lumped"``, the default mode's otherwise."""
    lumped = (env_kwargs or {}).get("aero") == "lumped"
    return PDController(LUMPED_PD_GAINS if lumped else DEFAULT_PD_GAINS)
