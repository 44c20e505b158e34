# An experiment beyond the paper's text (docs/reproduction.md, "A curriculum that moves"):
# Table 1's Harmanoid cells at the small scale with a curriculum that actually changes the
# scales. The paper leaves the curriculum's initial scales and threshold open; with the
# preset's (scales start at 1, proficiency 0.8) the joint-velocity kernel never reaches the
# threshold and every scale stays 1. Here the interaction and contact terms start at a
# quarter of the preset's weights and the curriculum grows them back to the preset's
# weights (max_interaction_scale 4) as tracking becomes proficient (k* = 0.65, about the
# kernel's level once the robots stand); the tracking terms keep their weights.
#
#   interplay grid experiments/grids/curriculum-ramp-small.yaml
#   interplay report experiments/grids/curriculum-ramp-small.yaml
name: curriculum-ramp-small
description: Harmanoid (Table 1, small scale) with the interaction and contact terms brought in by the curriculum
experiments:
  - ../presets/harmanoid.yaml
seeds: [0, 1, 2, 3, 4]
set:
  # Table 1's small scale (table1-small.yaml), line for line.
  - data.clips=[hug_00, handshake_00, high_five_00, linked_arms_00, shoulder_to_shoulder_00, dance_holding_hands_00, push_00, pat_on_back_00]
  - data.test_clips=[hug_05, handshake_05, high_five_05, linked_arms_05, shoulder_to_shoulder_05, dance_holding_hands_05, push_05, pat_on_back_05]
  - run.iterations=400
  - run.threads=1
  - run.checkpoint_every=100
  - run.eval_episodes=16
  - run.output_dir=runs/curriculum-ramp-small
  # The ramp: a quarter of base.yaml's weights (2.0, 0.5, -0.5), grown ×4 by the curriculum.
  - env.rewards.interaction.weight=0.5
  - env.rewards.contact.weight=0.125
  - env.rewards.contact_penalty.weight=-0.125
  - env.curriculum.proficiency=0.65
  - env.curriculum.min_tracking_scale=1.0
  - env.curriculum.max_interaction_scale=4.0
report:
  title: "Harmanoid with a curriculum that moves (small scale)"
  columns:
    eval.success_rate: Succ ↑
    eval.mpjpe_mm: E_MPJPE ↓
    test.success_rate: test Succ ↑
    test.mpjpe_mm: test E_MPJPE ↓
  rows:
    harmanoid: Harmanoid, contact terms ramped in
