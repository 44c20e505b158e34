# An experiment beyond the paper's text (docs/reproduction.md, "A solo start"): Table 1's
# Harmanoid cell at the small scale with one change, env.curriculum.solo_iterations=150: the
# first 150 of the 400 iterations train with robot–robot collisions off (each robot as if
# alone, as the single-robot baselines train), the other 250 with them. Evaluation always
# simulates robot–robot contact. The stuck seeds of the preset, the ramp and the gate fall
# everywhere and press on their partner twice as much as the others: the question is
# whether a robot that first learns to balance on its own still gets stuck leaning on its
# partner.
#
#   interplay grid experiments/grids/solo-start-small.yaml --workers 2
#   interplay report experiments/grids/solo-start-small.yaml
name: solo-start-small
description: Harmanoid (Table 1, small scale) with the first 150 iterations trained without robot–robot collisions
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
  - run.output_dir=runs/solo-start-small
  # The solo start.
  - env.curriculum.solo_iterations=150
report:
  title: "Harmanoid with a solo start (small scale)"
  columns:
    eval.success_rate: Succ ↑
    eval.mpjpe_mm: E_MPJPE ↓
    test.success_rate: test Succ ↑
    test.mpjpe_mm: test E_MPJPE ↓
  rows:
    harmanoid: Harmanoid, first 150 iterations without robot–robot collisions
