"""Open-loop replay of the paper's two simulations (Sec. V): figures 1-12, CSV time series,
summaries, and replay of recorded actions. Command line: ``parachute-replay`` or
``python -m parachute_env.replay`` (see :func:`parachute_env.replay.cli.main`)."""

from .cli import main, replay
from .run import COLUMNS, Run, load_actions, run_scenario
from .summary import summarize

__all__ = ["COLUMNS", "Run", "load_actions", "main", "replay", "run_scenario", "summarize"]
