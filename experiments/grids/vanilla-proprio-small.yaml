# An experiment beyond the paper's text (docs/reproduction.md, "Table 3's vanilla row without
# the interactive observations"): HOVER's controller (its own proprioception and reference,
# tracking rewards only) trained with the robots colliding on Harmanoid-Retarget's
# references. That is Table 3's vanilla row with one change, the observations: the partner
# summary and the three contact masks left out, as HOVER observes. With "HOVER trained with
# collisions" (the same on PHC's references) it splits Table 1's gap between HOVER and
# Harmanoid into the references, the observations and the rewards (Table 3's rows 2-4).
#
#   interplay grid experiments/grids/vanilla-proprio-small.yaml --workers 2
#   interplay report experiments/grids/vanilla-proprio-small.yaml
name: vanilla-proprio-small
description: Table 3's vanilla row (small scale) with HOVER's observations
experiments:
  - ../baselines/hover.yaml
seeds: [0, 1, 2, 3, 4]
set:
  # Table 1's small scale (table1-small.yaml), line for line.
  - data.clips=[hug_00, handshake_00, high_five_00, linked_arms_00, shoulder_to_shoulder_00, dance_holding_hands_00, push_00, pat_on_back_00]
  - data.test_clips=[hug_05, handshake_05, high_five_05, linked_arms_05, shoulder_to_shoulder_05, dance_holding_hands_05, push_05, pat_on_back_05]
  - run.iterations=400
  - run.threads=1
  - run.checkpoint_every=100
  - run.eval_episodes=16
  - run.output_dir=runs/vanilla-proprio-small
  # Harmanoid-Retarget's references, the robots colliding in training (Table 3's vanilla row).
  - retarget.method=harmanoid
  - env.sim.robot_collision=true
report:
  title: "Table 3's vanilla row with HOVER's observations (small scale)"
  columns:
    eval.success_rate: Succ ↑
    eval.mpjpe_mm: E_MPJPE ↓
    test.success_rate: test Succ ↑
    test.mpjpe_mm: test E_MPJPE ↓
  rows:
    hover: HOVER's observations, Harmanoid-Retarget references, collisions in training
