# An experiment beyond the paper's text (docs/reproduction.md, "Which observations"): Table 1's
# Harmanoid cell with its three 0/1 contact masks (own and partner reference contact,
# measured contact) left out of the policy and the critic; the partner summary, the
# interaction and contact rewards and the curriculum stay. vanilla-no-masks-small.yaml asks
# what the masks cost the tracking-only controller of Table 3's row 1; this asks the same of
# the full controller, and whether without them it passes HOVER.
#
#   interplay grid experiments/grids/harmanoid-no-masks-small.yaml --workers 2
#   interplay report experiments/grids/harmanoid-no-masks-small.yaml
name: harmanoid-no-masks-small
description: Harmanoid (Table 1, small scale) without the contact masks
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
  - run.output_dir=runs/harmanoid-no-masks-small
  # base.yaml's policy and critic lists without ref_contact_self, ref_contact_partner and
  # contact_state.
  - "env.observations.policy=[{term: base_ang_vel, noise: 0.2}, {term: projected_gravity, noise: 0.05}, {term: joint_pos_rel, noise: 0.01}, {term: joint_vel, noise: 0.5}, last_action, ref_joint_pos, ref_joint_vel, {term: ref_anchor_pos_b, noise: 0.25}, {term: ref_anchor_ori_b, noise: 0.05}, ref_body_pos_h, partner_summary, ref_phase]"
  - "env.observations.critic=[base_ang_vel, projected_gravity, joint_pos_rel, joint_vel, last_action, ref_joint_pos, ref_joint_vel, ref_anchor_pos_b, ref_anchor_ori_b, ref_body_pos_h, partner_summary, ref_phase, base_lin_vel, body_pos_b, body_ori_b, contact_force_mag, agent_id]"
report:
  title: "Harmanoid without the contact masks (small scale)"
  columns:
    eval.success_rate: Succ ↑
    eval.mpjpe_mm: E_MPJPE ↓
    test.success_rate: test Succ ↑
    test.mpjpe_mm: test E_MPJPE ↓
  rows:
    harmanoid: Harmanoid, partner summary but no contact masks
