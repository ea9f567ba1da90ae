"""Controllers for ParachuteDescent-v0 and their evaluation.

- :mod:`agents.controllers`: passive and PD controllers with the SB3 ``predict`` interface.
- :mod:`agents.evaluate`: ``python -m agents.evaluate`` compares them over seeded episodes.
- :mod:`agents.tune_pd`: ``python -m agents.tune_pd`` tunes the PD gains by random search.
- :mod:`agents.ppo`: the SB3 PPO baseline and ``PPOPolicy``, which loads a run folder such
  as ``agents/pretrained/ppo_parachute``.
- :mod:`agents.train`: ``python train.py`` (or ``parachute-train``) trains it.

The package is installed with ``parachute_env`` (``pip install -e .``, with the ``train``
extra for PPO), its hyperparameters and the shipped policy included, so these commands run
from any folder. Its top-level name ``agents`` is generic: in an environment that has
another package of that name, run from a checkout instead.
"""
