# Paper Table 1: dual motion imitation, the single-humanoid baselines against Harmanoid.
# interplay grid experiments/grids/table1.yaml --workers 2 && interplay report experiments/grids/table1.yaml
name: table1
description: Dual motion imitation (paper Table 1)
experiments:
  - ../baselines/exbody.yaml
  - ../baselines/hover.yaml
  - ../presets/harmanoid.yaml
seeds: [0, 1, 2]
report:
  title: "Table 1: dual motion imitation"
  columns:
    eval.success_rate: Succ ↑
    eval.g_mpjpe_mm: E_g-MPJPE ↓
    eval.mpjpe_mm: E_MPJPE ↓
    eval.acc_mm_per_frame2: E_acc ↓
    eval.vel_mm_per_frame: E_vel ↓
  rows:
    exbody: Exbody
    hover: HOVER
    harmanoid: Harmanoid (ours)
