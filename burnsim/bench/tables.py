"""Shared by the suites: a median timing, and the tables they print."""

from __future__ import annotations

import time

import numpy as np


def timed(solve, repeats: int) -> tuple[object, float]:
    """``solve()``'s result and the median of ``repeats`` wall times of it [s]."""
    seconds = []
    for _ in range(max(1, repeats)):
        started = time.perf_counter()
        result = solve()
        seconds.append(time.perf_counter() - started)
    return result, float(np.median(seconds))


def markdown_table(header: list[str], rows: list[list[str]]) -> str:
    """A Markdown table (what ``burnsim bench`` prints, ready for a Markdown page)."""
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(row) + " |" for row in rows]
    return "\n".join(lines)


def format_table(header: list[str], rows: list[list[str]]) -> str:
    """A plain-text table with aligned columns."""
    widths = [max(len(r[i]) for r in [header, *rows]) for i in range(len(header))]
    lines = ["  ".join(h.ljust(w) for h, w in zip(header, widths, strict=True))]
    lines += ["  ".join(c.ljust(w) for c, w in zip(r, widths, strict=True)) for r in rows]
    return "\n".join(line.rstrip() for line in lines)
