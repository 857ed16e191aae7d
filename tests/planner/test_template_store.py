from pathlib import Path

from unified_planning.engines import PlanGenerationResultStatus

from api.run_program import replan_loop
from domain.ground_action import GroundAction
from domain.state import Fact
from planner.pack_planner import Template
from planner.replan_loop import LoopConfig
from planner.template_store import TemplateStore, store_path
from sim.doubles.scripted_cell import ScriptedCell

SIGNATURE = ("screw", frozenset({Fact("is-screw", ("f",)), Fact("mounted", ("nut-runner",))}))
PLAN = (GroundAction("locate", ("f",)), GroundAction("mate", ("f",)))
TEMPLATE = Template(PLAN, PlanGenerationResultStatus.SOLVED_SATISFICING)


def test_a_template_written_by_one_store_is_read_by_another(tmp_path: Path) -> None:
    path = tmp_path / "t.jsonl"
    TemplateStore(path)[SIGNATURE] = TEMPLATE
    again = TemplateStore(path)
    assert again[SIGNATURE] == TEMPLATE and len(again) == 1


def test_a_torn_or_foreign_line_is_skipped_not_trusted(tmp_path: Path) -> None:
    path = tmp_path / "t.jsonl"
    TemplateStore(path)[SIGNATURE] = TEMPLATE
    with path.open("a", encoding="utf-8") as f:
        f.write('{"kind": "screw", "facts": [], "plan": [["mate", "f"]], "status": "NOPE"}\n{"kind":')
    store = TemplateStore(path)
    assert len(store) == 1 and store.skipped == 2


def test_the_file_is_named_by_domain_engine_and_versions(tmp_path: Path) -> None:
    a = store_path("(define (domain a))", "pyperplan", tmp_path)
    assert a != store_path("(define (domain b))", "pyperplan", tmp_path)
    assert a != store_path("(define (domain a))", "tamer", tmp_path)
    assert "-pyperplan-up" in a.name


def test_a_second_process_plans_from_the_stored_templates(tmp_path: Path) -> None:
    def run() -> int:
        cell = ScriptedCell.random_pack(3, seed=2)
        loop = replan_loop(cell, LoopConfig(), templates=TemplateStore(tmp_path / "shared.jsonl"))
        return sum(s.solver_calls for s in loop.run().steps)

    assert run() > 0
    assert run() == 0  # a new loop (as a new process) solves nothing again
