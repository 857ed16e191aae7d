import dataclasses
import math

import numpy as np
import pytest
import torch

from domain.detection import ScrewDetector
from domain.geometry import CameraFrame, CameraIntrinsics, Pose
from predicates.detector.detection_metrics import (
    FrameTruth,
    ScoredBox,
    average_precision,
    iou,
    recall_and_false_positives,
)
from predicates.detector.fastener_net import CHANNELS, KINDS, NAME, OUTPUTS, STRIDE, FastenerNet, features
from predicates.detector.neural_detector import decode, flats_of, load_fastener_detector, pixel_box
from predicates.model_card import WEIGHTS_DIR, ModelCard

HELD_OUT_SEED = 4242  # never a training seed (training worlds are seed · 1000 + k with seed 0)
AP50_FLOOR, AP75_FLOOR = 0.97, 0.9  # on the few fresh frames below; the bench's sets carry the 99 % target


@pytest.fixture(scope="module")
def detector():
    return load_fastener_detector()


@pytest.fixture(scope="module")
def fresh():
    from api.training.detector_scenes import DetectorScenes

    return list(DetectorScenes(HELD_OUT_SEED, "randomised").frames(24))


def test_shipped_weights_load_with_their_card(detector):
    card = ModelCard.read(NAME)
    typed: ScrewDetector = detector  # the protocol locate and mate call (checked by mypy)
    assert typed.detect.__name__ == "detect"
    assert detector.version == card.version and detector.temperature == card.temperature > 0
    assert card.parameters == sum(p.numel() for p in detector.model.parameters())
    assert (WEIGHTS_DIR / card.weights_file).stat().st_size == card.weights_bytes
    assert {"ap50", "ap75", "recall", "false_positives_per_frame", "ms_per_call"} <= set(card.metrics)
    assert card.recipe.generator.startswith("api.training.detector_scenes")
    assert card.command.startswith("unfasten train fastener-detector")


def test_all_shipped_weights_stay_small():
    assert sum(p.stat().st_size for p in WEIGHTS_DIR.glob("*.pt")) <= 5 * 1024 * 1024


def _frame(depth: np.ndarray, rgb: np.ndarray | None = None) -> CameraFrame:
    h, w = depth.shape
    pixels = np.full((h, w, 3), 128, np.uint8) if rgb is None else rgb
    intrinsics = CameraIntrinsics(w, h, 207.8, 207.8, w / 2, h / 2)
    return CameraFrame(pixels, depth.astype(np.float32), intrinsics, Pose((0, 0, 0), (0, 0, 0, 1)), 0.0)


def test_features_measure_height_above_the_median_depth_and_mark_holes():
    depth = np.full((240, 320), 0.12, np.float32)
    depth[100:120, 150:170] = 0.115  # a head 5 mm proud
    depth[0:10, 0:10] = 0.0
    image = features(_frame(depth))
    assert image.shape == (CHANNELS, 120, 160)
    height, hole = image[0], image[1]
    assert height[55, 80] == pytest.approx(0.5, abs=1e-4) and height[20, 20] == pytest.approx(0.0)
    assert hole[0:5, 0:5].all() and hole.sum() == 25 and height[0, 0] == 0.0


def test_decode_turns_a_peak_into_a_centred_box_with_its_calibrated_score():
    maps = torch.full((OUTPUTS, 60, 80), -10.0)
    maps[len(KINDS) :] = 0.0
    nut = KINDS.index("nut")
    maps[nut, 30, 40] = 2.0
    maps[len(KINDS) :, 30, 40] = torch.tensor([0.3, 0.6, math.log(20.0), math.log(18.0)])
    (peak,) = decode(maps, 2.0, 0.05)
    found = peak.detection((240, 320))
    assert found.label == "nut"
    assert found.centre_px == pytest.approx((40.3 * STRIDE, 30.6 * STRIDE))
    assert found.score == pytest.approx(1 / (1 + math.exp(-1.0)))
    x0, y0, x1, y1 = found.box
    assert (x1 - x0, y1 - y0) == (20, 18)
    assert peak.flats == pytest.approx(flats_of(20, 18)) == pytest.approx(math.sqrt(360) / 1.1)
    assert decode(maps, 2.0, 0.9) == ()  # below the score floor
    corner = dataclasses.replace(peak, u=2.0, v=1.0).detection((240, 320))
    assert corner.box[:2] == (0, 0)  # clipped to the frame


