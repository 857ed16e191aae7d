import numpy as np
import pytest

from domain.observation import ContactState
from primitives.contact.contact_model import (
    ContactThresholds,
    after_fumble,
    after_insert,
    after_search,
    clamp_coefficient,
    contact_coefficient,
    reposition,
    window,
)

TH = ContactThresholds()


def test_window_keeps_last_n() -> None:
    assert window([1.0, 2.0, 3.0, 4.0], 2).tolist() == [3.0, 4.0]


def test_contact_coefficient_is_sum_of_squared_normalised_residuals() -> None:
    assert contact_coefficient([11.0, 9.0], 10.0, sigma=0.5) == pytest.approx(8.0)


def test_clamp_coefficient_adds_both_axes() -> None:
    assert clamp_coefficient([1.0], [2.0], 1.0, 2.0) == pytest.approx(2.0)


def test_insert_transition_eq7() -> None:
    n = TH.window
    assert after_insert(TH.c_c * n + 1, 0.0, TH, n) is ContactState.INIT
    assert after_insert(0.0, 0.0, TH, n) is ContactState.SUCCESS
    assert after_insert(0.0, TH.c_s * n + 1, TH, n) is ContactState.PART


def test_fumble_transition_eq10() -> None:
    n = TH.window
    assert after_fumble(-1.0, 0.0, TH, n) is ContactState.PART
    assert after_fumble(-TH.drop - 1, 0.0, TH, n) is ContactState.SUCCESS
    assert after_fumble(-TH.drop - 1, TH.c_s * n + 1, TH, n) is ContactState.LOST


def test_search_transition_eq11() -> None:
    n = TH.window
    assert after_search(TH.rise - 1, 0.0, TH, n) is ContactState.LOST
    assert after_search(TH.rise + 1, 0.0, TH, n) is ContactState.SUCCESS
    assert after_search(TH.rise + 1, TH.c_s * n + 1, TH, n) is ContactState.PART


def test_reposition_eq12_puts_screw_opposite_the_force() -> None:
    sleeve = np.array([0.10, 0.20, 0.05])
    # the head pushes the sleeve towards +x, so the head lies at -x
    est = reposition(sleeve, np.array([5.0, 0.0, 0.0]), r_sleeve=0.012, r_screw=0.009)
    assert est == pytest.approx([0.10 - 0.021, 0.20, 0.05])
    assert reposition(sleeve, np.zeros(3), 0.01, 0.01) == pytest.approx(sleeve)
