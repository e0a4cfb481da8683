"""The ``burnsim`` command line: :mod:`~burnsim.cli.commands` (list, show, validate, schema,
run), :mod:`~burnsim.cli.sweep` (sweep), :mod:`~burnsim.cli.recordings` (inspect, compare),
:mod:`~burnsim.cli.bench` (``burnsim bench``) and :mod:`~burnsim.cli.base` (exit codes,
signals and the one-line errors they share)."""

from burnsim.cli.commands import app, main

__all__ = ["app", "main"]
