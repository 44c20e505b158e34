# An experiment beyond the paper's text (docs/reproduction.md, "Which observations"): Table 3's
# vanilla row with its three 0/1 contact masks (own and partner reference contact, measured
# contact) left out of the policy and the critic; the partner summary stays. Between Table 3's
# vanilla row (every interactive observation) and vanilla-proprio-small.yaml (HOVER's
# observations) it tells which of the two interactive parts costs the success.
#
#   interplay grid experiments/grids/vanilla-no-masks-small.yaml --workers 2
#   interplay report experiments/grids/vanilla-no-masks-small.yaml
name: vanilla-no-masks-small
description: Table 3's vanilla row (small scale) without the contact masks
experiments:
  - ../ablations/vanilla.yaml
seeds: [0, 1, 2, 3, 4]
set:
  # Table 1's small scale (table1-small.yaml), line for line.
  - data.clips=[hug_00, handshake_00, high_five_00, linked_arms_00, shoulder_to_shoulder_00, dance_holding_hands_00, push_00, pat_on_back_00]
  - data.test_clips=[hug_05, handshake_05, high_five_05, linked_arms_05, shoulder_to_shoulder_05, dance_holding_hands_05, push_05, pat_on_back_05]
  - run.iterations=400
  - run.threads=1
  - run.checkpoint_every=100
  - run.eval_episodes=16
  - run.output_dir=runs/vanilla-no-masks-small
  # base.yaml's policy and critic lists without ref_contact_self, ref_contact_partner and
  # contact_state.
  - "env.observations.policy=[{term: base_ang_vel, noise: 0.2}, {term: projected_gravity, noise: 0.05}, {term: joint_pos_rel, noise: 0.01}, {term: joint_vel, noise: 0.5}, last_action, ref_joint_pos, ref_joint_vel, {term: ref_anchor_pos_b, noise: 0.25}, {term: ref_anchor_ori_b, noise: 0.05}, ref_body_pos_h, partner_summary, ref_phase]"
  - "env.observations.critic=[base_ang_vel, projected_gravity, joint_pos_rel, joint_vel, last_action, ref_joint_pos, ref_joint_vel, ref_anchor_pos_b, ref_anchor_ori_b, ref_body_pos_h, partner_summary, ref_phase, base_lin_vel, body_pos_b, body_ori_b, contact_force_mag, agent_id]"
report:
  title: "Table 3's vanilla row without the contact masks (small scale)"
  columns:
    eval.success_rate: Succ ↑
    eval.mpjpe_mm: E_MPJPE ↓
    test.success_rate: test Succ ↑
    test.mpjpe_mm: test E_MPJPE ↓
  rows:
    vanilla: vanilla, partner summary but no contact masks
