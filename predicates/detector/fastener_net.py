"""The fastener detector: a small fully-convolutional centre-heatmap net over the RGB-D frame.

CenterNet-style (Zhou et al., "Objects as Points", 2019): the net predicts, on a grid of stride 4
of the camera frame, one centre heatmap per head kind (screw, nut), the sub-cell offset of the
centre and the logarithm of the head's box width and height. A detection is a local maximum of
the heatmap; its score is the sigmoid of the peak logit divided by the temperature fitted on the
validation split (predicates/calibration.py). It replaces the classical depth-step detector as
the first stage of the neurosymbolic paper's detector → RANSAC → Kalman pipeline (§III.B).

Input: the 320×240 frame averaged 2×2 to 160×120, three channels — height above the frame's
median depth (cm, holes 0), the depth holes, and the grey level normalised per frame (against
lighting).
"""

from __future__ import annotations

import copy
from pathlib import Path

import cv2
import numpy as np
import torch
from numpy.typing import NDArray
from torch import nn
from torch.nn.utils.fusion import fuse_conv_bn_eval

from domain.geometry import CameraFrame

NAME = "fastener-detector"
KINDS = ("screw", "nut")
CHANNELS = 3
DOWNSAMPLE = 2  # frame → input
STRIDE = 4  # frame pixels per output cell
OUTPUTS = len(KINDS) + 2 + 2  # heatmap logits per kind, centre offset (x, y), log box size (w, h)
HEIGHT_CLIP = 3.0  # cm


def features(frame: CameraFrame) -> NDArray[np.float32]:
    """Return the (3, H/2, W/2) input of one frame: height above the median depth, holes, grey."""
    depth = np.asarray(frame.depth, dtype=np.float32)
    h, w = depth.shape
    size = (w // DOWNSAMPLE, h // DOWNSAMPLE)
    # 2×2 means by area resampling: of the depth (holes count 0) and of the valid share
    total = cv2.resize(depth, size, interpolation=cv2.INTER_AREA)
    valid = cv2.resize((depth > 0).astype(np.float32), size, interpolation=cv2.INTER_AREA)
    hole = valid == 0
    mean = total / np.maximum(valid, 0.25)
    inside = mean[~hole]
    reference = float(np.median(inside)) if inside.size else 0.0
    height = np.where(hole, 0.0, np.clip((reference - mean) * 100.0, -HEIGHT_CLIP, HEIGHT_CLIP))
    small = cv2.resize(np.asarray(frame.rgb, dtype=np.uint8), size, interpolation=cv2.INTER_AREA)
    grey = small.astype(np.float32).mean(axis=2)
    grey = (grey - grey.mean()) / (grey.std() + 8.0)
    return np.stack([height, hole.astype(np.float32), grey]).astype(np.float32)


def _block(cin: int, cout: int, stride: int = 1, dilation: int = 1) -> nn.Sequential:
    return nn.Sequential(
        nn.Conv2d(cin, cout, 3, stride=stride, padding=dilation, dilation=dilation, bias=False),
        nn.BatchNorm2d(cout),
        nn.ReLU(inplace=True),
    )


class FastenerNet(nn.Module):
    """Encoder to stride 8 with dilated context, one skip back to stride 4, then a 1×1 head."""

    def __init__(self, width: int = 16) -> None:
        super().__init__()
        self.stem = nn.Sequential(_block(CHANNELS, width, stride=2), _block(width, width))  # stride 4
        self.down = nn.Sequential(
            _block(width, 2 * width, stride=2),
            _block(2 * width, 2 * width, dilation=2),
            _block(2 * width, 2 * width, dilation=4),
        )  # stride 8
        self.lateral = nn.Conv2d(2 * width, width, 1)
        self.fuse = _block(width, width)
        self.head = nn.Conv2d(width, OUTPUTS, 1)
        with torch.no_grad():  # CenterNet's prior: every cell starts as background (p ≈ 0.01)
            bias = self.head.bias
            assert bias is not None
            bias[: len(KINDS)] = -4.6

    def forward(self, images: torch.Tensor) -> torch.Tensor:
        """Return (batch, OUTPUTS, H/2, W/2) raw maps of input images (batch, 3, H, W)."""
        skip = self.stem(images)
        deep = self.lateral(self.down(skip))
        up = nn.functional.interpolate(deep, size=skip.shape[-2:], mode="nearest")
        return torch.as_tensor(self.head(self.fuse(skip + up)))


def fused(model: FastenerNet) -> FastenerNet:
    """Return a copy of the (evaluation-mode) net with each batch norm folded into its convolution."""
    out = copy.deepcopy(model).eval()
    for module in out.modules():
        if isinstance(module, nn.Sequential) and len(module) == 3 and isinstance(module[1], nn.BatchNorm2d):
            conv, norm = module[0], module[1]
            assert isinstance(conv, nn.Conv2d)
            module[0] = fuse_conv_bn_eval(conv, norm)
            module[1] = nn.Identity()
    return out


def weights_path(directory: Path) -> Path:
    """Return where the weights of the detector are in ``directory``."""
    return directory / f"{NAME}.pt"
