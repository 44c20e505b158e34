# interplay experiment: every key, with its default and meaning.
#
# Every value here equals the built-in Rust default (a test checks it, so the two cannot
# drift); the only exceptions are the paths, which this file anchors to the repository's
# `runs/` folder. Experiments compose with `extends:` (a path or a list of paths, relative
# to the file that names them). Layers merge like JSON Merge Patch (RFC 7396): maps merge
# deeply, lists and scalars replace, and `null` deletes a key (that is how a preset
# removes a reward term). Override any key on the command line:
# `interplay config show experiments/base.yaml --set run.threads=2`.
# Unknown keys are errors that name the file, the key path and the line.
# Relative paths are relative to the file that sets the key.

# Experiment name: runs are written to <run.output_dir>/<name>/<run-id>/.
name: base
# Free text shown in reports.
description: ""

robot:
  # Built-in robot model. `h1` is the Unitree H1 (19 DoF) authored in assets/robots/h1/.
  name: h1
  # Or a robot of your own: a URDF and its robot config (gains, default pose,
  # keypoints). Give both or neither.
  urdf: null
  config: null
  # Per-joint changes of the robot config's default position and PD gains, by joint name:
  # `left_ankle_joint: {kp: 40.0, kd: 2.0}`; keys not given keep the robot's values.
  joints: {}
# One robot per agent instead, in agent order: `robots: [h1, g1]` is a mixed pair (person 0
# of every clip becomes the H1, person 1 the G1). Each entry is a built-in name or a whole
# robot section (`{name: h1, joints: {...}}`, `{urdf: ..., config: ...}`), and one entry on its
# own (`robots: g1`) is every agent's; with `robots` set, `robot.urdf`, `robot.config` and
# `robot.joints` are errors (they would be ignored).
# Not set here: every agent is `robot`. See docs/robots.md.
# robots: [h1, g1]

# Where the reference motions come from.
data:
  # library: the embedded two-person library (8 categories × 7 clips = 56, 30 fps,
  #          3–8 s; `interplay motion list`), retargeted with `retarget:` below.
  # clips:   a folder (data.path) of two-person clip npz files (`<category>_<NN>.npz`).
  # interx:  a folder (data.path) of Inter-X sequences (<GgggTtttAaaaRrrr>/P1.npz, P2.npz).
  # scripted: robot-FK interaction scripts (reach_hands, stand); no human data, no
  #          retargeting; env.clips selects among them.
  source: library
  # The folder of `clips` / `interx`.
  path: null
  # Which clips to retarget: `all`, clip names (handshake_00, a file stem, an Inter-X id)
  # or categories (hug, handshake, high_five, linked_arms, shoulder_to_shoulder,
  # dance_holding_hands, push, pat_on_back). Unknown names are errors.
  clips: [all]
  # Held-out clips, the same syntax as `clips` and none of them a training clip: the final
  # evaluation also plays them (retargeted like the training clips) and writes
  # `test_eval.json` and the summary's `test.*` (the small-scale table grids use it).
  # Default: none.
  # test_clips: [hug_05, handshake_05]
  # Keep only the first N frames of every clip (null: whole clips). Short clips make quick
  # runs: 45 frames = 1.5 s.
  max_frames: null
  # Body model of the clips: `builtin` (the built-in parametric body) or an SMPL-format npz.
  body: builtin

