# Paper Table 2: retargeting methods executed by a single-motion controller.
name: table2
description: Motion retargeting (paper Table 2)
experiments:
  - ../retarget/phc.yaml
  - ../retarget/phc_ic.yaml
  - ../retarget/harmanoid.yaml
seeds: [0, 1, 2]
report:
  title: "Table 2: motion retargeting"
  columns:
    eval.success_rate: Succ ↑
    eval.g_mpjpe_mm: E_g-MPJPE ↓
    eval.mpjpe_mm: E_MPJPE ↓
    eval.acc_mm_per_frame2: E_acc ↓
    eval.vel_mm_per_frame: E_vel ↓
  rows:
    retarget_phc: Single PHC
    retarget_phc_ic: Single PHC + IC
    retarget_harmanoid: Harmanoid-Retarget
