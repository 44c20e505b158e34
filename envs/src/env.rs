//! [`InteractionEnv`]: the vectorized multi-humanoid `interaction_tracking` env (two robots in
//! the paper's task; one robot per agent of the clips, any number).
//!
//! Step order of every env (one rayon task per env; details in the crate docs):
//! action → decimation × physics → terminations → rewards → reset (if done) → advance the
//! reference → observations. After a reset to frame k0 the reference advances to k0 + 1; the
//! observation at frame k shows frame k's targets and the next step is judged against frame k.

use std::sync::Arc;

use nalgebra::Vector3;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

use interplay_core::env::{
    AgentSpaces, EnvError, EnvSpec, INFO_FELL, INFO_LENGTH, INFO_RETURN, INFO_RETURN_UNSCALED,
    INFO_TERM_PREFIX, StepOutput, VecMultiAgentEnv, check_actions,
};
use interplay_core::spaces::BoxSpace;
use interplay_robot::Robot;
use interplay_sim::{
    Actuation, ActuationTables, ArticulationSpec, Backend, RobotSpawn, RobotState, Scene, SceneSpec,
};

use crate::bodies::BodySets;
use crate::config::{ActionOffset, ClipSelection, EnvConfig};
use crate::context::{AgentStep, JointLimits, StepContext};
use crate::curriculum::{Curriculum, CurriculumStats};
use crate::error::{EnvsError, Result};
use crate::metrics::EpisodeRecord;
use crate::obs::{ObsContext, ObsEntry, ObsGroup, ObsLayout, PerGroup, group_space, resolve_group};
use crate::reference::{BodyFrame, ReferencePair, ReferenceTrack};
use crate::rewards::{ActiveTerm, RewardGroup, build_terms};
use crate::sampling::{ClipBins, ClipOrder, sample_frame};
use crate::terminations::{TerminationConfig, TerminationReason};

/// One agent's robot and everything resolved against it (agents may be different robots).
struct AgentModel {
    robot: Robot,
    sets: BodySets,
    limits: JointLimits,
    observations: PerGroup<Vec<ObsEntry>>,
    /// The robot's sim model and actuation, built once and shared by every scene (and by the
    /// agents that play the same robot).
    sim: (Arc<ArticulationSpec>, Arc<Actuation>),
}

impl AgentModel {
    fn dof(&self) -> usize {
        self.robot.model.dof()
    }
}

/// Everything the per-env step reads and never writes.
struct Shared {
    /// One per agent.
    agents: Vec<AgentModel>,
    terms: Vec<ActiveTerm>,
    tracks: Vec<ReferenceTrack>,
    terminations: TerminationConfig,
    cfg: EnvConfig,
    max_steps: usize,
    dt: f64,
    n_envs: usize,
    /// Robots per scene: the agent count of the clips.
    n_agents: usize,
    /// The width of one agent's row of actions, `policy` and `critic` observations (the
    /// widest agent's; narrower agents are padded with zeros). `state` is unpadded.
    rows: PerGroup<usize>,
    act_row: usize,
    /// Flat widths of one env's `policy` and `critic` rows (every agent) and of its state.
    widths: PerGroup<usize>,
}

/// Per-step inputs computed serially before the parallel section.
struct StepInputs<'a> {
    scales: Vec<f64>,
    probs: &'a [Vec<f64>],
    record: bool,
}

/// One finished episode's statistics.
#[derive(Clone, Debug, Default)]
struct Finished {
    returns: Vec<f64>,
    length: usize,
    term_sums: Vec<Vec<f64>>,
    returns_unscaled: Vec<f64>,
    reasons: Vec<Option<TerminationReason>>,
    failure: Option<(usize, usize)>,
    record: Option<EpisodeRecord>,
}

/// One env's scene and episode state.
struct Slot {
    index: usize,
    scene: Scene,
    rng: ChaCha8Rng,
    episodes: usize,
    clip: usize,
    frame: usize,
    steps: usize,
    // Per agent (`[agent]`), `n_agents` entries each.
    action: Vec<Vec<f64>>,
    last_action: Vec<Vec<f64>>,
    sim: Vec<BodyFrame>,
    ground: Vec<Vec<Vector3<f64>>>,
    from_robot: Vec<Vec<Vector3<f64>>>,
    torques: Vec<Vec<f64>>,
    /// `term_sums[term][agent]`.
    term_sums: Vec<Vec<f64>>,
    returns: Vec<f64>,
    /// The return with every curriculum scale at 1 (comparable across the curriculum).
    returns_unscaled: Vec<f64>,
    vel_kernel: (f64, usize),
    rewards: Vec<f64>,
    terminated: Vec<bool>,
    /// `term_values[term * n_agents + agent]`: this step's unweighted term values (a buffer
    /// kept between steps).
    term_values: Vec<f64>,
    truncated: bool,
    done: bool,
    obs: PerGroup<Vec<f32>>,
    final_obs: PerGroup<Vec<f32>>,
    finished: Option<Finished>,
    record: Option<EpisodeRecord>,
    /// CPU time of whole steps and of their physics (s), for the benchmark.
    timing: (f64, f64),
}

/// The vectorized `interaction_tracking` env (implements [`VecMultiAgentEnv`]).
pub struct InteractionEnv {
    spec: EnvSpec,
    shared: Arc<Shared>,
    slots: Vec<Slot>,
    curriculum: Curriculum,
    bins: Vec<ClipBins>,
    vel_term: Option<usize>,
    /// `(fell, finished)` episodes since the last curriculum update.
    falls: (usize, usize),
    recording: bool,
    records: Vec<EpisodeRecord>,
}

