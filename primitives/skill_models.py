"""The judging components skills consult inside their own control loops, chosen per cell.

Some decisions cannot wait for the planner's next grounding: locate and mate must
pick the head in each camera frame, and a turn-off must stop the moment the thread
seizes. Each such component is a protocol of ``domain/``; the classical
implementation here is the default, and the composition root (``api/``) swaps in the
learned ones of ``predicates/`` when the cell runs on the neural groundings.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from domain.detection import ScrewDetector
from domain.thread import ThreadJudge
from primitives.perception.detector import ClassicalDetector
from primitives.skills.thread_rule import ThreadRule


@dataclass(frozen=True)
class SkillModels:
    """What the skills of one cell judge their sensor data with."""

    detector: ScrewDetector = field(default_factory=ClassicalDetector)
    thread: ThreadJudge = field(default_factory=ThreadRule)  # consulted by unfasten every control cycle
