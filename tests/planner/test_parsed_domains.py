"""The parsed-domain cache: a repeated domain is parsed once per process, each problem built afresh."""

from __future__ import annotations

import pytest

import domain
from domain.errors import PddlError
from planner.engines import SOLVED, solve
from planner.pddl_text import ParsedDomains, read_pddl

PROBLEM = """(define (problem one) (:domain unfasten-disassembly) (:objects {f} - fastener)
 (:init (is-screw {f}) (turns nut-runner {f}) (mounted nut-runner) (hand-empty) (tool-idle))
 (:goal (done {f})))"""


def test_a_repeated_domain_is_parsed_once_and_each_problem_is_its_own() -> None:
    cache = ParsedDomains()
    text = domain.domain_text()
    first = read_pddl(text, PROBLEM.format(f="s1"), domains=cache)
    second = read_pddl(text, PROBLEM.format(f="s2"), domains=cache)
    assert cache.hits == 1
    assert [o.name for o in first.all_objects if o.name.startswith("s")] == ["s1"]
    assert [o.name for o in second.all_objects if o.name.startswith("s")] == ["s2"]
    for problem in (first, second):
        assert solve(problem, "pyperplan", 30.0).status in SOLVED


def test_the_key_is_the_content_not_the_object() -> None:
    cache = ParsedDomains()
    text = domain.domain_text()
    read_pddl(text, PROBLEM.format(f="s1"), domains=cache)
    read_pddl("".join(text), PROBLEM.format(f="s1"), domains=cache)
    read_pddl(text.replace("(tool-idle)", "(tool-idle)", 1) + "\n", PROBLEM.format(f="s1"), domains=cache)
    assert cache.hits == 1  # the same text hits; any change of the text is another domain


def test_the_least_recently_used_domain_goes_first() -> None:
    cache = ParsedDomains(size=1)
    text = domain.domain_text()
    read_pddl(text, PROBLEM.format(f="s1"), domains=cache)
    read_pddl(text + " ", PROBLEM.format(f="s1"), domains=cache)
    read_pddl(text, PROBLEM.format(f="s1"), domains=cache)
    assert cache.hits == 0


def test_errors_still_name_the_text_they_are_in() -> None:
    cache = ParsedDomains()
    text = domain.domain_text()
    read_pddl(text, PROBLEM.format(f="s1"), domains=cache)
    with pytest.raises(PddlError) as caught:
        read_pddl(text, PROBLEM.format(f="s1").replace("(done s1)", "(gone s1)"), domains=cache)
    assert caught.value.source == "problem.pddl"