fn select_clips(sel: &ClipSelection, library: &[ReferencePair]) -> Result<Vec<ReferencePair>> {
    let pick = |f: &dyn Fn(&ReferencePair) -> bool| {
        library.iter().filter(|c| f(c)).cloned().collect::<Vec<_>>()
    };
    let chosen = match sel {
        ClipSelection::All => library.to_vec(),
        ClipSelection::Clip(n) => pick(&|c| &c.name == n),
        ClipSelection::Category(cat) => pick(&|c| &c.category == cat),
        ClipSelection::Names(names) => {
            if let Some((i, n)) = names
                .iter()
                .enumerate()
                .find(|(_, n)| !library.iter().any(|c| &c.name == *n))
            {
                return Err(EnvsError::config(
                    format!("clips.names[{i}]"),
                    format!("no clip `{n}` in the library"),
                ));
            }
            pick(&|c| names.contains(&c.name))
        }
    };
    if chosen.is_empty() {
        let known: Vec<&str> = library.iter().map(|c| c.name.as_str()).collect();
        return Err(EnvsError::config(
            "clips",
            format!("selects no clip; library: {}", known.join(", ")),
        ));
    }
    Ok(chosen)
}

fn joint_limits(robot: &Robot) -> JointLimits {
    let (lower, upper) = robot.model.position_limits();
    let effort = robot
        .model
        .actuated_joints()
        .iter()
        .map(|&j| robot.model.joints[j].limit.effort)
        .collect();
    JointLimits {
        lower,
        upper,
        effort,
        default_q: robot.default_q().to_vec(),
    }
}

/// The observation groups of `cfg` resolved for agent `agent` of a scene whose robots have
/// the body sets `sets`; a `state` of `null` is the critic's terms.
fn resolve_observations(
    cfg: &EnvConfig,
    agent: usize,
    sets: &[BodySets],
) -> Result<PerGroup<Vec<ObsEntry>>> {
    let specs = &cfg.observations;
    PerGroup {
        policy: &specs.policy,
        critic: &specs.critic,
        state: specs.state.as_ref().unwrap_or(&specs.critic),
    }
    .try_map(|group, specs| {
        resolve_group(
            &format!("observations.{}", group.name()),
            specs,
            agent,
            sets,
        )
    })
}

/// The observation layout `(term, dim)` per group of each agent of an env of `cfg` whose
/// agents are `robots` (one per agent) ([`InteractionEnv::observation_layout`]), without
/// building one (no references needed).
pub fn observation_layouts_of(cfg: &EnvConfig, robots: &[&Robot]) -> Result<Vec<ObsLayout>> {
    let sets = robots
        .iter()
        .map(|r| BodySets::resolve(&cfg.bodies, r))
        .collect::<Result<Vec<_>>>()?;
    (0..robots.len())
        .map(|a| {
            Ok(resolve_observations(cfg, a, &sets)?
                .map(|_, g| g.iter().map(|e| (e.name, e.dim)).collect()))
        })
        .collect()
}

/// One robot per agent: `robots` has one for every agent, or one per agent.
pub fn robots_per_agent(robots: &[Robot], n_agents: usize) -> Result<Vec<&Robot>> {
    match robots.len() {
        1 => Ok(vec![&robots[0]; n_agents]),
        n if n == n_agents => Ok(robots.iter().collect()),
        n => Err(EnvsError::config(
            "robots",
            format!(
                "{n} robots for clips of {n_agents} agents: give one robot for every agent, \
                 or one per agent"
            ),
        )),
    }
}

/// The agent count every selected clip shares (a scene has one robot per agent).
fn common_agent_count(tracks: &[ReferencePair]) -> Result<usize> {
    let Some(first) = tracks.first() else {
        return Err(EnvsError::config("clips", "selects no clip"));
    };
    let n = first.n_agents();
    if let Some(other) = tracks.iter().find(|t| t.n_agents() != n) {
        return Err(EnvsError::config(
            "clips",
            format!(
                "clip `{}` has {} agents but clip `{}` has {n}: the clips of one env need the \
                 same agent count",
                other.name,
                other.n_agents(),
                first.name
            ),
        ));
    }
    Ok(n)
}

impl InteractionEnv {
    /// Builds `n_envs` scenes of `robot` playing the clips of `library` that `cfg.clips`
    /// selects; a scene has one robot per agent of the clips (all clips must agree).
    pub fn new(
        cfg: &EnvConfig,
        robot: &Robot,
        library: &[ReferencePair],
        n_envs: usize,
    ) -> Result<Self> {
        Self::with_robots(cfg, std::slice::from_ref(robot), library, n_envs)
    }

