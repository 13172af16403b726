"""Pick-and-place with figure objects: grasp fields and placement fields (seed-spatial §11)."""
from skills.manipulation.grasp import ARM_REACH_M, GRASP_STANDOFF_M, REACH_M, arm_clear, grasp_field
from skills.manipulation.placement import furniture_at, placement_field, workspace, placement_targets

__all__ = ["ARM_REACH_M", "GRASP_STANDOFF_M", "REACH_M", "arm_clear", "grasp_field", "furniture_at",
           "placement_field", "placement_targets", "workspace"]
