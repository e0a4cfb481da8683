"""Where a run's output goes. The simulation only knows the :class:`Recorder` interface.

This package is the only part of burnsim that imports rerun (in
:mod:`~burnsim.recording.rerun_recorder`, the writer; :mod:`~burnsim.recording.layout`,
its styles and blueprints; :mod:`~burnsim.recording.sinks`, its file and live viewers;
:mod:`~burnsim.recording.reader`, :mod:`~burnsim.recording.compare` and
:mod:`~burnsim.recording.overlay`), and only when a recording is written or read;
:func:`~burnsim.recording.record.record` runs and records a config from Python.
"""

from burnsim.run.recorder import NullRecorder, Recorder, RunInfo

__all__ = ["NullRecorder", "Recorder", "RunInfo"]