    /// [`InteractionEnv::new`] with one robot per agent (`robots[a]` plays agent `a`'s
    /// motions), or one robot for every agent.
    pub fn with_robots(
        cfg: &EnvConfig,
        robots: &[Robot],
        library: &[ReferencePair],
        n_envs: usize,
    ) -> Result<Self> {
        cfg.validate()?;
        if n_envs == 0 {
            return Err(EnvsError::config("n_envs", "must be >= 1"));
        }
        let dt = cfg.sim.control_dt();
        let clips = select_clips(&cfg.clips, library)?;
        let n_agents = common_agent_count(&clips)?;
        let robots = robots_per_agent(robots, n_agents)?;
        let tracks = clips
            .iter()
            .map(|p| ReferenceTrack::build(p, &robots, dt))
            .collect::<Result<Vec<_>>>()?;
        if let Some(t) = tracks.iter().find(|t| t.len() < 2) {
            return Err(EnvsError::reference(
                &t.name,
                "shorter than two control steps",
            ));
        }
        let sets = robots
            .iter()
            .map(|r| BodySets::resolve(&cfg.bodies, r))
            .collect::<Result<Vec<_>>>()?;
        let terms = build_terms(cfg.rewards.iter())?;
        let mut models: Vec<(Arc<ArticulationSpec>, Arc<Actuation>)> = Vec::new();
        let mut agents = Vec::with_capacity(n_agents);
        for (a, robot) in robots.iter().enumerate() {
            let model = ArticulationSpec::from_robot(robot)?;
            let act = Actuation::from_tables(&model, &ActuationTables::from_robot(robot))?;
            let sim = match models.iter().find(|(m, c)| **m == model && **c == act) {
                Some(shared) => shared.clone(),
                None => {
                    models.push((Arc::new(model), Arc::new(act)));
                    models[models.len() - 1].clone()
                }
            };
            agents.push(AgentModel {
                robot: (*robot).clone(),
                sets: sets[a].clone(),
                limits: joint_limits(robot),
                observations: resolve_observations(cfg, a, &sets)?,
                sim,
            });
        }
        // Per agent; the global state is every agent's `state` terms.
        let dims: Vec<PerGroup<usize>> = agents
            .iter()
            .map(|m| m.observations.map(|_, g| g.iter().map(|e| e.dim).sum()))
            .collect();
        let widest = |group: ObsGroup| dims.iter().map(|d| *d.get(group)).max().unwrap_or(0);
        let rows = PerGroup {
            policy: widest(ObsGroup::Policy),
            critic: widest(ObsGroup::Critic),
            state: widest(ObsGroup::State),
        };
        let state_dim: usize = dims.iter().map(|d| d.state).sum();
        let vel_term = terms
            .iter()
            .position(|t| t.name == cfg.curriculum.velocity_term);
        if cfg.curriculum.enabled && vel_term.is_none() {
            return Err(EnvsError::config(
                "curriculum.velocity_term",
                format!("no active reward term `{}`", cfg.curriculum.velocity_term),
            ));
        }
        let spaces = agents
            .iter()
            .map(|m| AgentSpaces {
                action: BoxSpace::unbounded(m.dof()),
                policy_obs: group_space(&m.observations.policy),
                critic_obs: group_space(&m.observations.critic),
            })
            .collect();
        let state: Vec<ObsEntry> = agents
            .iter()
            .flat_map(|m| m.observations.state.iter().cloned())
            .collect();
        let state_space = group_space(&state);
        debug_assert_eq!(state_space.flat_dim(), state_dim);
        let spec = EnvSpec::new(
            n_envs,
            spaces,
            state_space,
            terms.iter().map(|t| t.name.clone()).collect(),
        );
        let act_row = spec.act_dim();
        let bins = tracks
            .iter()
            .map(|t| ClipBins::new(t.len(), dt, cfg.reset.bin_s))
            .collect();
        let max_steps = ((cfg.episode_s / dt).round() as usize).max(1);
        let shared = Arc::new(Shared {
            agents,
            terms,
            terminations: cfg.terminations.clone(),
            cfg: cfg.clone(),
            tracks,
            max_steps,
            dt,
            n_envs,
            n_agents,
            widths: PerGroup {
                policy: n_agents * rows.policy,
                critic: n_agents * rows.critic,
                state: state_dim,
            },
            rows,
            act_row,
        });
        let slots = (0..n_envs)
            .map(|e| Slot::new(e, &shared))
            .collect::<Result<Vec<_>>>()?;
        let mut env = InteractionEnv {
            spec,
            shared,
            slots,
            curriculum: Curriculum::new(cfg.curriculum.clone()),
            bins,
            vel_term,
            falls: (0, 0),
            recording: false,
            records: Vec::new(),
        };
        env.apply_solo_phase();
        Ok(env)
    }

    /// Robot–robot collisions as the config says, except off during the curriculum's solo
    /// phase (`curriculum.solo_iterations`).
    fn apply_solo_phase(&mut self) {
        let on = self.shared.cfg.sim.robot_collision && !self.curriculum.solo();
        for slot in &mut self.slots {
            if slot.scene.config().robot_collision != on {
                slot.scene.set_robot_collision(on);
            }
        }
    }

    /// The active reward terms `(instance, function, weight, group)` (the start-up table).
    pub fn reward_table(&self) -> Vec<(String, &'static str, f64, RewardGroup)> {
        self.shared
            .terms
            .iter()
            .map(|t| (t.name.clone(), t.function, t.weight, t.group))
            .collect()
    }

    /// Names and dimensions of the terms of each observation group of agent `a` (agents
    /// that are different robots have different layouts).
    pub fn observation_layout(&self, a: usize) -> ObsLayout {
        self.shared.agents[a]
            .observations
            .map(|_, g| g.iter().map(|e| (e.name, e.dim)).collect())
    }

    /// Clip names in play, in index order.
    pub fn clip_names(&self) -> Vec<&str> {
        self.shared.tracks.iter().map(|t| t.name.as_str()).collect()
    }

