# Paper Table 1's two upper rows on one category, the hug (docs/reproduction.md, "The hug
# alone"): the category with the most contact, which no controller passes in the 8-category
# grids, where the paper's contact awareness should matter most.
#
#   interplay grid experiments/grids/table1-hug.yaml --workers 2
#   interplay report experiments/grids/table1-hug.yaml
#
# The rows, recipe and evaluation are table1-small's; the clips are the hug variants of the
# benchmark task Hug-H1-v1 (train 00-04, held out 05-06), and the budget is 800 iterations
# (1.23 M env steps per cell), the order at which the leaderboard's Hug-H1-v1 rows pass hugs.
# Exbody is left out: its ordering under HOVER already holds in table1-small.
# A cell checkpoints every 100 iterations, so a grid with more iterations continues it.
# About 21 min per Harmanoid cell and 17 min per HOVER cell on one core of a 2-core AMD EPYC
# (two cells at a time): the 10 cells took 100 min.
name: table1-hug
description: Dual motion imitation (paper Table 1, Harmanoid and HOVER) on the hug category
experiments:
  - ../presets/harmanoid.yaml
  - ../baselines/hover.yaml
seeds: [0, 1, 2, 3, 4]
set:
  - data.clips=[hug_00, hug_01, hug_02, hug_03, hug_04]
  - data.test_clips=[hug_05, hug_06]
  - run.iterations=800
  - run.threads=1
  - run.checkpoint_every=100
  # 2 episodes per training clip (the benchmark protocol's count); the same count on the 2
  # held-out clips is 5 each, one outcome repeated (policy and physics are deterministic).
  - run.eval_episodes=10
  - run.output_dir=runs/reproduction-hug
report:
  title: "Table 1 on the hug: Harmanoid and HOVER"
  columns:
    eval.success_rate: Succ ↑
    eval.g_mpjpe_mm: E_g-MPJPE ↓
    eval.mpjpe_mm: E_MPJPE ↓
    eval.contact_f1: Contact F1 ↑
    test.success_rate: test Succ ↑
    test.mpjpe_mm: test E_MPJPE ↓
    test.contact_f1: test Contact F1 ↑
  rows:
    hover: HOVER
    harmanoid: Harmanoid (ours)
