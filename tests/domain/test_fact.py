"""Facts: value semantics, order, and a hash that survives pickling into another process."""

from __future__ import annotations

import os
import pickle
import subprocess
import sys
from pathlib import Path

from domain.state import Fact

ROOT = Path(__file__).parents[2]


def test_facts_compare_by_value_and_sort_by_predicate_then_arguments() -> None:
    a, b = Fact("located", ("s1",)), Fact("located", ("s1",))
    assert a == b and a is not b and hash(a) == hash(b)
    assert Fact("located", ("s2",)) != a and Fact("mounted", ("s1",)) != a
    assert sorted([Fact("mate", ("s2",)), Fact("aimed", ("s9",)), Fact("mate", ("s1",))]) == [
        Fact("aimed", ("s9",)),
        Fact("mate", ("s1",)),
        Fact("mate", ("s2",)),
    ]
    assert a != ("located", ("s1",))  # a tuple with the same fields is not a fact
    assert {a: 1}[b] == 1


def test_a_fact_pickled_in_a_process_with_another_hash_seed_is_found_in_sets() -> None:
    # string hashes differ between processes: the cached hash must be recomputed on arrival
    code = (
        "import pickle, sys; from domain.state import Fact; "
        "sys.stdout.buffer.write(pickle.dumps(Fact('obstructs', ('o1', 's1'))))"
    )
    env = {**os.environ, "PYTHONHASHSEED": "12345", "PYTHONPATH": str(ROOT)}
    pickled = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, check=True).stdout
    arrived = pickle.loads(pickled)
    assert arrived == Fact("obstructs", ("o1", "s1"))
    assert hash(arrived) == hash(Fact("obstructs", ("o1", "s1")))
    assert arrived in {Fact("obstructs", ("o1", "s1"))}