    /// Adaptive-sampling failure levels per clip and bin.
    pub fn failure_bins(&self) -> &[ClipBins] {
        &self.bins
    }

    /// The curriculum state.
    pub fn curriculum(&self) -> &Curriculum {
        &self.curriculum
    }

    /// Restores curriculum scales (e.g. when resuming).
    pub fn set_curriculum_scales(&mut self, tracking: f64, interaction: f64) {
        self.curriculum.tracking_scale = tracking;
        self.curriculum.interaction_scale = interaction;
    }

    /// One curriculum update from the velocity-kernel statistics gathered since the last call
    /// (call once per training iteration; log the returned stats).
    pub fn update_curriculum(&mut self) -> CurriculumStats {
        let (sum, n) = self.slots.iter_mut().fold((0.0, 0), |(s, n), slot| {
            let (a, b) = std::mem::take(&mut slot.vel_kernel);
            (s + a, n + b)
        });
        let (fell, finished) = std::mem::take(&mut self.falls);
        let fall_share = (finished > 0).then(|| fell as f64 / finished as f64);
        let stats = self
            .curriculum
            .update((n > 0).then(|| sum / n as f64), fall_share);
        self.apply_solo_phase();
        stats
    }

    /// Records every episode (tracked keypoints, contacts, terminations) for evaluation.
    pub fn set_recording(&mut self, on: bool) {
        self.recording = on;
    }

    /// Takes the episodes recorded since the last call (in the order they finished).
    pub fn take_records(&mut self) -> Vec<EpisodeRecord> {
        std::mem::take(&mut self.records)
    }

    /// Simulated state of agent `a` in env `e` (for tests and renderers).
    pub fn sim_frame(&self, e: usize, a: usize) -> Option<&BodyFrame> {
        self.slots.get(e).and_then(|s| s.sim.get(a))
    }

    /// The control-rate reference of clip `clip` (an index of [`InteractionEnv::clip_names`]).
    pub fn track(&self, clip: usize) -> Option<&ReferenceTrack> {
        self.shared.tracks.get(clip)
    }

    /// The control period (s): one env step.
    pub fn control_dt(&self) -> f64 {
        self.shared.dt
    }

    /// Robots (agents) per scene: the agent count of the clips.
    pub fn n_agents(&self) -> usize {
        self.shared.n_agents
    }

    /// The robot agent `a` plays.
    pub fn robot(&self, a: usize) -> &Robot {
        &self.shared.agents[a].robot
    }

    /// Current `(clip, frame)` of env `e`.
    pub fn phase(&self, e: usize) -> Option<(usize, usize)> {
        self.slots.get(e).map(|s| (s.clip, s.frame))
    }

    /// Mutable access to env `e`'s scene (tests and scripted perturbations).
    pub fn scene_mut(&mut self, e: usize) -> Option<&mut Scene> {
        self.slots.get_mut(e).map(|s| &mut s.scene)
    }

    /// CPU seconds spent in env steps and in their physics since the last call, summed over
    /// envs.
    pub fn take_timing(&mut self) -> (f64, f64) {
        self.slots.iter_mut().fold((0.0, 0.0), |(w, p), s| {
            let (a, b) = std::mem::take(&mut s.timing);
            (w + a, p + b)
        })
    }

    /// Raw physics only (benchmark baseline): sets the actions and advances every scene one
    /// control step, resetting a scene to a sampled reference state at the clip end or when
    /// unhealthy; no terminations, rewards or observations.
    pub fn step_physics_only(&mut self, actions: &[f32]) -> std::result::Result<(), EnvError> {
        check_actions(&self.spec, actions)?;
        let probs = self.probabilities();
        let sh = self.shared.clone();
        let (row, n) = (sh.act_row, sh.n_agents);
        self.slots
            .par_iter_mut()
            .zip(actions.par_chunks(n * row))
            .try_for_each(|(s, act)| {
                for a in 0..n {
                    s.set_action(a, &act[a * row..(a + 1) * row]);
                    s.apply_action(&sh, a)?;
                }
                let ok = s.scene.step().is_ok();
                s.frame += 1;
                if !ok || s.frame + 1 >= sh.tracks[s.clip].len() {
                    s.reset_episode(&sh, &probs, false)?;
                }
                Ok(())
            })
    }

    fn probabilities(&self) -> Vec<Vec<f64>> {
        self.bins
            .iter()
            .map(|b| b.probabilities(self.shared.cfg.reset.uniform_ratio))
            .collect()
    }

    fn scales(&self) -> Vec<f64> {
        self.shared
            .terms
            .iter()
            .map(|t| t.weight * self.curriculum.scale(t.group))
            .collect()
    }

    fn write_outputs(&mut self, out: &mut StepOutput) {
        let PerGroup {
            policy: pw,
            critic: cw,
            state: sw,
        } = self.shared.widths;
        let n = self.shared.n_agents;
        for s in &self.slots {
            let e = s.index;
            out.policy_obs[e * pw..(e + 1) * pw].copy_from_slice(&s.obs.policy);
            out.critic_obs[e * cw..(e + 1) * cw].copy_from_slice(&s.obs.critic);
            out.state[e * sw..(e + 1) * sw].copy_from_slice(&s.obs.state);
            for a in 0..n {
                out.rewards[e * n + a] = s.rewards[a] as f32;
                out.terminated[e * n + a] = s.terminated[a];
                out.truncated[e * n + a] = s.truncated && !s.terminated[a];
                out.active[e * n + a] = true;
            }
            out.episode_done[e] = s.done;
            if s.done {
                out.final_policy_obs[e * pw..(e + 1) * pw].copy_from_slice(&s.final_obs.policy);
                out.final_critic_obs[e * cw..(e + 1) * cw].copy_from_slice(&s.final_obs.critic);
                out.final_state[e * sw..(e + 1) * sw].copy_from_slice(&s.final_obs.state);
            }
        }
    }

