# Example sweep: Harmanoid with the shared-PPO local critic against the MAPPO centralized
# critic (global state of both robots).
name: critic_sweep
description: Harmanoid, local vs centralized critic
experiments:
  - ../presets/harmanoid.yaml
seeds: [0, 1, 2]
axes:
  learner.ppo.network.critic_input: [local, centralized]
report:
  title: "Critic: local vs centralized"
  columns:
    eval.success_rate: Succ ↑
    eval.g_mpjpe_mm: E_g-MPJPE ↓
    eval.contact_f1: Contact F1 ↑
