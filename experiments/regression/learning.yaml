# The CI-sized learning regression test (scripts/learning_check.sh, run by scripts/test.sh):
# the first 1.5 s of linked_arms_00, where the untrained residual policy loses robot 1
# (`anchor_height` at 0.86 s), trained with the quickstart recipe for 150 iterations of
# 16 envs (58 k env steps) on the articulated backend. Trained, both robots go through the
# crop; the check asks for success >= 0.75 and a lower E_MPJPE than before training.
# Measured (2026-12-17, deterministic evaluation every 25 iterations): seed 0 succeeds from
# iteration 50, seed 1 from 50, seed 2 from 100, so 150 leaves a margin.
# interplay train experiments/regression/learning.yaml
extends: ../quickstart.yaml
name: learning-regression
description: CI learning check; untrained fails, 150 iterations on 16 envs succeed.
data:
  clips: [linked_arms_00]
  max_frames: 45
env:
  sim: {backend: articulated}
run:
  iterations: 150
  n_envs: 16
  eval_episodes: 4
  eval_video: false
