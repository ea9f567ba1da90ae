"""Controllers for ParachuteDescent-v0 (passive, PD, PPO). Not yet implemented: see the
README's status table."""
