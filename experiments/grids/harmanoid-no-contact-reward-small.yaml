# An experiment beyond the paper's text (docs/reproduction.md, "The contact reward or the
# penalty"): Table 1's Harmanoid cell without the expected-contact reward; the unexpected-
# contact penalty, the interaction reward, the observations and the curriculum stay.
# harmanoid-no-penalty-small.yaml drops the other term.
#
#   interplay grid experiments/grids/harmanoid-no-contact-reward-small.yaml --workers 2
#   interplay report experiments/grids/harmanoid-no-contact-reward-small.yaml
name: harmanoid-no-contact-reward-small
description: Harmanoid (Table 1, small scale) without the expected-contact reward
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
  - run.output_dir=runs/harmanoid-no-contact-reward-small
  # The paper gives the reward no weight (paper.md §3.3); base.yaml's is ours.
  - env.rewards.contact=null
report:
  title: "Harmanoid without the contact reward (small scale)"
  columns:
    eval.success_rate: Succ ↑
    eval.mpjpe_mm: E_MPJPE ↓
    test.success_rate: test Succ ↑
    test.mpjpe_mm: test E_MPJPE ↓
  rows:
    harmanoid: Harmanoid without the contact reward
