# Paper Table 1 at the medium scale (docs/reproduction.md): table1-small.yaml's rows, clips,
# seeds and evaluation, trained 2.5× longer (1000 iterations, 1.54 M env steps per cell), the
# budget at which the small scale's Harmanoid training had not yet stopped improving.
#
#   interplay grid experiments/grids/table1-medium.yaml --workers 2
#   interplay report experiments/grids/table1-medium.yaml
#
# The `set` list is table1-small's with two lines changed (a test checks it): the iterations
# and the output directory. Those two keys do not change what a run computed, so a cell
# continues a small run copied into runs/reproduction-medium from its iteration-400
# checkpoint, exactly as the same cell trained from scratch would reach it:
#
#   mkdir -p runs/reproduction-medium
#   cp -r runs/reproduction-small/{harmanoid,hover,exbody} runs/reproduction-medium/
#
# About 25 min per cell continued that way, 42 min from scratch, on one core of a 2-core
# AMD EPYC (two cells at a time).
name: table1-medium
description: Dual motion imitation (paper Table 1), medium scale
experiments:
  - ../presets/harmanoid.yaml
  - ../baselines/hover.yaml
  - ../baselines/exbody.yaml
seeds: [0, 1, 2]
set:
  - data.clips=[hug_00, handshake_00, high_five_00, linked_arms_00, shoulder_to_shoulder_00, dance_holding_hands_00, push_00, pat_on_back_00]
  - data.test_clips=[hug_05, handshake_05, high_five_05, linked_arms_05, shoulder_to_shoulder_05, dance_holding_hands_05, push_05, pat_on_back_05]
  - run.iterations=1000
  - run.threads=1
  - run.checkpoint_every=100
  # 2 episodes per clip (the benchmark protocol's count), train and test.
  - run.eval_episodes=16
  - run.output_dir=runs/reproduction-medium
report:
  title: "Table 1 (medium scale): dual motion imitation"
  columns:
    eval.success_rate: Succ ↑
    eval.g_mpjpe_mm: E_g-MPJPE ↓
    eval.mpjpe_mm: E_MPJPE ↓
    eval.acc_mm_per_frame2: E_acc ↓
    eval.vel_mm_per_frame: E_vel ↓
    test.success_rate: test Succ ↑
    test.mpjpe_mm: test E_MPJPE ↓
  rows:
    exbody: Exbody
    hover: HOVER
    harmanoid: Harmanoid (ours)
