# Paper Table 3: controller ablation on Harmanoid-Retarget references.
name: table3
description: Controller ablation (paper Table 3)
experiments:
  - ../ablations/vanilla.yaml
  - ../ablations/interaction_reward.yaml
  - ../ablations/contact_reward.yaml
  - ../presets/harmanoid.yaml
seeds: [0, 1, 2]
report:
  title: "Table 3: ablation"
  columns:
    eval.success_rate: Success rate ↑
    eval.contact_f1: Contact F1 ↑
  rows:
    vanilla: "1: vanilla"
    interaction_reward: "2: + interaction reward"
    contact_reward: "3: + contact reward"
    harmanoid: "4: Harmanoid (all + curriculum)"
