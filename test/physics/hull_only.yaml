# A BlueROV2 hull without arm (arm_model: none) in still water: the base of the hull-only
# closed-form tests (terminal heave speed, free decay, step force).
include:
  - single_uvms.yaml
name: physics_hull_only
arm_model: none
