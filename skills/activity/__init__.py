"""Visual user activity recognition: the seated user's planar arm pose (Fasola §4.5, seed-coach §6)."""
from skills.activity.config import RENDERER_BODY, SEED_BASELINE, ArmPoseConfig, ArmPoseError, BodyRatios
from skills.activity.estimator import ArmEstimate, ArmPoseEstimator, ArmPoseResult
from skills.activity.poses import ARM_POSES, nearest_pose

__all__ = ["ARM_POSES", "RENDERER_BODY", "SEED_BASELINE", "ArmEstimate", "ArmPoseConfig", "ArmPoseError", "ArmPoseEstimator",
           "ArmPoseResult", "BodyRatios", "nearest_pose"]