# Human clips → two robot reference motions (interplay-retarget). Paper-default params cost
# about 1–4 s per clip and method in a release build on one core (handshake_00: phc 1.1 s,
# harmanoid 1.4 s; hug_00: harmanoid 4.6 s), about 20× more in a debug build.
retarget:
  # direct_copy (ExBody rotation copy), phc (single PHC per person), phc_ic (PHC + the
  # interaction constraint), harmanoid (contact-aware: regularised shape fit, root-offset
  # optimisation, contact masks).
  method: harmanoid
  # Cache of retargeted references: <cache_dir>/<clip>/<method>-<hash>.npz, keyed by a hash
  # of every input (method, params, robot, body, clip content, crate version); parallel
  # runs share it safely. null: retarget on every run.
  cache_dir: ../runs/retarget-cache
  params:
    # PHC shape fit of the body to the robot (phc, phc_ic; direct_copy's evaluation body).
    shape_fit:
      lr: 0.1            # Adam learning rate (PHC 0.1)
      iterations: 3000   # PHC 3000
      lambda: 0.0        # λ of the λ‖β‖² regulariser (0 = PHC)
      fit_scale: true    # also fit the global scale s
    # Per-frame robot motion fit to the keypoint targets.
    motion_fit:
      lr: 0.02           # Adam learning rate (PHC 0.02)
      iterations: 500    # PHC 500
      dof_reg: 0.01      # weight of mean(q²)
      smooth_size: 5     # Gaussian smoothing kernel in frames (odd; 1 disables)
      smooth_sigma: 0.75 # its σ in frames
      ground: true       # ground each robot on its lowest collision point at frame 0
      # Weight of the foot-level term: keeps each foot's sole parallel to the ground (0: PHC,
      # feet left to the keypoints; on H1 the toe keypoints then tip the toes 25° down and
      # the grounded robot stands on its toe edge). Presets that train use 1.0.
      foot_level: 0.0
    # The interaction constraint of phc_ic.
    ic:
      weight: 0.5        # relative to the mean keypoint distance (m)
      sigma_iw: 0.2      # importance temperature σ_iw (m)
      d_min: 0.03        # denominator guard (m)
      keypoints:         # upper-body robot keypoints of the term
        - head_link
        - left_shoulder_roll_link
        - left_elbow_link
        - left_hand_link
        - right_shoulder_roll_link
        - right_elbow_link
        - right_hand_link
    harmanoid:
      # The regularised shape fit (the paper's λ = 0.0016).
      shape_fit:
        lr: 0.1
        iterations: 3000
        lambda: 0.0016
        fit_scale: true
      # Root offset of agent 0 that brings the contact points together without penetration.
      root_offset:
        lr: 0.005
        iterations: 300
        penetration_weight: 1.0
        dofs: planar       # planar (Δx, Δy, yaw: feet stay on the floor) or full
        max_pairs: 20000   # contact pairs used at most (uniform subsampling beyond)
      # Refinement of robot 0's planar offset on the robots' collision shapes.
      refine:
        iterations: 150    # 0 disables
        lr: 0.004
        penetration_weight: 20.0
        search: 0.25       # shape pairs farther apart at the start are ignored (m)
    # Human mesh–mesh contact distance ε (m).
    contact_eps: 0.005

