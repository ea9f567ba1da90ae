"""Controllers for ParachuteDescent-v0 and their evaluation.

- :mod:`agents.controllers`: passive and PD controllers with the SB3 ``predict`` interface.
- :mod:`agents.evaluate`: ``python -m agents.evaluate`` compares them over seeded episodes.
- :mod:`agents.tune_pd`: ``python -m agents.tune_pd`` tunes the PD gains by random search.
- :mod:`agents.ppo`: the SB3 PPO baseline (``python train.py``) and ``PPOPolicy``, which loads
  a run folder such as ``agents/pretrained/ppo_parachute``.
"""
