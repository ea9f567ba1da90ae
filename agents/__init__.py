"""Controllers for ParachuteDescent-v0 and their evaluation.

- :mod:`agents.controllers`: passive and PD controllers with the SB3 ``predict`` interface.
- :mod:`agents.evaluate`: ``python -m agents.evaluate`` compares them over seeded episodes.
- :mod:`agents.tune_pd`: ``python -m agents.tune_pd`` tunes the PD gains by random search.

The SB3 PPO baseline (``agents/ppo.py``, ``train.py``) is not implemented yet.
"""
