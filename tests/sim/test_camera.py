import numpy as np
import pytest

from domain.geometry import Pose
from sim.backend import PyBulletBackend
from sim.camera import EyeInHandCamera


def test_depth_noise_follows_the_stereo_model(m10: PyBulletBackend) -> None:
    # look at bare cover from far enough that σ(z) = z²·subpixel/(f·B) dominates the 1 mm steps
    m10.move_tool(Pose((0.09, -0.075, 0.62)), speed=0.5)  # camera over bare cover
    frame = m10.camera_frame(320, 240)
    cam_z = frame.camera_pose.position[2]
    z = cam_z - 0.1
    patch = frame.depth[100:140, 140:180].astype(np.float64)
    assert (patch > 0).all()
    noise = m10.world.scenario.noise
    sigma = z * z * noise.depth_subpixel / (frame.intrinsics.fx * noise.depth_baseline)
    assert patch.std() == pytest.approx(np.sqrt(sigma**2 + 0.001**2 / 12), rel=0.25)
    camera: EyeInHandCamera = m10._camera
    assert patch.mean() == pytest.approx(z * (1 + camera.bias), abs=0.002)
    assert abs(camera.bias) == pytest.approx(noise.depth_bias)


def test_depth_holes_below_minimum_range_and_at_edges(m10: PyBulletBackend) -> None:
    camera: EyeInHandCamera = m10._camera
    z = np.full((20, 20), 0.3)
    z[:, :5] = 0.05  # closer than the minimum range
    z[10:, 12:] = 0.25  # a step edge
    depth = camera._noisy_depth(z, 208.0)
    assert (depth[:, :5] == 0).all()
    assert (depth[10, 12:] == 0).all() and (depth[10:, 12] == 0).all()
    assert (depth[:8, 6:10] > 0).all()


def test_same_seed_same_frame_different_seed_differs() -> None:
    from sim.scenario import load_scenario
    from sim.world import build_backend

    frames = []
    for seed in (3, 3, 4):
        backend = build_backend(load_scenario("m10_single"), seed)
        backend.move_tool(Pose((0.0, -0.075, 0.3)), speed=0.5)
        frames.append(backend.camera_frame(160, 120).depth)
        backend.close()
    assert np.array_equal(frames[0], frames[1])
    assert not np.array_equal(frames[0], frames[2])
