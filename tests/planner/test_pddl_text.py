"""Reading user PDDL: valid text reads, faults name the place and what was expected."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import pytest

from domain.errors import PddlError, UnsupportedPddlError
from planner.pddl_text import (
    ParsedDomains,
    check_readable,
    mask_comments,
    position,
    read_pddl,
    read_pddl_files,
)

DOMAIN = """(define (domain d) (:requirements :strips)
 (:predicates (p) (q))
 (:action a :parameters () :precondition (p) :effect (q)))"""
PROBLEM = """(define (problem x) (:domain d) (:init (p)) (:goal (q)))"""
EITHER_DOMAIN = """(define (domain d) (:requirements :typing) (:types a b)
 (:predicates (p ?x - (either a b)))
 (:action z :parameters (?x - a) :precondition (p ?x) :effect (not (p ?x))))"""


@dataclass(frozen=True)
class Malformed:
    name: str
    domain: str
    problem: str
    source: str
    line: int
    column: int
    says: str


MALFORMED = (
    Malformed("missing paren", DOMAIN[:-1], PROBLEM, "domain.pddl", 3, 58, "expected ')'"),
    Malformed(
        "misspelt keyword", DOMAIN.replace(":effect", ":efect"), PROBLEM, "domain.pddl", 3, 46, "expected"
    ),
    Malformed("undeclared goal", DOMAIN, PROBLEM.replace("(q))", "(r))"), "problem.pddl", 1, 53, "declared"),
    Malformed("undeclared in action", DOMAIN.replace("(q)))", "(zz)))"), PROBLEM, "domain.pddl", 3, 55, "zz"),
    Malformed("trailing paren", DOMAIN, PROBLEM + " )", "problem.pddl", 1, 58, "end of text"),
    Malformed(
        "unknown object", DOMAIN, PROBLEM.replace("(:init (p))", "(:init (p o))"), "problem.pddl", 1, 43, "o"
    ),
)


@dataclass(frozen=True)
class Unreadable:
    name: str
    domain: str
    problem: str
    requirement: str


UNREADABLE = (
    Unreadable(
        "derived", DOMAIN.replace("(:action", "(:derived (q) (p))\n (:action"), PROBLEM, ":derived-predicates"
    ),
    Unreadable(
        "either",
        EITHER_DOMAIN,
        "(define (problem x) (:domain d) (:objects o - a) (:init (p o)) (:goal (not (p o))))",
        "either types",
    ),
    Unreadable(
        "total-time",
        DOMAIN,
        PROBLEM.replace("(:goal (q)))", "(:goal (q)) (:metric minimize (total-time)))"),
        "total-time metric",
    ),
    Unreadable(
        "unknown requirement",
        DOMAIN.replace(":strips", ":strips :object-fluentz"),
        PROBLEM,
        ":object-fluentz",
    ),
)


def test_valid_text_reads_into_a_problem() -> None:
    problem = read_pddl(DOMAIN, PROBLEM)
    assert [a.name for a in problem.actions] == ["a"]
    assert len(problem.goals) == 1


def test_the_project_domain_reads(tmp_path: Path) -> None:
    domain = Path(__file__).parents[2] / "domain" / "disassembly.pddl"
    problem_file = tmp_path / "p.pddl"
    problem_file.write_text(
        "(define (problem one) (:domain unfasten-disassembly) (:objects s1 - fastener)"
        " (:init (is-screw s1) (turns nut-runner s1) (mounted nut-runner) (hand-empty) (tool-idle))"
        " (:goal (done s1)))"
    )
    problem = read_pddl_files(domain, problem_file)
    assert "unfasten" in {a.name for a in problem.actions}


@pytest.mark.parametrize("case", MALFORMED, ids=lambda c: c.name)
def test_malformed_text_names_source_line_column_and_expectation(case: Malformed) -> None:
    with pytest.raises(PddlError) as info:
        read_pddl(case.domain, case.problem)
    error = info.value
    assert (error.source, error.line, error.column) == (case.source, case.line, case.column)
    assert case.says in error.detail
    assert str(error).startswith(f"{case.source}:{case.line}:{case.column}: ")


@pytest.mark.parametrize("case", UNREADABLE, ids=lambda c: c.name)
def test_unreadable_construct_is_named_before_parsing(case: Unreadable) -> None:
    with pytest.raises(UnsupportedPddlError) as info:
        read_pddl(case.domain, case.problem)
    assert info.value.requirement == case.requirement


def test_constructs_inside_comments_are_ignored() -> None:
    commented = DOMAIN.replace("(:action", "; (:derived (q) (p)) (either a b)\n (:action")
    assert read_pddl(commented, PROBLEM).actions


def test_source_names_are_used_in_errors() -> None:
    with pytest.raises(PddlError) as info:
        read_pddl(DOMAIN[:-1], PROBLEM, domain_source="mine.pddl")
    assert info.value.source == "mine.pddl"


def test_reader_crashes_become_pddl_errors() -> None:
    with pytest.raises(PddlError):
        read_pddl("(define (domain d))", "(define (problem x) (:domain d) (:goal (and)))(")


def test_mask_comments_keeps_offsets() -> None:
    text = "(a ; b\n c)"
    assert len(mask_comments(text)) == len(text)
    assert "b" not in mask_comments(text)


def test_position_is_one_based() -> None:
    assert position("ab\ncd", 0) == (1, 1)
    assert position("ab\ncd", 4) == (2, 2)


def test_check_readable_accepts_durative_actions() -> None:
    check_readable("(define (domain d) (:requirements :durative-actions))", "d.pddl")


def test_a_cached_domain_reads_every_problem_as_a_fresh_parse_does() -> None:
    ipc = Path(__file__).parents[1] / "api" / "data" / "ipc"
    domains = ParsedDomains()
    for folder in sorted(p for p in ipc.iterdir() if p.is_dir())[:6]:
        domain = (folder / "domain.pddl").read_text()
        for problem_file in sorted(folder.glob("prob*.pddl"))[:2]:
            problem = problem_file.read_text()
            for _ in range(2):  # the second read comes from the cache
                assert read_pddl(domain, problem, domains=domains) == read_pddl(domain, problem)
    assert domains.hits >= 6
