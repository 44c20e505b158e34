# An experiment beyond the paper's text (docs/reproduction.md, "A curriculum held by falls"):
# curriculum-ramp-small.yaml (the contact terms start at a quarter of the preset's weights
# and the curriculum grows them back) with the growth held while the pair falls: an update
# moves the scales only if at most 30 % of the episodes finished since the last one ended in
# a fall (env.curriculum.max_fall_share). The ramp alone brought the contact terms in over
# the first half of training whatever the balance, and left one seed in five stuck.
#
#   interplay grid experiments/grids/curriculum-gate-small.yaml
#   interplay report experiments/grids/curriculum-gate-small.yaml
name: curriculum-gate-small
description: Harmanoid (Table 1, small scale) with the contact terms ramped in only while the pair stays up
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
  - run.output_dir=runs/curriculum-gate-small
  # The ramp of curriculum-ramp-small.yaml.
  - env.rewards.interaction.weight=0.5
  - env.rewards.contact.weight=0.125
  - env.rewards.contact_penalty.weight=-0.125
  - env.curriculum.proficiency=0.65
  - env.curriculum.min_tracking_scale=1.0
  - env.curriculum.max_interaction_scale=4.0
  # The gate.
  - env.curriculum.max_fall_share=0.3
report:
  title: "Harmanoid, contact ramp held by falls (small scale)"
  columns:
    eval.success_rate: Succ ↑
    eval.mpjpe_mm: E_MPJPE ↓
    test.success_rate: test Succ ↑
    test.mpjpe_mm: test E_MPJPE ↓
  rows:
    harmanoid: Harmanoid, contact terms ramped in while the pair stays up