# The two-robot env (interplay-envs; docs/rewards.md has the reward catalogue).
env:
  # Task id; only interaction_tracking.
  task: interaction_tracking
  # Which loaded clips the env plays: all, {clip: NAME}, {category: NAME}, {names: [..]}.
  clips: all
  # Episode time limit (s); episodes also end (truncated) at the clip end.
  episode_s: 10.0
  # PD target = offset + action_scale × action (action_scale is the robot config's).
  action:
    # default:   the robot config's default joint pose (HOVER, BeyondMimic; the paper's).
    # reference: the reference joint pose of the frame the step is judged against (PHC's
    #            residual action: a zero action already tracks the reference joints).
    offset: default
    # The Python envs (VecEnv, PettingZoo, TorchRL, BenchMARL) clip actions to ±clip and
    # report it as their action Box (default 10; the native learner does not read it):
    # clip: 10.0
  # Observation groups: lists of terms, `NAME` or {term: NAME, noise: U(±noise)}.
  # Terms: base_ang_vel, base_lin_vel, projected_gravity, joint_pos_rel, joint_vel,
  # last_action, ref_joint_pos, ref_joint_vel, ref_anchor_pos_b, ref_anchor_ori_b,
  # ref_body_pos_h, ref_body_rel_h, ref_body_vel_h, body_pos_b, body_ori_b, body_pos_h,
  # partner_summary, ref_contact_self, ref_contact_partner, contact_state,
  # contact_force_mag, ref_phase, agent_id.
  observations:
    # The actor's (deployable) terms: the paper's interactive observation
    # (proprioception, targets, partner summary, reference contacts self/partner,
    # measured contact, phase).
    policy:
      - {term: base_ang_vel, noise: 0.2}
      - {term: projected_gravity, noise: 0.05}
      - {term: joint_pos_rel, noise: 0.01}
      - {term: joint_vel, noise: 0.5}
      - last_action
      - ref_joint_pos
      - ref_joint_vel
      - {term: ref_anchor_pos_b, noise: 0.25}
      - {term: ref_anchor_ori_b, noise: 0.05}
      - ref_body_pos_h
      - partner_summary
      - ref_contact_self
      - ref_contact_partner
      - contact_state
      - ref_phase
    # The critic's terms (noise ignored): the policy terms plus privileged ones.
    critic:
      - base_ang_vel
      - projected_gravity
      - joint_pos_rel
      - joint_vel
      - last_action
      - ref_joint_pos
      - ref_joint_vel
      - ref_anchor_pos_b
      - ref_anchor_ori_b
      - ref_body_pos_h
      - partner_summary
      - ref_contact_self
      - ref_contact_partner
      - contact_state
      - ref_phase
      - base_lin_vel
      - body_pos_b
      - body_ori_b
      - contact_force_mag
      - agent_id
    # Per-agent terms whose concatenation over both agents is the global state of the
    # centralized critic; null: the critic terms.
    state: null
    # The Python envs clip every observation array to ±clip and report it as their Box
    # bounds (default 100, legged_gym's clip_observations; the native learner clips its
    # normalized observations at learner.ppo.obs_clip instead):
    # clip: 100.0
  # Reward terms by instance name: {fn, weight, group?, params...}; null removes a term,
  # weight 0 disables it. This map REPLACES the built-in table once a file sets it, so
  # every default term is listed here and presets delete or change them.
  # r_i = Σ weight · scale(group) · value_i; groups scale with the curriculum.
  rewards:
    # HOVER tracking terms (HOVER's scales ÷ 16), individual, group tracking.
    joint_pos: {fn: track_joint_pos_exp, weight: 2.0, sigma: 0.5}          # exp(−mean Δq²/σ)
    joint_vel: {fn: track_joint_vel_exp, weight: 1.0, sigma: 1.0}          # the curriculum's r_vel
    body_lin_vel: {fn: track_body_lin_vel_exp, weight: 0.5, sigma: 10.0}   # keypoint velocities
    body_ang_vel: {fn: track_body_ang_vel_exp, weight: 0.5, sigma: 10.0}   # link angular velocities
    # lower/upper keypoint positions; params (defaults) sigma_lower 0.5, sigma_upper 0.03,
    # lower_weight 0.5, upper_weight 1.0.
    body_pos: {fn: track_body_pos_extended_exp, weight: 1.875}
    vr_keypoints: {fn: track_vr_keypoints_exp, weight: 3.125, sigma: 0.03} # hands and head
    # The paper's interaction reward (team, group interaction): relative keypoint geometry
    # of the two robots, weighted towards close pairs.
    interaction: {fn: interaction_exp, weight: 2.0, sigma_iw: 0.1, sigma_int: 2.0, d_min: 0.03}
    # Expected contact reward on reference-contact links (team, group contact).
    contact: {fn: contact_expected, weight: 0.5, f_min: 10.0, f_max: 200.0, kappa: 0.5, r_max: 1.0}
    # Unexpected contact penalty on the other links (team, group contact).
    contact_penalty: {fn: contact_unexpected, weight: -0.5, tau: 15.0, kappa: 0.5}
    # Regularizers (individual, never scaled).
    action_rate: {fn: action_rate_l2, weight: -0.1}       # Σ (a_t − a_{t−1})²
    torques: {fn: joint_torques_l2, weight: -0.00001}     # Σ τ²
    joint_limits: {fn: joint_pos_limits, weight: -10.0, soft_ratio: 0.9}
    termination: {fn: termination, weight: -15.0}          # 1 on the terminating step
  # Multiply every reward by the control period (IsaacLab style); false as in HOVER.
  rewards_scale_by_dt: false
  # The paper's curriculum: tracking scale shrinks and interaction/contact scales grow as
  # joint-velocity tracking becomes proficient (updated once per training iteration).
  curriculum:
    enabled: true                 # off: every scale stays 1
    velocity_term: joint_vel      # reward instance whose kernel measures proficiency
    proficiency: 0.8              # kernel value k* counted as proficient (s = 1)
    min_tracking_scale: 0.25      # lower clamp of the tracking scale
    max_interaction_scale: 4.0    # upper clamp of the interaction and contact scale
    # Our addition: the scales move only when at most this share of the episodes finished
    # since the last update ended in a fall (null: whatever the falls).
    max_fall_share: null
    # Our addition: the first this many training iterations run with robot–robot collisions
    # off (each robot as if alone), so each learns to balance before it can lean on its
    # partner; evaluation always has them (null: none). Independent of `enabled`.
    solo_iterations: null
  # Terminations (null disables one).
  terminations:
    anchor_height: 0.25           # |z_ref − z| of torso_link above this (m); BeyondMimic
    anchor_orientation: 0.8       # |g_z(ref) − g_z| of the anchor's projected gravity
    mean_body_distance: null      # mean keypoint error above this (m); HOVER eval uses 0.5
    ground_contact: 1.0           # ground force (N) on any non-foot link
  # Reference-state initialization.
  reset:
    sampling: adaptive            # uniform | adaptive (BeyondMimic failure bins) | start
    clip_order: random            # random | round_robin
    bin_s: 1.0                    # adaptive-sampling bin length (s)
    ema_alpha: 0.001              # EMA factor of the failure levels
    uniform_ratio: 0.1            # uniform share of the bin distribution
    joint_pos_noise: 0.0          # ± rad added to the reference joints at reset
  # Measured contact: force (N) above which a link counts as in contact.
  contact:
    threshold: 1.0
  # Keypoint sets, by keypoint name (links or the robot's extended keypoints). A set left
  # null is the robot config's `body_sets` (for the H1: HOVER's 23 tracked bodies, the pelvis
  # and legs as the lower body, hands and head as VR points, the upper body for r_int).
  bodies:
    tracked: null                 # tracked by body rewards, terminations, observations, metrics
    lower: null                   # the lower-body subset of `tracked` (HOVER's extended-position term)
    vr: null                      # VR keypoints (hands and head)
    interaction: null             # upper-body keypoints U of the interaction reward and the partner summary
  # Physics.
  sim:
    # physics backend: articulated (our tree-sparse dynamics with parry's contacts, ~7x
    # faster) | rapier (rapier3d multibodies, the reference it is tested against; the -v0
    # benchmark tasks pin it). See benchmarks/README.md.
    backend: articulated
    dt: 0.005                     # physics step (s), the paper's
    decimation: 4                 # physics steps per control step (50 Hz policy)
    gravity: [0.0, 0.0, -9.81]    # m/s², finite, magnitude at most 100
    solver:
      substeps: 1                 # rapier substeps per step (dominates the cost)
      pgs_iterations: 4           # PGS iterations per substep
      stabilization_iterations: 1
      contact_natural_frequency: 30.0        # Hz
      contact_damping_ratio: 10.0
      ground_contact_natural_frequency: 60.0 # Hz
      ground_contact_damping_ratio: 10.0
      max_corrective_velocity: 3.0           # m/s
      prediction_distance: 0.02              # m
      contact_recycling: true     # reuse contacts of pairs that barely moved
    ground:
      enabled: true
      height: 0.0
      friction: 1.0
      restitution: 0.0
    robot_friction: 1.0           # robot collider friction (robot–robot contacts)
    self_collision: false         # collisions between links of one robot
    # collisions between the two robots; false trains single-robot baselines on a pair's
    # motions (each robot as if alone). Evaluation always simulates robot–robot contact.
    robot_collision: true
    joint_limits: true            # joint limits as unilateral constraints
    # Bounds beyond which a scene is unhealthy (the episode ends, the step's reward is 0).
    health:
      max_linear_speed: 50.0      # m/s
      max_angular_speed: 200.0    # rad/s
      max_penetration: 0.05       # m