def test_average_precision_counts_ranked_hits_and_leaves_ignored_heads_out():
    truth = [FrameTruth(((10, 10, 30, 30), (50, 50, 70, 70)), ignore=((100, 100, 120, 120),))]
    perfect = [[ScoredBox((10, 10, 30, 30), 0.9), ScoredBox((51, 50, 71, 70), 0.8)]]
    assert average_precision(perfect, truth, 0.75) == pytest.approx(1.0)
    ignored = [[*perfect[0], ScoredBox((100, 100, 120, 120), 0.95)]]
    assert average_precision(ignored, truth, 0.75) == pytest.approx(1.0)
    ranked_false = [[ScoredBox((200, 200, 220, 220), 0.95), *perfect[0]]]
    assert average_precision(ranked_false, truth, 0.5) == pytest.approx(2 / 3)
    half = [[ScoredBox((10, 10, 30, 30), 0.9)]]
    assert average_precision(half, truth, 0.5) == pytest.approx(0.5)
    assert recall_and_false_positives(ranked_false, truth, 0.5, 0.5) == (1.0, 1.0)
    assert iou((0, 0, 10, 10), (5, 0, 15, 10)) == pytest.approx(1 / 3)
    assert pixel_box((3, 4, 13, 14)) == (2.5, 3.5, 12.5, 13.5)


def test_net_is_fully_convolutional_at_stride_four():
    out = FastenerNet()(torch.zeros(2, CHANNELS, 120, 160))
    assert out.shape == (2, OUTPUTS, 240 // STRIDE, 320 // STRIDE)


def _ap(detector, frames, threshold):
    found = [
        [ScoredBox(pixel_box(d.box), d.score) for d in detector.detect(f.frame, f.expected_flats_px)]
        for f in frames
    ]
    return average_precision(found, [f.truth(f.expected_flats_px) for f in frames], threshold)


def test_detector_reaches_its_floor_on_fresh_randomised_frames(detector, fresh):
    assert sum(len(f.truth(f.expected_flats_px).heads) for f in fresh) >= 24
    assert _ap(detector, fresh, 0.5) >= AP50_FLOOR
    assert _ap(detector, fresh, 0.75) >= AP75_FLOOR


def test_detections_are_heads_of_the_size_asked_for_best_first(detector, fresh):
    for item in fresh[:6]:
        found = detector.detect(item.frame, item.expected_flats_px)
        assert [d.score for d in found] == sorted((d.score for d in found), reverse=True)
        assert all(0.0 < d.score < 1.0 and d.label in KINDS for d in found)
        assert set(found) <= set(detector.detect_all(item.frame))
        assert not detector.detect(item.frame, 8.0 * item.expected_flats_px)  # no head is that wide


def test_inference_is_deterministic(detector, fresh):
    frame = fresh[0].frame
    first = detector.detect(frame, fresh[0].expected_flats_px)
    assert first == load_fastener_detector().detect(frame, fresh[0].expected_flats_px)
    dark = dataclasses.replace(frame, rgb=(frame.rgb // 2).astype(np.uint8))
    assert len(detector.detect(dark, fresh[0].expected_flats_px)) >= 1  # lighting normalised away


def test_trainer_and_bench_are_registered_under_the_model_name():
    import importlib

    from api.bench.predicates import PREDICATE_BENCHES
    from api.training.trainer import TRAINERS, trainer_for

    trainer = trainer_for(NAME)
    assert trainer is TRAINERS[NAME] and trainer.predicates == ()
    for entry in (trainer.entry, PREDICATE_BENCHES[NAME]):
        module, function = entry.split(":")
        assert callable(getattr(importlib.import_module(module), function))


def test_neural_skill_models_use_the_learned_detector():
    from api.run_program import skill_models
    from predicates.detector.neural_detector import NeuralDetector
    from primitives.perception.detector import ClassicalDetector

    assert isinstance(skill_models("neural").detector, NeuralDetector)
    assert isinstance(skill_models("geometric").detector, ClassicalDetector)


@pytest.mark.slow
def test_the_data_recipe_is_deterministic_from_its_seed():
    from api.training.detector_scenes import DetectorScenes

    first, second = ([f.heads for f in DetectorScenes(7, "training").frames(6)] for _ in range(2))
    assert first == second
    assert [f.heads for f in DetectorScenes(8, "training").frames(6)] != first


def test_bench_locate_rejects_an_unknown_grounding():
    from typer.testing import CliRunner

    from api.cli import app

    result = CliRunner().invoke(app, ["bench", "locate", "--n", "1", "--grounding", "geometric,nerual"])
    assert result.exit_code == 2
    assert "neural" in result.output


@pytest.mark.bench
def test_bench_rows_cover_both_conditions_and_detectors():
    from api.bench.fastener_detector_bench import fastener_detector_rows

    rows = fastener_detector_rows(10, 1000, lambda _: None)
    cases = {r.case for r in rows if r.metric == "detector AP75"}
    assert cases == {f"{c} · {d}" for c in ("nominal", "randomised") for d in ("neural", "classical")}
    assert {
        "detector AP50",
        "detector recall",
        "false positives",
        "detector inference",
        "kind accuracy",
        "size class accuracy",
        "neural − classical",
    } <= {r.metric for r in rows}
    assert all(0.0 <= r.value <= 100.0 for r in rows if r.unit == "%")
