"""The shipped models run inference on one CPU thread, in every process that loads them.

Each call is small (a 24-cycle series, a 160×120 image, a crop): torch's intra-op pool costs more
in hand-offs than it saves, worst when the simulator or another campaign worker holds the other
core (the thread-state model took 8.7 ms per call on two threads beside a busy core, 0.30 ms on
one). One thread also fixes the order of the float sums, so a run gives the same probabilities
on a 2-core CI machine and on a 16-core workstation (docs/architecture.md, Determinism). Training sets its own
thread count for its own work and puts this one back.
"""

from __future__ import annotations

import torch

INFERENCE_THREADS = 1


def pin_inference_threads() -> None:
    """Run torch inference in this process on :data:`INFERENCE_THREADS` (idempotent)."""
    if torch.get_num_threads() != INFERENCE_THREADS:
        torch.set_num_threads(INFERENCE_THREADS)
