# An experiment beyond the paper's text (docs/reproduction.md, "HOVER trained with
# collisions"): Table 1's HOVER cell at the small scale with one change,
# env.sim.robot_collision=true: HOVER's controller (its own proprioception and reference,
# tracking rewards only) trained with the two robots colliding, as Harmanoid trains.
# Harmanoid's controller on HOVER's references is 0.15 below HOVER's; this tells how much of
# that is the collisions in training and how much the interaction terms and observations.
#
#   interplay grid experiments/grids/hover-collisions-small.yaml --workers 2
#   interplay report experiments/grids/hover-collisions-small.yaml
name: hover-collisions-small
description: HOVER (Table 1, small scale) trained with robot–robot collisions
experiments:
  - ../baselines/hover.yaml
seeds: [0, 1, 2, 3, 4]
set:
  # Table 1's small scale (table1-small.yaml), line for line.
  - data.clips=[hug_00, handshake_00, high_five_00, linked_arms_00, shoulder_to_shoulder_00, dance_holding_hands_00, push_00, pat_on_back_00]
  - data.test_clips=[hug_05, handshake_05, high_five_05, linked_arms_05, shoulder_to_shoulder_05, dance_holding_hands_05, push_05, pat_on_back_05]
  - run.iterations=400
  - run.threads=1
  - run.checkpoint_every=100
  - run.eval_episodes=16
  - run.output_dir=runs/hover-collisions-small
  # The robots collide in training too.
  - env.sim.robot_collision=true
report:
  title: "HOVER trained with robot–robot collisions (small scale)"
  columns:
    eval.success_rate: Succ ↑
    eval.mpjpe_mm: E_MPJPE ↓
    test.success_rate: test Succ ↑
    test.mpjpe_mm: test E_MPJPE ↓
  rows:
    hover: HOVER, robots colliding in training
