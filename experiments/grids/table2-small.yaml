# Paper Table 2 at the documented small scale (docs/reproduction.md): the retargeting
# methods, each executed by the single-motion controller (trained single-robot on its own
# references, evaluated as pairs).
#
#   interplay grid experiments/grids/table2-small.yaml --workers 2
#   interplay report experiments/grids/table2-small.yaml
#
# The scale and the recipe are table1-small.yaml's (the `set` list is the same, line for
# line). Single PHC is "the same setting as Table 1" (paper §4.1): its cells are
# table1-small's HOVER runs (same config, same run directory).
name: table2-small
description: Motion retargeting (paper Table 2), small scale
experiments:
  - ../baselines/hover.yaml
  - ../retarget/phc_ic.yaml
  - ../retarget/harmanoid.yaml
seeds: [0, 1, 2]
set:
  - data.clips=[hug_00, handshake_00, high_five_00, linked_arms_00, shoulder_to_shoulder_00, dance_holding_hands_00, push_00, pat_on_back_00]
  - data.test_clips=[hug_05, handshake_05, high_five_05, linked_arms_05, shoulder_to_shoulder_05, dance_holding_hands_05, push_05, pat_on_back_05]
  - run.iterations=400
  - run.threads=1
  - run.checkpoint_every=100
  # 2 episodes per clip (the benchmark protocol's count), train and test.
  - run.eval_episodes=16
  - run.output_dir=runs/reproduction-small
report:
  title: "Table 2 (small scale): motion retargeting"
  columns:
    eval.success_rate: Succ ↑
    eval.g_mpjpe_mm: E_g-MPJPE ↓
    eval.mpjpe_mm: E_MPJPE ↓
    eval.acc_mm_per_frame2: E_acc ↓
    eval.vel_mm_per_frame: E_vel ↓
    test.success_rate: test Succ ↑
  rows:
    hover: Single PHC
    retarget_phc_ic: Single PHC + IC
    retarget_harmanoid: Harmanoid-Retarget
