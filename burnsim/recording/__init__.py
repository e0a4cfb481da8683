"""Where a run's output goes. The simulation only knows the :class:`Recorder` interface.

This package is the only part of burnsim that imports rerun (in
:mod:`burnsim.recording.rerun_recorder` and :mod:`burnsim.recording.reader`),
and only when a recording is written or read.
"""

from burnsim.run.recorder import NullRecorder, Recorder, RunInfo

__all__ = ["NullRecorder", "Recorder", "RunInfo"]
