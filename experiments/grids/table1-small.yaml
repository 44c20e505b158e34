# Paper Table 1 at the documented small scale (docs/reproduction.md): dual motion imitation,
# the single-humanoid baselines against Harmanoid, on the built-in library.
#
#   interplay grid experiments/grids/table1-small.yaml --workers 2
#   interplay report experiments/grids/table1-small.yaml
#
# Every row trains with experiments/layers/recipe.yaml (the main job's recipe) on one clip
# of each of the 8 categories (variant 00, whole clips), then is evaluated on those clips
# (`eval.*`: the paper's protocol, as far as its text tells, evaluates on its training
# sequences) and on the held-out variant 05 of each category (`test.*`).
# One cell is 400 iterations × 64 envs × 24 env steps = 614 k env steps on one core (two
# cells at a time on 2 cores). The Harmanoid cells are the same runs as table3-small's row 4 (same config, same
# run directory), so whichever grid runs first trains them and the other skips them.
name: table1-small
description: Dual motion imitation (paper Table 1), small scale
experiments:
  - ../presets/harmanoid.yaml
  - ../baselines/hover.yaml
  - ../baselines/exbody.yaml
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
  title: "Table 1 (small scale): dual motion imitation"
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