    fn collect_finished(&mut self, out: &mut StepOutput) {
        let names: Vec<String> = self
            .shared
            .terms
            .iter()
            .map(|t| format!("{INFO_TERM_PREFIX}{}", t.name))
            .collect();
        for s in &mut self.slots {
            let Some(f) = s.finished.take() else { continue };
            for a in 0..f.returns.len() {
                out.episode_info.push(INFO_RETURN, f.returns[a] as f32);
                out.episode_info
                    .push(INFO_RETURN_UNSCALED, f.returns_unscaled[a] as f32);
                out.episode_info.push(INFO_LENGTH, f.length as f32);
                for (name, sums) in names.iter().zip(&f.term_sums) {
                    out.episode_info.push(name, sums[a] as f32);
                }
                out.episode_info
                    .push(INFO_FELL, f32::from(u8::from(f.reasons[a].is_some())));
                for r in TerminationReason::ALL {
                    out.episode_info.push(
                        &format!("termination/{}", r.name()),
                        f32::from(u8::from(f.reasons[a] == Some(r))),
                    );
                }
            }
            self.falls.1 += 1;
            if let Some((clip, frame)) = f.failure {
                self.falls.0 += 1;
                let b = &mut self.bins[clip];
                let bin = b.bin(frame);
                b.current[bin] += 1.0;
            }
            if let Some(r) = f.record {
                self.records.push(r);
            }
        }
        if self.shared.cfg.reset.sampling == crate::sampling::PhaseSampling::Adaptive {
            let alpha = self.shared.cfg.reset.ema_alpha;
            self.bins.iter_mut().for_each(|b| b.smooth(alpha));
        }
    }

    fn check_finite(&self, out: &StepOutput) -> std::result::Result<(), EnvError> {
        let n = self.shared.n_agents;
        let pd = self.shared.rows.policy;
        if let Some(i) = out.rewards.iter().position(|r| !r.is_finite()) {
            return Err(EnvError::NonFinite {
                what: "reward",
                env: i / n,
                agent: i % n,
            });
        }
        if let Some(i) = out.policy_obs.iter().position(|r| !r.is_finite()) {
            let row = i / pd.max(1);
            return Err(EnvError::NonFinite {
                what: "observation",
                env: row / n,
                agent: row % n,
            });
        }
        Ok(())
    }
}

impl VecMultiAgentEnv for InteractionEnv {
    fn spec(&self) -> &EnvSpec {
        &self.spec
    }

    fn end_iteration(&mut self) -> Vec<(String, f64)> {
        let stats = self.update_curriculum();
        stats
            .metrics()
            .into_iter()
            .filter(|(_, v)| v.is_finite())
            .map(|(k, v)| (k.to_owned(), v))
            .collect()
    }

    /// The two curriculum scales, then every clip's failure bins (smoothed, then current):
    /// adaptive sampling draws start frames from them, so an exact resume needs them too.
    /// Last, the curriculum's update count (the solo phase ends on it).
    fn schedule_state(&self) -> Vec<f64> {
        let mut v = vec![
            self.curriculum.tracking_scale,
            self.curriculum.interaction_scale,
        ];
        for b in &self.bins {
            v.extend(b.failed.iter().chain(&b.current));
        }
        v.push(self.curriculum.updates as f64);
        v
    }

    fn set_schedule_state(&mut self, state: &[f64]) -> std::result::Result<(), EnvError> {
        let bins: usize = self.bins.iter().map(|b| 2 * b.failed.len()).sum();
        // Checkpoints written before the update count was saved end after the bins.
        let updates = match state.len() {
            n if n == 2 || n == 2 + bins => None,
            n if n == 3 + bins => state.last().copied(),
            n => {
                return Err(EnvError::Schedule(format!(
                    "expected the 2 curriculum scales (tracking, interaction), {bins} \
                     failure-bin values and the update count, got {n} values"
                )));
            }
        };
        if let Some(u) = updates
            && !(u.is_finite() && u >= 0.0 && u.fract() == 0.0)
        {
            return Err(EnvError::Schedule(format!(
                "the curriculum's update count must be a whole number >= 0, got {u}"
            )));
        }
        self.set_curriculum_scales(state[0], state[1]);
        let mut rest = state[2..].iter();
        for b in &mut self.bins {
            for x in b.failed.iter_mut().chain(b.current.iter_mut()) {
                if let Some(v) = rest.next() {
                    *x = *v;
                }
            }
        }
        self.curriculum.updates = updates.map_or(0, |u| u as u64);
        self.apply_solo_phase();
        Ok(())
    }

    fn reset(&mut self, seed: u64, out: &mut StepOutput) -> std::result::Result<(), EnvError> {
        out.check(&self.spec)?;
        out.begin_step();
        let probs = self.probabilities();
        let sh = self.shared.clone();
        let record = self.recording;
        self.slots.par_iter_mut().try_for_each(|s| {
            s.rng = ChaCha8Rng::seed_from_u64(seed);
            s.rng.set_stream(s.index as u64);
            s.episodes = 0;
            s.vel_kernel = (0.0, 0);
            s.reset_episode(&sh, &probs, record)?;
            s.observe(&sh, false);
            Ok::<(), EnvError>(())
        })?;
        self.records.clear();
        self.write_outputs(out);
        out.episode_done.fill(false);
        self.check_finite(out)
    }

