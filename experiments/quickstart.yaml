# Quickstart, the README's main job: the built-in library's handshake_00 (its first 4 s,
# the reach and the start of the shake) retargeted with Harmanoid, then two H1 robots learn
# to track it with PPO and a shared actor, on 2 cores in under 10 minutes.
# interplay train experiments/quickstart.yaml
#
# The training recipe (ankle gains, level soles, residual actions, BeyondMimic's anchor terms,
# PPO settings) is experiments/layers/recipe.yaml, shared with the presets of the paper's
# tables; docs/training.md sections 1-6 measure each of its lines.
extends: [base.yaml, layers/recipe.yaml]
name: quickstart
description: PPO with a shared actor on the retargeted handshake_00; a small budget.
data:
  source: library
  clips: [handshake_00]
  max_frames: 120
env:
  episode_s: 4.0
run:
  # 400 × 64 envs × 24 steps (614 k env steps): on a quiet 2-core machine 550 iterations took
  # 11 min 17 s with retargeting, over the 10-minute budget; at 400 all three seeds still go
  # through the clip (docs/training.md, "The main job now").
  iterations: 400
  eval_episodes: 4
