import numpy as np
import pytest

from primitives.perception.kalman_pose import PoseKalman, measurement_noise


def test_single_update_matches_scalar_kalman_gain() -> None:
    kf = PoseKalman.from_prior(np.zeros(3), np.array([0, 0, 1.0]), position_std=0.004, normal_std=0.1)
    r = measurement_noise(0.001, 0.002, 0.05, np.array([0, 0, 1.0]))
    kf.update(np.array([0.003, 0.0, 0.0, 0.0, 0.0, 1.0]), r)
    gain = 0.004**2 / (0.004**2 + 0.001**2)
    assert kf.position[0] == pytest.approx(gain * 0.003)
    assert kf.covariance[0, 0] == pytest.approx((1 - gain) * 0.004**2)
    assert kf.covariance[2, 2] == pytest.approx(0.004**2 * 0.002**2 / (0.004**2 + 0.002**2))


def test_loop_converges_and_variance_stop_condition() -> None:
    rng = np.random.default_rng(5)
    truth = np.array([0.1, -0.2, 0.05])
    normal = np.array([0.0, 0.0, 1.0])
    kf = PoseKalman.from_prior(truth + 0.004, normal, position_std=0.005, normal_std=0.2)
    r = measurement_noise(0.0005, 0.0008, 0.02, normal)
    stds = []
    while not kf.converged(0.0002):
        z = np.concatenate([truth + rng.multivariate_normal(np.zeros(3), r[:3, :3]), normal])
        kf.update(z, r)
        stds.append(kf.position_std())
        assert kf.updates < 50
    assert all(a > b for a, b in zip(stds, stds[1:], strict=False))
    assert np.linalg.norm(kf.position - truth) < 0.0006
    assert np.linalg.norm(kf.normal) == pytest.approx(1.0)


def test_measurement_noise_is_anisotropic_along_normal() -> None:
    n = np.array([1.0, 0.0, 0.0])
    r = measurement_noise(0.001, 0.003, 0.01, n)
    assert r[0, 0] == pytest.approx(0.003**2)
    assert r[1, 1] == pytest.approx(0.001**2)
    assert r[4, 4] == pytest.approx(0.01**2)
