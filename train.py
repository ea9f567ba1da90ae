"""Train the SB3 PPO baseline on ParachuteDescent-v0.

Not yet implemented: the PPO baseline comes in later work (issue 6; see
the README's status table). Until then this script says so and exits with an error.
"""

import sys

if __name__ == "__main__":
    sys.exit("train.py: the PPO baseline is not implemented yet; see README.md (Status).")
