"""Shared fixtures for the camera renderer and the arm-pose recogniser."""
from __future__ import annotations

import numpy as np
import pytest

from bus_schemas.perception import ArmAngles
from skills.activity import RENDERER_BODY, ArmPoseConfig, ArmPoseEstimator
from skills.activity.face import load_cascade
from world2d.camera import CameraSettings, UserAppearance, render_user


@pytest.fixture(scope="session")
def cascade():
    return load_cascade(ArmPoseConfig().cascade)


@pytest.fixture
def make_estimator(cascade):
    """``make_estimator(**config_overrides)`` with the session's cascade (loading it costs ~20 ms).

    The renderer's frames are read with the renderer's proportions (``RENDERER_BODY``, whose torso
    box is the drawn torso, so it is not re-measured) on the seed path.
    """
    def make(**overrides) -> ArmPoseEstimator:
        overrides = {"body": RENDERER_BODY, "vision": "seed", "measure_torso": False, **overrides}
        return ArmPoseEstimator(ArmPoseConfig(**overrides), cascade=cascade if "cascade" not in overrides else None)
    return make


def _render(left, right, seed: int = 0, appearance: UserAppearance = UserAppearance(),
            settings: CameraSettings = CameraSettings()):
    return render_user(ArmAngles(*left), ArmAngles(*right), appearance=appearance, settings=settings,
                       rng=np.random.default_rng(seed))


@pytest.fixture
def render():
    """``render((shoulder, elbow), (shoulder, elbow), seed=0, appearance=..., settings=...)`` -> RenderedFrame."""
    return _render


def _angle_errors(result, truth_left, truth_right):
    out = []
    for est, truth in ((result.left, truth_left), (result.right, truth_right)):
        if est is None:
            out.append(None)
        else:
            out.append((abs(est.angles.shoulder_deg - truth[0]), abs(est.angles.elbow_deg - truth[1])))
    return out


@pytest.fixture
def angle_errors():
    """``angle_errors(result, left, right)`` -> [(|Δshoulder|, |Δelbow|) or None for left, right]."""
    return _angle_errors
