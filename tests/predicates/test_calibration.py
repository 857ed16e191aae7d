import numpy as np
import torch

from predicates.calibration import expected_calibration_error, fit_temperature


def synthetic(temperature: float, n: int = 4000, seed: int = 0) -> tuple[torch.Tensor, torch.Tensor]:
    """Logits whose labels are drawn from softmax(logits / temperature): T is the true temperature."""
    gen = torch.Generator().manual_seed(seed)
    logits = torch.randn(n, 3, generator=gen) * 4.0
    labels = torch.multinomial(torch.softmax(logits / temperature, dim=1), 1, generator=gen).squeeze(1)
    return logits, labels


def test_temperature_scaling_recovers_the_temperature_that_made_the_labels():
    for true in (0.5, 1.0, 2.5):
        logits, labels = synthetic(true)
        assert abs(fit_temperature(logits, labels) - true) / true < 0.1


def test_temperature_scaling_never_changes_the_predicted_class():
    logits, labels = synthetic(2.0)
    t = fit_temperature(logits, labels)
    assert torch.equal((logits / t).argmax(dim=1), logits.argmax(dim=1))


def test_calibrated_logits_have_a_small_ece_and_overconfident_ones_a_large_one():
    logits, labels = synthetic(2.0, n=20000)
    def ece(scale: float) -> float:
        probs = torch.softmax(logits / scale, dim=1)
        confidence, predicted = probs.max(dim=1)
        return expected_calibration_error(confidence.numpy(), (predicted == labels).numpy())
    assert ece(2.0) < 0.02
    assert ece(0.5) > 0.1


def test_ece_of_hand_made_bins():
    confidence = np.array([0.9, 0.9, 0.9, 0.9, 0.6, 0.6])
    correct = np.array([True, True, True, False, True, False])
    # bin 0.9: accuracy 0.75 vs 0.9 (weight 4/6); bin 0.6: accuracy 0.5 vs 0.6 (weight 2/6)
    assert abs(expected_calibration_error(confidence, correct) - (4 / 6 * 0.15 + 2 / 6 * 0.1)) < 1e-9
    assert expected_calibration_error(np.array([]), np.array([], dtype=bool)) == 0.0
    assert expected_calibration_error(np.ones(5), np.ones(5, dtype=bool)) == 0.0
