"""``--env-kwargs key=value ...`` on the command lines of train.py and agents.evaluate."""

from __future__ import annotations

import ast

__all__ = ["parse_kwargs"]


def parse_kwargs(items, option: str = "--env-kwargs") -> dict:
    """{key: value} from "key=value" strings; values are Python literals where they parse
    (numbers, tuples, True), strings otherwise."""
    out = {}
    for item in items or []:
        if "=" not in item:
            raise SystemExit(f"{option}: expected key=value, got {item!r}")
        key, value = item.split("=", 1)
        try:
            out[key] = ast.literal_eval(value)
        except (ValueError, SyntaxError):
            out[key] = value
    return out
