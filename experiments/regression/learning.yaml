# The CI-sized learning regression test (scripts/learning_check.sh, run by scripts/test.sh):
# the first 1.5 s of linked_arms_00, where the untrained residual policy loses a robot
# (robot 0 `anchor_height` at 0.94 s), trained with the quickstart recipe for 150
# iterations of 16 envs (58 k env steps). Trained, both robots go through the crop; the
# check asks for success >= 0.75 (docs/training.md has the seeds and the evaluations every
# 25 iterations behind the budget).
# interplay train experiments/regression/learning.yaml
extends: ../quickstart.yaml
name: learning-regression
description: CI learning check; untrained fails, 150 iterations on 16 envs succeed.
data:
  clips: [linked_arms_00]
  max_frames: 45
run:
  iterations: 150
  n_envs: 16
  eval_episodes: 4
  eval_video: false
