"""Train the SB3 PPO baseline on ParachuteDescent-v0: ``python train.py --help``.

The code is :mod:`agents.train` (installed with the package, also as the command
``parachute-train``); this file runs it from a checkout.
"""

from agents.train import main

if __name__ == "__main__":
    main()