# Which registered learner trains (`interplay learners` lists them): ppo, constant_search
# (an example baseline), or one a program registered (docs/benchmark.md). Each learner reads
# its settings from the section named after it (`learner.ppo`, `learner.constant_search:
# {sigma: 0.1, steps: 100}`); only the selected one's is used. Earlier versions had PPO's
# section at the top level as `algo:`, which still loads (with a warning) and hashes the same.
learner:
  name: ppo
  # PPO / MAPPO (interplay-algos; rsl_rl defaults).
  ppo:
    n_steps: 24                   # rollout steps per env per iteration
    n_epochs: 5                   # epochs over the rollout
    n_minibatches: 4              # mini-batches per epoch
    gamma: 0.99                   # discount
    gae_lambda: 0.95              # GAE λ
    clip_coef: 0.2                # PPO ratio clip (also the value clip)
    clip_value_loss: true
    value_coef: 1.0               # value-loss coefficient (loss = ½ MSE)
    entropy_coef: 0.01
    max_grad_norm: 1.0
    learning_rate: 0.001          # initial learning rate (one Adam)
    lr_schedule: adaptive         # fixed | linear | adaptive (rsl_rl's KL rule)
    desired_kl: 0.01              # target KL of `adaptive`
    anneal_iterations: 1500       # iterations of `linear`
    adam_eps: 1.0e-8
    normalize_advantages: true
    value_normalization: true     # regress normalized returns (MAPPO ValueNorm)
    obs_normalization: true       # running mean/std of policy and critic inputs
    obs_clip: 10.0                # clip of normalized observations
    # Features whose term has fixed bounds (the 0/1 contact masks): `running` statistics like
    # the rest (null: the default), or `bounds`, mapped from their bounds onto [-1, 1] (running
    # statistics blow a mask entry that is rarely 1 up to the clip).
    bounded_obs: null
    seed: 0                       # replaced by the run's seed
    network:
      actor_hidden: [512, 256, 128]
      critic_hidden: [512, 256, 128]
      activation: elu
      init_std: 1.0               # initial action standard deviation
      hidden_gain: 1.4142135      # orthogonal-init gain of hidden layers (√2)
      actor_out_gain: 0.01
      critic_out_gain: 1.0
      share_parameters: true      # one actor and critic for both agents (one each if their spaces differ)
      agent_id: false             # append the one-hot agent id to the actor input
      critic_input: local         # local (shared PPO) | centralized (MAPPO global state)

run:
  # One run per seed.
  seeds: [0]
  # Root of run directories (the repository's runs/).
  output_dir: ../runs
  # Worker threads for one run; 0 uses every core (more than the cores are clamped to them).
  threads: 0
  # Training iterations (each collects learner.ppo.n_steps steps in every env, then updates).
  iterations: 100
  # Parallel scenes: 1..16384, and at least 1 MiB each must fit the available memory.
  n_envs: 8
  # Save a checkpoint every this many iterations (0: only at the end).
  checkpoint_every: 0
  # Episodes of the deterministic policy in the evaluation before and after training (>= 1).
  eval_episodes: 8
  # Evaluate every this many iterations during training (0: only before and after).
  eval_every: 0
  # Save a GIF of the first episode of every evaluated clip in the final evaluation.
  eval_video: true
