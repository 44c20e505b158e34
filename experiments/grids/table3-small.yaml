# Paper Table 3 at the documented small scale (docs/reproduction.md): the controller ablation
# on Harmanoid-Retarget references, from vanilla single-policy training to the full
# controller.
#
#   interplay grid experiments/grids/table3-small.yaml --workers 2
#   interplay report experiments/grids/table3-small.yaml
#
# The scale and the recipe are table1-small.yaml's (the `set` list is the same, line for
# line); row 4 is the same runs as table1-small's Harmanoid row.
name: table3-small
description: Controller ablation (paper Table 3), small scale
experiments:
  - ../ablations/vanilla.yaml
  - ../ablations/interaction_reward.yaml
  - ../ablations/contact_reward.yaml
  - ../presets/harmanoid.yaml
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
  title: "Table 3 (small scale): ablation"
  columns:
    eval.success_rate: Success rate ↑
    eval.contact_f1: Contact F1 ↑
    test.success_rate: test Success ↑
    test.contact_f1: test Contact F1 ↑
  rows:
    vanilla: "1: vanilla"
    interaction_reward: "2: + interaction reward"
    contact_reward: "3: + contact reward"
    harmanoid: "4: Harmanoid (all + curriculum)"
