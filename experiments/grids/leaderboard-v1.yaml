# The leaderboard's trained rows on the -v1 tasks: PPO with one actor shared by both robots
# and a local critic (IPPO), and MAPPO (the same actor, centralized critic), three seeds
# each, with the README main job's training recipe (experiments/quickstart.yaml) on each
# task's train split. Every cell ends with the task's evaluation protocol on the test split
# (`benchmark.json` in the run directory; `benchmark.*` in the summary).
#
#   interplay grid experiments/grids/leaderboard-v1.yaml --workers 2
#   interplay report experiments/grids/leaderboard-v1.yaml runs/leaderboard-v1.grid.json
#
# then `interplay benchmark add runs/<task>/<cell>/benchmark.json ... --method ppo-shared
# --budget <env steps>` (docs/benchmark.md). One cell is run.iterations × run.n_envs × 24
# env steps on one core (run.threads=1, two cells at a time on 2 cores).
name: leaderboard-v1
description: PPO (shared actor, local critic) and MAPPO on Handshake-H1-v1 and Hug-H1-v1 (protocol metrics on the test splits).
experiments:
  - ../tasks/Handshake-H1-v1.yaml
  - ../tasks/Hug-H1-v1.yaml
seeds: [0, 1, 2]
axes:
  learner.ppo.network.critic_input: [local, centralized]
set:
  # The main job's recipe (experiments/quickstart.yaml; docs/training.md).
  - learner.ppo.learning_rate=1.0e-4
  - learner.ppo.lr_schedule=fixed
  - learner.ppo.entropy_coef=0.0
  - learner.ppo.network.init_std=0.3
  - run.n_envs=64
  # 1000 × 64 × 24 = 1.54 M env steps (about 40 min on one quiet core). A pilot of cell 1 at
  # 750 iterations already went through all 8 test episodes (docs/training.md); a grid run
  # with more iterations continues the finished cells.
  - run.iterations=1000
  - run.threads=1
  # A killed cell resumes from its newest checkpoint (`interplay grid` again).
  - run.checkpoint_every=250
report:
  title: "Leaderboard -v1: protocol metrics on the test splits (mean ± 95 % CI over seeds)"
  columns:
    benchmark.success_rate: success
    benchmark.g_mpjpe_mm: E_g-MPJPE (mm)
    benchmark.mpjpe_mm: E_MPJPE (mm)
    benchmark.contact_f1: contact F1
