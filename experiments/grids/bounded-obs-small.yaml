# An experiment beyond the paper's text (docs/reproduction.md, "Contact masks scaled by their
# bounds"): Table 1's Harmanoid cell at the small scale with one change,
# learner.ppo.bounded_obs=bounds. Harmanoid's interactive observation carries three 0/1
# masks per link (own and partner reference contact, measured contact). With running
# statistics a mask entry that is rarely 1 is blown up to the clip of 10 whenever it is set,
# and one that never was in training (a held-out clip touching another link) likewise; with
# `bounds` each mask maps onto [-1, 1] whatever its frequency. The single-robot baselines
# observe no bounded term, so the option would not change them.
#
#   interplay grid experiments/grids/bounded-obs-small.yaml --workers 2
#   interplay report experiments/grids/bounded-obs-small.yaml
name: bounded-obs-small
description: Harmanoid (Table 1, small scale) with its contact masks scaled by their bounds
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
  - run.output_dir=runs/bounded-obs-small
  # The masks scaled by their bounds.
  - learner.ppo.bounded_obs=bounds
report:
  title: "Harmanoid with its contact masks scaled by their bounds (small scale)"
  columns:
    eval.success_rate: Succ ↑
    eval.mpjpe_mm: E_MPJPE ↓
    test.success_rate: test Succ ↑
    test.mpjpe_mm: test E_MPJPE ↓
  rows:
    harmanoid: Harmanoid, contact masks scaled by their bounds
