"""The campaign's rich progress bar: tasks done of all, ETA, fasteners and false removals so far."""

from __future__ import annotations

from types import TracebackType

from rich.console import Console
from rich.progress import (
    BarColumn,
    MofNCompleteColumn,
    Progress,
    TaskID,
    TextColumn,
    TimeElapsedColumn,
    TimeRemainingColumn,
)

from api.campaign.fastener_facts import TaskResult
from api.campaign.tasks import CampaignTask


class CampaignProgressBar:
    """A :class:`~api.campaign.runner.CampaignProgress` drawn on stderr; use it as a context manager."""

    def __init__(self, console: Console | None = None, enabled: bool = True) -> None:
        self.console = console or Console(stderr=True)
        columns = (
            TextColumn("{task.description}"),
            BarColumn(),
            MofNCompleteColumn(),
            TimeElapsedColumn(),
            TextColumn("eta"),
            TimeRemainingColumn(),
        )
        self._bar = Progress(*columns, console=self.console, disable=not enabled)
        self._task: TaskID | None = None
        self._fasteners = 0
        self._false = 0
        self._failed = 0

    def __enter__(self) -> CampaignProgressBar:
        self._bar.start()
        return self

    def __exit__(
        self, kind: type[BaseException] | None, error: BaseException | None, trace: TracebackType | None
    ) -> None:
        self._bar.stop()

    def start(self, total: int, skipped: int) -> None:
        """Show the bar for the tasks left to run."""
        if skipped:
            self.console.print(f"{skipped} of {total} task(s) already stored: skipped", highlight=False)
        self._task = self._bar.add_task(self._description(), total=total - skipped)

    def finished(self, task: CampaignTask, result: TaskResult | None, error: str) -> None:
        """Advance by one task; count its fasteners and false removals."""
        if result is None:
            self._failed += 1
            self.console.print(
                f"[red]{task.scenario_name} seed {task.seed} failed:[/] {error}", highlight=False
            )
        else:
            self._fasteners += len(result.facts)
            self._false += sum(f.false_removal for f in result.facts)
        if self._task is not None:
            self._bar.update(self._task, advance=1, description=self._description())

    def note(self, text: str) -> None:
        """Print a line above the bar."""
        self.console.print(f"[yellow]{text}[/]", highlight=False)

    def _description(self) -> str:
        failed = f", {self._failed} failed" if self._failed else ""
        return f"{self._fasteners} fasteners, {self._false} false removals{failed}"