    fn step(&mut self, actions: &[f32], out: &mut StepOutput) -> std::result::Result<(), EnvError> {
        out.check(&self.spec)?;
        check_actions(&self.spec, actions)?;
        out.begin_step();
        let probs = self.probabilities();
        let inputs = StepInputs {
            scales: self.scales(),
            probs: &probs,
            record: self.recording,
        };
        let sh = self.shared.clone();
        let vel_term = self.vel_term;
        let per_env = sh.n_agents * sh.act_row;
        self.slots
            .par_iter_mut()
            .zip(actions.par_chunks(per_env))
            .try_for_each(|(s, a)| s.step(&sh, &inputs, a, vel_term))?;
        self.write_outputs(out);
        self.collect_finished(out);
        self.check_finite(out)
    }
}

fn backend(e: impl std::fmt::Display) -> EnvError {
    EnvError::Backend(e.to_string())
}

impl Slot {
    fn new(index: usize, sh: &Shared) -> Result<Self> {
        let first = &sh.tracks[0].frames;
        let n = sh.n_agents;
        let robots = sh
            .agents
            .iter()
            .enumerate()
            .map(|(a, m)| {
                let f = &first[a][0];
                RobotSpawn {
                    model: m.sim.0.clone(),
                    actuation: m.sim.1.clone(),
                    feet: m.robot.config.feet.clone(),
                    initial: RobotState::at_rest(*f.root(), f.q.clone()),
                    fixed_base: false,
                }
            })
            .collect();
        let scene = Scene::new(&SceneSpec {
            config: sh.cfg.sim.clone(),
            robots,
        })?;
        let per_agent = |f: fn(&AgentModel) -> usize| sh.agents.iter().map(f).collect::<Vec<_>>();
        let (joints, links) = (per_agent(AgentModel::dof), per_agent(|m| m.sets.n_links));
        let zeros = |sizes: &[usize]| sizes.iter().map(|&k| vec![0.0; k]).collect::<Vec<_>>();
        let forces = || {
            links
                .iter()
                .map(|&l| vec![Vector3::zeros(); l])
                .collect::<Vec<_>>()
        };
        Ok(Slot {
            index,
            scene,
            rng: ChaCha8Rng::seed_from_u64(0),
            episodes: 0,
            clip: 0,
            frame: 0,
            steps: 0,
            action: zeros(&joints),
            last_action: zeros(&joints),
            sim: vec![BodyFrame::default(); n],
            ground: forces(),
            from_robot: forces(),
            torques: zeros(&joints),
            term_sums: vec![vec![0.0; n]; sh.terms.len()],
            returns: vec![0.0; n],
            returns_unscaled: vec![0.0; n],
            vel_kernel: (0.0, 0),
            rewards: vec![0.0; n],
            terminated: vec![false; n],
            term_values: vec![0.0; sh.terms.len() * n],
            truncated: false,
            done: false,
            obs: sh.widths.map(|_, &w| vec![0.0; w]),
            final_obs: sh.widths.map(|_, &w| vec![0.0; w]),
            finished: None,
            record: None,
            timing: (0.0, 0.0),
        })
    }

    /// Reads every robot's state and the contact forces of the last step from the scene.
    fn read_scene(&mut self, sh: &Shared) -> std::result::Result<(), EnvError> {
        for a in 0..self.sim.len() {
            let kps = &sh.agents[a].robot.resolved().keypoints;
            let links = self.scene.link_states(a).map_err(backend)?;
            let st = self.scene.robot_state(a).map_err(backend)?;
            let f = &mut self.sim[a];
            f.link_pose.clear();
            f.link_linvel.clear();
            f.link_angvel.clear();
            for l in &links {
                f.link_pose.push(l.pose);
                f.link_linvel.push(l.linvel);
                f.link_angvel.push(l.angvel);
            }
            kps.positions_into(&f.link_pose, &mut f.keypoints)
                .map_err(backend)?;
            f.keypoint_vel.clear();
            for (p, k) in kps.points.iter().zip(&f.keypoints) {
                let origin = f.link_pose[p.link].translation.vector;
                f.keypoint_vel
                    .push(f.link_linvel[p.link] + f.link_angvel[p.link].cross(&(k - origin)));
            }
            f.q = st.joint_pos;
            f.qd = st.joint_vel;
            let c = self.scene.contacts();
            let fill = |dst: &mut Vec<Vector3<f64>>, src: Option<&Vec<Vector3<f64>>>| {
                dst.iter_mut().enumerate().for_each(|(i, d)| {
                    *d = src
                        .and_then(|s| s.get(i))
                        .copied()
                        .unwrap_or_else(Vector3::zeros)
                });
            };
            fill(&mut self.ground[a], c.ground.get(a));
            fill(&mut self.from_robot[a], c.from_robots.get(a));
            let t = self.scene.applied_torques(a).map_err(backend)?;
            self.torques[a].copy_from_slice(t);
        }
        Ok(())
    }

