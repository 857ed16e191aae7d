"""The same tiny campaign on a local Ray instance (``ray.init(num_cpus=2)``): same rows, rerun skips."""

from __future__ import annotations

import logging
from collections.abc import Iterator
from pathlib import Path

import pytest
from campaign_fakes import library_tasks

from api.campaign.backends import make_backend
from api.campaign.results_store import open_store
from api.campaign.runner import run_campaign

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def local_ray() -> Iterator[None]:
    ray = pytest.importorskip("ray")
    ray.init(num_cpus=2, include_dashboard=False, logging_level=logging.WARNING)
    yield
    ray.shutdown()


def test_a_tiny_campaign_on_ray_stores_truth_beside_outcome(local_ray: None, tmp_path: Path) -> None:
    store = open_store(f"sqlite:///{tmp_path / 'campaign.sqlite'}")
    tasks = library_tasks("m10_single", "m10_seized")
    outcome = run_campaign(tasks, store, make_backend(2, "auto"))
    assert (outcome.done, outcome.failed, outcome.fasteners, outcome.false_removals) == (2, 0, 2, 0)
    rows = store.rows()
    assert len({t.worker for t in rows.tasks}) >= 1 and all(t.status == "done" for t in rows.tasks)
    by_fault = {f.true_fault: f for f in rows.fasteners}
    assert (by_fault["none"].outcome, by_fault["none"].in_bin) == ("removed", True)
    assert (by_fault["seized"].outcome, by_fault["seized"].truly_removed) == ("handed-over", False)

    again = run_campaign(tasks, store, make_backend(2, "auto"))
    assert (again.skipped, again.done) == (2, 0)
