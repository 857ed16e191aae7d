"""Camera frames of a run written as PNG files beside its trace, for the viewer page."""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

from domain.outcome import Telemetry
from planner.replan_loop import RunObserver
from planner.trace import Trace, TraceStep


def telemetry_dir(trace_path: Path) -> Path:
    """Return the folder of a trace's images: ``<trace stem>_telemetry`` beside it."""
    return trace_path.with_name(f"{trace_path.stem}_telemetry")


class TelemetryFiles:
    """A run observer that writes each step's images to ``<dir>/<step>/<name>.png``, then passes on."""

    def __init__(self, directory: Path, inner: RunObserver | None = None) -> None:
        self.directory = directory
        self.inner = inner

    def on_step(self, trace: Trace, step: TraceStep, telemetry: Telemetry) -> None:
        """Write the step's images and hand the step to the inner observer."""
        for name, png in telemetry.images.items():
            folder = self.directory / str(step.index)
            folder.mkdir(parents=True, exist_ok=True)
            (folder / f"{name}.png").write_bytes(png)
        if self.inner is not None:
            self.inner.on_step(trace, step, telemetry)

    def on_event(self, kind: str, payload: Mapping[str, object]) -> None:
        """Pass events on."""
        if self.inner is not None:
            self.inner.on_event(kind, payload)
