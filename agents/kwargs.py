"""``--env-kwargs key=value ...`` on the command lines of train.py and agents.evaluate."""

from __future__ import annotations

import ast

__all__ = ["check_env_kwargs", "parse_kwargs"]

# YAML's words, as RL Zoo's users write them, besides Python's literals
_WORDS = {"true": True, "false": False, "none": None, "null": None}


def parse_kwargs(items, parser, option: str = "--env-kwargs") -> dict:
    """{key: value} from "key=value" strings; values are Python literals where they parse
    (numbers, tuples, True), true/false/none/null in any case as True/False/None, strings
    otherwise. A malformed or repeated item is ``parser.error``."""
    out = {}
    for item in items or []:
        if "=" not in item:
            parser.error(f"{option}: expected key=value, got {item!r}")
        key, value = item.split("=", 1)
        if key in out:
            parser.error(f"{option}: {key!r} given twice")
        word = value.strip().lower()
        if word in _WORDS:
            out[key] = _WORDS[word]
            continue
        try:
            out[key] = ast.literal_eval(value)
        except (ValueError, SyntaxError):
            out[key] = value
    return out


def check_env_kwargs(parser, env_kwargs: dict, reserved: tuple = ()) -> dict:
    """``env_kwargs`` if ``ParachuteDescentEnv(**env_kwargs)`` accepts them, before any run
    starts (a bad one would otherwise fail inside the vector env's worker processes); else
    ``parser.error`` with the env's own message. ``reserved``: keys the command sets
    itself."""
    from parachute_env.envs import ParachuteDescentEnv
    from parachute_env.errors import InvalidParameterError

    for key in reserved:
        if key in env_kwargs:
            parser.error(f"--env-kwargs: {key} is set by this command, not by --env-kwargs")
    try:
        ParachuteDescentEnv(**env_kwargs)
    except (TypeError, InvalidParameterError) as exc:
        parser.error(f"--env-kwargs: {exc}")
    return env_kwargs
