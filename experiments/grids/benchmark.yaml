# The benchmark's baselines: our IPPO (one actor shared by both robots, local critic) and
# MAPPO (the same actor, centralized critic) on every built-in task, three seeds each.
# Every cell trains on its task's train split and ends with the task's evaluation protocol
# on the test split (`benchmark.json` in the run directory; `benchmark.*` in the summary).
#
#   interplay grid experiments/grids/benchmark.yaml --workers 2
#   interplay report experiments/grids/benchmark.yaml runs/benchmark.grid.json
#
# Then add rows: `interplay benchmark add runs/<task>/<cell>/benchmark.json ... --method ippo
# --budget <env steps>` (see docs/benchmark.md). The budget below is what 2 CPU cores train
# in about an hour per cell; raise run.iterations for paper-scale runs.
name: benchmark
description: IPPO and MAPPO on the interplay benchmark tasks (protocol metrics on the test splits).
experiments:
  - ../tasks/InteractionTrack-H1-v0.yaml
  - ../tasks/Hug-H1-v0.yaml
  - ../tasks/Handshake-H1-v0.yaml
  - ../tasks/LinkArms-H1-v0.yaml
  - ../tasks/Dance-H1-v0.yaml
seeds: [0, 1, 2]
axes:
  learner.ppo.network.critic_input: [local, centralized]
set:
  - run.iterations=500
  - run.n_envs=16
  - run.threads=1
report:
  title: "Benchmark: protocol metrics on the test splits (mean ± 95 % CI over seeds)"
  columns:
    benchmark.success_rate: success
    benchmark.g_mpjpe_mm: E_g-MPJPE (mm)
    benchmark.mpjpe_mm: E_MPJPE (mm)
    benchmark.contact_f1: contact F1