    /// Sets agent `a`'s PD targets from its current action: `offset + action_scale × action`,
    /// the offset being the default pose or this step's reference joints (`env.action`).
    fn apply_action(&mut self, sh: &Shared, a: usize) -> std::result::Result<(), EnvError> {
        match sh.cfg.action.offset {
            ActionOffset::Default => self.scene.set_action(a, &self.action[a]),
            ActionOffset::Reference => {
                let reference = &sh.tracks[self.clip].frames[a][self.frame].q;
                let scale = &sh.agents[a].robot.resolved().action_scale;
                let targets: Vec<f64> = reference
                    .iter()
                    .zip(scale)
                    .zip(&self.action[a])
                    .map(|((q, s), x)| q + s * x)
                    .collect();
                self.scene.set_targets(a, &targets)
            }
        }
        .map_err(backend)
    }

    /// Agent `a`'s action from its row of the flat actions (the padding of a narrower robot
    /// is ignored).
    fn set_action(&mut self, a: usize, row: &[f32]) {
        for (d, x) in self.action[a].iter_mut().zip(row) {
            *d = f64::from(*x);
        }
    }

    fn agent_step<'a>(&'a self, sh: &'a Shared, a: usize, frame: usize) -> AgentStep<'a> {
        let track = &sh.tracks[self.clip];
        AgentStep {
            sets: &sh.agents[a].sets,
            limits: &sh.agents[a].limits,
            sim: &self.sim[a],
            reference: &track.frames[a][frame],
            ref_contact: &track.contact[a][frame],
            ground_force: &self.ground[a],
            robot_force: &self.from_robot[a],
            torques: &self.torques[a],
            action: &self.action[a],
            last_action: &self.last_action[a],
            terminated: self.terminated[a],
        }
    }

    fn reset_episode(
        &mut self,
        sh: &Shared,
        probs: &[Vec<f64>],
        record: bool,
    ) -> std::result::Result<(), EnvError> {
        let n_clips = sh.tracks.len();
        self.clip = match sh.cfg.reset.clip_order {
            ClipOrder::Random => self.rng.random_range(0..n_clips),
            ClipOrder::RoundRobin => (self.index + self.episodes * sh.n_envs) % n_clips,
        };
        self.episodes += 1;
        let track = &sh.tracks[self.clip];
        let bins = ClipBins::new(track.len(), sh.dt, sh.cfg.reset.bin_s);
        self.frame = sample_frame(
            sh.cfg.reset.sampling,
            &bins,
            &probs[self.clip],
            &mut self.rng,
        );
        self.scene.reset();
        let noise = sh.cfg.reset.joint_pos_noise;
        for a in 0..sh.n_agents {
            let f = &track.frames[a][self.frame];
            let mut q = f.q.clone();
            if noise > 0.0 {
                q.iter_mut()
                    .for_each(|v| *v += self.rng.random_range(-noise..=noise));
            }
            let state = RobotState {
                root_pose: *f.root(),
                root_linvel: f.link_linvel[0],
                root_angvel: f.link_angvel[0],
                joint_pos: q,
                joint_vel: f.qd.clone(),
            };
            self.scene.set_robot_state(a, &state).map_err(backend)?;
            self.action[a].fill(0.0);
            self.last_action[a].fill(0.0);
        }
        self.read_scene(sh)?;
        for (ground, from_robot) in self.ground.iter_mut().zip(&mut self.from_robot) {
            ground.fill(Vector3::zeros());
            from_robot.fill(Vector3::zeros());
        }
        self.steps = 0;
        self.returns.fill(0.0);
        self.returns_unscaled.fill(0.0);
        self.term_sums.iter_mut().for_each(|s| s.fill(0.0));
        self.record = record.then(|| EpisodeRecord::new(&track.name, &track.category, sh.n_agents));
        self.record_frame(sh);
        // Advance the reference: the first observation shows the target of the first step.
        self.frame += 1;
        Ok(())
    }

    fn record_frame(&mut self, sh: &Shared) {
        let Some(mut rec) = self.record.take() else {
            return;
        };
        let th = sh.cfg.contact.threshold;
        for a in 0..sh.n_agents {
            let st = self.agent_step(sh, a, self.frame);
            rec.push(
                a,
                &sh.agents[a].sets.tracked,
                st.sim,
                st.reference,
                st.robot_force,
                st.ref_contact,
                th,
            );
        }
        self.record = Some(rec);
    }

    fn step(
        &mut self,
        sh: &Shared,
        inp: &StepInputs<'_>,
        actions: &[f32],
        vel_term: Option<usize>,
    ) -> std::result::Result<(), EnvError> {
        let t0 = std::time::Instant::now();
        let r = self.step_inner(sh, inp, actions, vel_term);
        self.timing.0 += t0.elapsed().as_secs_f64();
        r
    }

