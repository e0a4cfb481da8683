"""``burnsim.record``: run a config and record it, to a file, live, or both, from Python."""

from __future__ import annotations

import warnings
from pathlib import Path

from burnsim.config import Experiment
from burnsim.errors import BurnsimError
from burnsim.recording.sinks import DEFAULT_PORT, DEFAULT_URL, Live, LiveSession
from burnsim.run.simulate import Result, runnable, simulate

#: The servers a notebook's viewers read their runs from, kept while the kernel runs.
SERVED: list[LiveSession] = []


def record(config: Experiment | dict, path: str | Path | None = None, *,
           spawn: bool = False, connect: str | bool | None = None, notebook: bool = False,
           port: int = DEFAULT_PORT, force: bool = False, steps: int | None = None) -> Result:
    """Run ``config`` (as :func:`burnsim.simulate`) and record it as ``burnsim run`` does:
    the same entities, properties and layout.

    Args:
        config: an :class:`~burnsim.Experiment` (from :func:`burnsim.load_experiment`) or
            a dict of its fields.
        path: the ``.rrd`` file to write; None for a run only watched live.
        spawn: start a Rerun viewer (listening on ``port``) and stream the run to it.
        connect: stream the run to a running viewer or server: its URL, or True for
            Rerun's default (``rerun+http://127.0.0.1:9876/proxy``).
        notebook: show a Rerun viewer in the notebook cell (``pip install
            "burnsim[notebook]"``), streamed to as the run computes: a gRPC server on
            ``port`` that this process hosts, which the cell's viewer reads.
        port: the port of the viewer ``spawn`` starts, or of the notebook's server.
        force: replace an existing file at ``path``.
        steps: run this many steps instead of the config's.

    Returns the run's :class:`~burnsim.Result`. Raises a
    :class:`~burnsim.BurnsimError` for bad input, an unwritable path or an existing file
    without ``force``, or a viewer that cannot be reached, before anything runs; a
    :class:`~burnsim.NonFiniteStateError` for a run that leaves the physical (its
    recording so far is kept).
    """
    from burnsim.recording.rerun_recorder import RerunRecorder

    config = runnable(config, steps)
    if connect is True:
        connect = DEFAULT_URL
    live = Live(spawn=spawn, connect=connect or None, serve=notebook, port=port)
    if path is None and not live.wanted:
        raise BurnsimError("record(): give a path, spawn=True, connect=URL or notebook=True")
    if notebook:
        try:
            import rerun_notebook  # noqa: F401 - the widget that rerun.notebook.Viewer wraps
            from rerun.notebook import Viewer
        except ImportError:
            raise BurnsimError('record(notebook=True) needs the notebook viewer: pip install '
                               '"burnsim[notebook]"') from None
    if path is not None:
        path = Path(path)
        if path.suffix != ".rrd" or path.is_dir():
            raise BurnsimError(f"record(): path {path}: must be a .rrd file's path")
        path.parent.mkdir(parents=True, exist_ok=True)
    session = LiveSession(live, web=False) if live.wanted else None
    if notebook:
        SERVED.append(session)  # the cell's viewer reads the run from it after the call
        Viewer(url=session.url).display()
    recorder = RerunRecorder(path, config, session)
    try:
        recorder.reserve(replace=force)
    except BurnsimError as exc:
        raise BurnsimError(f"record(): {exc}".replace("--force", "force=True")) from None
    result = simulate(config, recorder=recorder)
    if recorder.live_lost:
        warnings.warn(recorder.live_lost, RuntimeWarning, stacklevel=2)
    return result
