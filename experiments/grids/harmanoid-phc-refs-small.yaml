# An experiment beyond the paper's text (docs/reproduction.md, "Harmanoid's controller on
# PHC's references"): Table 1's Harmanoid cell at the small scale with one change,
# retarget.method=phc: the interaction-aware controller (interactive observations, the
# interaction and contact rewards, the curriculum, robot–robot collisions in training)
# trained and evaluated on the single-PHC references HOVER tracks. Beside Table 1's HOVER
# row (the same references) and Harmanoid row (the same controller), it tells how much of
# the gap between them is the references and how much the controller.
#
#   interplay grid experiments/grids/harmanoid-phc-refs-small.yaml --workers 2
#   interplay report experiments/grids/harmanoid-phc-refs-small.yaml
name: harmanoid-phc-refs-small
description: Harmanoid's controller (Table 1, small scale) on single-PHC references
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
  - run.output_dir=runs/harmanoid-phc-refs-small
  # HOVER's references.
  - retarget.method=phc
report:
  title: "Harmanoid's controller on single-PHC references (small scale)"
  columns:
    eval.success_rate: Succ ↑
    eval.mpjpe_mm: E_MPJPE ↓
    test.success_rate: test Succ ↑
    test.mpjpe_mm: test E_MPJPE ↓
  rows:
    harmanoid: Harmanoid's controller, single-PHC references