    fn step_inner(
        &mut self,
        sh: &Shared,
        inp: &StepInputs<'_>,
        actions: &[f32],
        vel_term: Option<usize>,
    ) -> std::result::Result<(), EnvError> {
        let row = sh.act_row;
        for a in 0..sh.n_agents {
            std::mem::swap(&mut self.last_action[a], &mut self.action[a]);
            self.set_action(a, &actions[a * row..(a + 1) * row]);
            self.apply_action(sh, a)?;
        }
        let tp = std::time::Instant::now();
        let healthy = self.scene.step().is_ok() && self.scene.health().is_healthy();
        self.timing.1 += tp.elapsed().as_secs_f64();
        let mut reasons = vec![None; sh.n_agents];
        if healthy {
            self.read_scene(sh)?;
            for (a, r) in reasons.iter_mut().enumerate() {
                *r = sh.terminations.check(&self.agent_step(sh, a, self.frame));
            }
        } else {
            reasons.fill(Some(TerminationReason::SimHealth));
        }
        for (t, r) in self.terminated.iter_mut().zip(&reasons) {
            *t = r.is_some();
        }
        self.compute_rewards(sh, &inp.scales, healthy, vel_term);
        self.steps += 1;
        let track_len = sh.tracks[self.clip].len();
        let any_term = self.terminated.iter().any(|t| *t);
        // A partner of a terminated agent is cut off (truncated, bootstrapped): it did not fail.
        self.truncated = any_term || self.steps >= sh.max_steps || self.frame + 1 >= track_len;
        self.done = any_term || self.truncated;
        if healthy {
            self.record_frame(sh);
        }
        if self.done {
            let next = (self.frame + 1).min(track_len - 1);
            if healthy {
                self.frame = next;
                self.observe(sh, true);
            } else {
                for group in ObsGroup::ALL {
                    self.final_obs.get_mut(group).fill(0.0);
                }
            }
            self.finish(reasons);
            self.reset_episode(sh, inp.probs, inp.record)?;
        } else {
            self.frame += 1;
        }
        self.observe(sh, false);
        Ok(())
    }

    fn compute_rewards(
        &mut self,
        sh: &Shared,
        scales: &[f64],
        healthy: bool,
        vel_term: Option<usize>,
    ) {
        let n = sh.n_agents;
        let mut values = std::mem::take(&mut self.term_values);
        {
            let agents: Vec<AgentStep<'_>> =
                (0..n).map(|a| self.agent_step(sh, a, self.frame)).collect();
            let ctx = StepContext {
                agents: &agents,
                dt: sh.dt,
            };
            for (term, v) in sh.terms.iter().zip(values.chunks_exact_mut(n)) {
                v.fill(0.0);
                if healthy || !term.term.needs_state() {
                    term.term.compute(&ctx, v);
                }
            }
        }
        if let Some(i) = vel_term.filter(|_| healthy) {
            // Summed over the agents first, then added: the order the two-agent sums had.
            self.vel_kernel.0 += values[i * n..(i + 1) * n].iter().sum::<f64>();
            self.vel_kernel.1 += n;
        }
        let dt_scale = if sh.cfg.rewards_scale_by_dt {
            sh.dt
        } else {
            1.0
        };
        self.rewards.fill(0.0);
        for (i, (v, sums)) in values
            .chunks_exact(n)
            .zip(self.term_sums.iter_mut())
            .enumerate()
        {
            let (scale, weight) = (scales[i], sh.terms[i].weight);
            for a in 0..n {
                let r = scale * v[a] * dt_scale;
                sums[a] += r;
                self.rewards[a] += r;
                self.returns_unscaled[a] += weight * v[a] * dt_scale;
            }
        }
        for (ret, r) in self.returns.iter_mut().zip(&self.rewards) {
            *ret += r;
        }
        self.term_values = values;
    }

    fn finish(&mut self, reasons: Vec<Option<TerminationReason>>) {
        let failed = reasons.iter().any(|r| r.is_some());
        let mut record = self.record.take();
        if let Some(r) = record.as_mut() {
            r.terminated = reasons.iter().map(|r| r.is_some()).collect();
            r.reasons.clone_from(&reasons);
        }
        self.finished = Some(Finished {
            returns: self.returns.clone(),
            length: self.steps,
            term_sums: self.term_sums.clone(),
            returns_unscaled: self.returns_unscaled.clone(),
            reasons,
            failure: failed.then_some((self.clip, self.frame)),
            record,
        });
    }

    /// Writes the observations of the current state and reference frame into `obs` (or
    /// `final_obs`).
    fn observe(&mut self, sh: &Shared, into_final: bool) {
        let mut bufs = std::mem::take(if into_final {
            &mut self.final_obs
        } else {
            &mut self.obs
        });
        let track = &sh.tracks[self.clip];
        let phase = self.frame as f64 / (track.len() - 1).max(1) as f64;
        for group in ObsGroup::ALL {
            bufs.get_mut(group).clear();
        }
        let mut noisy = Vec::new();
        let agents: Vec<AgentStep<'_>> = (0..sh.n_agents)
            .map(|a| self.agent_step(sh, a, self.frame))
            .collect();
        for (a, me) in agents.iter().enumerate() {
            let c = ObsContext {
                me: *me,
                agents: &agents,
                agent: a,
                phase,
                contact_threshold: sh.cfg.contact.threshold,
            };
            for group in ObsGroup::ALL {
                let buf = bufs.get_mut(group);
                let row_start = buf.len();
                for e in sh.agents[a].observations.get(group) {
                    let start = buf.len();
                    e.term.write(&c, buf);
                    debug_assert_eq!(buf.len() - start, e.dim, "term `{}`", e.name);
                    if group == ObsGroup::Policy && e.noise > 0.0 {
                        noisy.push((start, buf.len(), e.noise));
                    }
                }
                // A narrower robot's row is padded to the widest agent's (the state is not).
                if group != ObsGroup::State {
                    buf.resize(row_start + *sh.rows.get(group), 0.0);
                }
            }
        }
        for (start, end, noise) in noisy {
            for v in &mut bufs.policy[start..end] {
                *v += self.rng.random_range(-noise..=noise) as f32;
            }
        }
        if into_final {
            self.final_obs = bufs;
        } else {
            self.obs = bufs;
        }
    }
}
