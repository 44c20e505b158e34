//! Observation terms: a registry of named terms ([`ObservationTerm`]; the built-in ones are
//! [`ObsTerm`], other crates add theirs with [`register_observation_term`]), selected per
//! [`ObsGroup`] in YAML, each with optional uniform noise.
//!
//! ```yaml
//! observations:
//!   policy: [base_ang_vel, projected_gravity, {term: joint_vel, noise: 0.5}, partner_summary]
//!   critic: [base_lin_vel, body_pos_b]
//! ```
//! Frames: `_b` is the robot's own root (or anchor, where named) frame, `_h` the heading-only
//! (yaw) frame of the root; world vectors are rotated, positions are relative to the root.
//! Noise is `U(−noise, +noise)` per element, drawn from the env's seeded generator, applied to
//! the `policy` group only (the critic and the global state see clean values).

use std::sync::{Arc, LazyLock, PoisonError, RwLock};

use interplay_core::spaces::BoxSpace;
use nalgebra::{UnitQuaternion, Vector3};
use serde::{Deserialize, Serialize};

use crate::bodies::BodySets;
use crate::context::AgentStep;
use crate::error::{EnvsError, Result};
use crate::math::{heading_inv, projected_gravity, rot6d};

/// The built-in observation terms (each registered under its snake-case name).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ObsTerm {
    /// Agent identity (the agent's index: 0, 1, ...); for critics.
    AgentId,
    /// Root angular velocity in the root frame (3).
    BaseAngVel,
    /// Root linear velocity in the root frame (3; privileged).
    BaseLinVel,
    /// Link orientations relative to the anchor link, 6-D (6 × links; privileged).
    BodyOriB,
    /// Link positions in the anchor frame (3 × links; privileged).
    BodyPosB,
    /// Tracked keypoints relative to the root, heading frame (3 × tracked; HOVER robot state).
    BodyPosH,
    /// Contact force magnitude per link (ground + other robots) × 0.01 /N (links; privileged).
    ContactForceMag,
    /// Measured contact per link: 1 if ground + other robots' force > threshold (links).
    ContactState,
    /// Joint positions relative to the default pose (joints).
    JointPosRel,
    /// Joint velocities (joints).
    JointVel,
    /// The action applied on the last step (joints).
    LastAction,
    /// The partner's interaction keypoints relative to my root, and their velocities, in my
    /// heading frame (6 × interaction keypoints per partner): the paper's s_other. With more
    /// than two agents, one such block per other agent, in agent order.
    PartnerSummary,
    /// Projected gravity in the root frame (3).
    ProjectedGravity,
    /// Reference anchor orientation in the robot anchor frame, 6-D (6; BeyondMimic).
    RefAnchorOriB,
    /// Reference anchor position in the robot anchor frame (3; BeyondMimic).
    RefAnchorPosB,
    /// Reference minus simulated tracked keypoints, heading frame (3 × tracked; HOVER).
    RefBodyPosH,
    /// Reference tracked keypoints relative to the reference root, reference heading frame
    /// (3 × tracked; HOVER).
    RefBodyRelH,
    /// Reference minus simulated keypoint velocities, heading frame (3 × tracked; HOVER).
    RefBodyVelH,
    /// Partner's reference contact mask (links per partner; one mask per other agent, in
    /// agent order).
    RefContactPartner,
    /// Own reference contact mask (links).
    RefContactSelf,
    /// Reference joint positions (joints; BeyondMimic).
    RefJointPos,
    /// Reference joint velocities (joints; BeyondMimic).
    RefJointVel,
    /// Clip phase in [0, 1] (1).
    RefPhase,
}

/// An observation term: a named block of numbers computed from one agent's view of a step.
///
/// The built-in terms are [`ObsTerm`]; another crate adds its own by implementing this trait
/// and calling [`register_observation_term`] before the env is built (see
/// `docs/extending.md`).
pub trait ObservationTerm: Send + Sync + std::fmt::Debug {
    /// Flat dimension for agent `agent` of a scene whose robots have the body sets `sets`
    /// (one entry per agent, `sets[agent]` its own; a term that reads only its own agent
    /// reads only that entry).
    fn dim(&self, agent: usize, sets: &[BodySets]) -> usize;
    /// Appends exactly [`ObservationTerm::dim`] values for `c` to `out`.
    fn write(&self, c: &ObsContext<'_>, out: &mut Vec<f32>);
    /// `(low, high)` that every value of the term lies in, before noise; `None` (the default):
    /// unbounded. The env's observation spaces report them, and a learner may scale such
    /// features by their bounds instead of by running statistics (`learner.ppo.bounded_obs`).
    fn bounds(&self) -> Option<(f32, f32)> {
        None
    }
}

/// One registered observation term.
#[derive(Clone, Debug)]
pub struct ObsRegistration {
    /// The name a YAML group list uses.
    pub name: &'static str,
    /// The term.
    pub term: Arc<dyn ObservationTerm>,
}

/// The built-in terms, sorted by name.
const BUILTIN_TERMS: [(&str, ObsTerm); 23] = [
    ("agent_id", ObsTerm::AgentId),
    ("base_ang_vel", ObsTerm::BaseAngVel),
    ("base_lin_vel", ObsTerm::BaseLinVel),
    ("body_ori_b", ObsTerm::BodyOriB),
    ("body_pos_b", ObsTerm::BodyPosB),
    ("body_pos_h", ObsTerm::BodyPosH),
    ("contact_force_mag", ObsTerm::ContactForceMag),
    ("contact_state", ObsTerm::ContactState),
    ("joint_pos_rel", ObsTerm::JointPosRel),
    ("joint_vel", ObsTerm::JointVel),
    ("last_action", ObsTerm::LastAction),
    ("partner_summary", ObsTerm::PartnerSummary),
    ("projected_gravity", ObsTerm::ProjectedGravity),
    ("ref_anchor_ori_b", ObsTerm::RefAnchorOriB),
    ("ref_anchor_pos_b", ObsTerm::RefAnchorPosB),
    ("ref_body_pos_h", ObsTerm::RefBodyPosH),
    ("ref_body_rel_h", ObsTerm::RefBodyRelH),
    ("ref_body_vel_h", ObsTerm::RefBodyVelH),
    ("ref_contact_partner", ObsTerm::RefContactPartner),
    ("ref_contact_self", ObsTerm::RefContactSelf),
    ("ref_joint_pos", ObsTerm::RefJointPos),
    ("ref_joint_vel", ObsTerm::RefJointVel),
    ("ref_phase", ObsTerm::RefPhase),
];

static OBS_REGISTRY: LazyLock<RwLock<Vec<ObsRegistration>>> = LazyLock::new(|| {
    RwLock::new(
        BUILTIN_TERMS
            .iter()
            .map(|&(name, term)| ObsRegistration {
                name,
                term: Arc::new(term),
            })
            .collect(),
    )
});

/// Makes `term` selectable as `name` in the observation groups (replacing a term of the same
/// name, built-in ones included).
pub fn register_observation_term(name: &'static str, term: impl ObservationTerm + 'static) {
    let mut reg = OBS_REGISTRY.write().unwrap_or_else(PoisonError::into_inner);
    reg.retain(|r| r.name != name);
    let at = reg.partition_point(|r| r.name < name);
    reg.insert(
        at,
        ObsRegistration {
            name,
            term: Arc::new(term),
        },
    );
}

/// Every registered observation term, sorted by name.
pub fn observation_terms() -> Vec<ObsRegistration> {
    OBS_REGISTRY
        .read()
        .unwrap_or_else(PoisonError::into_inner)
        .clone()
}

/// The observation groups: what the actor sees, what a local critic sees, and the global
/// state a centralized critic sees (every agent's `state` terms, concatenated).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ObsGroup {
    /// The actor's input (`observations.policy`; the only group that gets noise).
    Policy,
    /// A local critic's input (`observations.critic`).
    Critic,
    /// One agent's part of the global state (`observations.state`; default: the critic's).
    State,
}

impl ObsGroup {
    /// Every group, in the order the env writes them.
    pub const ALL: [ObsGroup; 3] = [ObsGroup::Policy, ObsGroup::Critic, ObsGroup::State];

    /// The YAML key under `observations`.
    pub fn name(self) -> &'static str {
        match self {
            ObsGroup::Policy => "policy",
            ObsGroup::Critic => "critic",
            ObsGroup::State => "state",
        }
    }
}

/// One value per observation group.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PerGroup<T> {
    /// The actor's.
    pub policy: T,
    /// A local critic's.
    pub critic: T,
    /// The global state's.
    pub state: T,
}

impl<T> PerGroup<T> {
    /// The group's value.
    pub fn get(&self, group: ObsGroup) -> &T {
        match group {
            ObsGroup::Policy => &self.policy,
            ObsGroup::Critic => &self.critic,
            ObsGroup::State => &self.state,
        }
    }

    /// The group's value, mutably.
    pub fn get_mut(&mut self, group: ObsGroup) -> &mut T {
        match group {
            ObsGroup::Policy => &mut self.policy,
            ObsGroup::Critic => &mut self.critic,
            ObsGroup::State => &mut self.state,
        }
    }

    /// Applies a fallible `f` to every group's value (the first error, in group order).
    pub fn try_map<U, E>(
        &self,
        mut f: impl FnMut(ObsGroup, &T) -> std::result::Result<U, E>,
    ) -> std::result::Result<PerGroup<U>, E> {
        Ok(PerGroup {
            policy: f(ObsGroup::Policy, &self.policy)?,
            critic: f(ObsGroup::Critic, &self.critic)?,
            state: f(ObsGroup::State, &self.state)?,
        })
    }

    /// Applies `f` to every group's value.
    pub fn map<U>(&self, mut f: impl FnMut(ObsGroup, &T) -> U) -> PerGroup<U> {
        PerGroup {
            policy: f(ObsGroup::Policy, &self.policy),
            critic: f(ObsGroup::Critic, &self.critic),
            state: f(ObsGroup::State, &self.state),
        }
    }
}

/// A term as written in YAML: a bare name or `{term, noise}`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum ObsTermSpec {
    /// A term without noise.
    Name(String),
    /// A term with uniform noise `±noise`.
    WithNoise {
        /// Term name.
        term: String,
        /// Noise half-width (the term's units).
        noise: f64,
    },
}

impl ObsTermSpec {
    fn parts(&self) -> (&str, f64) {
        match self {
            ObsTermSpec::Name(n) => (n, 0.0),
            ObsTermSpec::WithNoise { term, noise } => (term, *noise),
        }
    }
}

/// The `(term, dim)` list of every observation group, per agent.
pub type ObsLayout = PerGroup<Vec<(&'static str, usize)>>;

/// A resolved term with its noise and dimension.
#[derive(Clone, Debug)]
pub struct ObsEntry {
    /// Name.
    pub name: &'static str,
    /// Term.
    pub term: Arc<dyn ObservationTerm>,
    /// Noise half-width.
    pub noise: f64,
    /// Flat dimension.
    pub dim: usize,
}

impl ObsEntry {
    /// The term's bounds widened by its noise (`±∞` for an unbounded term), one per value.
    fn bounds(&self) -> (f32, f32) {
        match self.term.bounds() {
            Some((lo, hi)) => (lo - self.noise as f32, hi + self.noise as f32),
            None => (f32::NEG_INFINITY, f32::INFINITY),
        }
    }
}

/// The observation space of a group's entries: each term's bounds on each of its values.
pub fn group_space(entries: &[ObsEntry]) -> BoxSpace {
    let per_value = || {
        entries
            .iter()
            .flat_map(|e| std::iter::repeat_n(e.bounds(), e.dim))
    };
    let low: Vec<f32> = per_value().map(|b| b.0).collect();
    let high: Vec<f32> = per_value().map(|b| b.1).collect();
    let dim = low.len();
    // `resolve_group` checked every term's low <= high; noise is finite and >= 0.
    BoxSpace::new(low, high, vec![dim]).expect("bounds checked in resolve_group")
}

/// Checks a group's term list against the registry without a robot (`key` is e.g.
/// `observations.policy`): every name registered, every noise finite and ≥ 0.
pub fn check_group(key: &str, specs: &[ObsTermSpec]) -> Result<()> {
    registered(key, specs).map(|_| ())
}

/// Resolves a group's term list for agent `agent` of a scene whose robots have the body sets
/// `sets` (one entry per agent).
pub fn resolve_group(
    key: &str,
    specs: &[ObsTermSpec],
    agent: usize,
    sets: &[BodySets],
) -> Result<Vec<ObsEntry>> {
    registered(key, specs)?
        .into_iter()
        .enumerate()
        .map(|(i, (ObsRegistration { name, term }, noise))| {
            // `partial_cmp` is None for a NaN bound: an error too.
            if let Some((lo, hi)) = term.bounds()
                && lo.partial_cmp(&hi).is_none_or(|o| o.is_gt())
            {
                return Err(EnvsError::config(
                    format!("{key}[{i}]"),
                    format!("term `{name}` reports bounds ({lo}, {hi}): low must be <= high"),
                ));
            }
            Ok(ObsEntry {
                name,
                dim: term.dim(agent, sets),
                term,
                noise,
            })
        })
        .collect()
}

fn registered(key: &str, specs: &[ObsTermSpec]) -> Result<Vec<(ObsRegistration, f64)>> {
    let registry = observation_terms();
    specs
        .iter()
        .enumerate()
        .map(|(i, s)| {
            let (name, noise) = s.parts();
            let idx = registry
                .binary_search_by(|r| r.name.cmp(name))
                .map_err(|_| {
                    let known: Vec<&str> = registry.iter().map(|r| r.name).collect();
                    EnvsError::config(
                        format!("{key}[{i}]"),
                        format!(
                            "unknown observation term `{name}`; known: {}",
                            known.join(", ")
                        ),
                    )
                })?;
            if !(noise.is_finite() && noise >= 0.0) {
                return Err(EnvsError::config(
                    format!("{key}[{i}].noise"),
                    "must be finite and >= 0",
                ));
            }
            Ok((registry[idx].clone(), noise))
        })
        .collect()
}

/// Everything an observation term reads for one agent.
#[derive(Clone, Copy, Debug)]
pub struct ObsContext<'a> {
    /// This agent (`agents[agent]`).
    pub me: AgentStep<'a>,
    /// Every agent of the scene, in agent order (this one included).
    pub agents: &'a [AgentStep<'a>],
    /// Agent index.
    pub agent: usize,
    /// Clip phase in [0, 1].
    pub phase: f64,
    /// Measured-contact threshold (N).
    pub contact_threshold: f64,
}

impl ObsContext<'_> {
    /// The other agents, in agent order (for two agents: the partner).
    pub fn partners(&self) -> impl Iterator<Item = &AgentStep<'_>> + '_ {
        let me = self.agent;
        self.agents
            .iter()
            .enumerate()
            .filter(move |(a, _)| *a != me)
            .map(|(_, s)| s)
    }
}

impl ObservationTerm for ObsTerm {
    fn dim(&self, agent: usize, sets: &[BodySets]) -> usize {
        use ObsTerm::*;
        let s = &sets[agent];
        let partners = || sets.iter().enumerate().filter(move |(a, _)| *a != agent);
        match self {
            AgentId | RefPhase => 1,
            BaseAngVel | BaseLinVel | ProjectedGravity | RefAnchorPosB => 3,
            RefAnchorOriB => 6,
            BodyOriB => 6 * s.n_links,
            BodyPosB => 3 * s.n_links,
            BodyPosH | RefBodyPosH | RefBodyRelH | RefBodyVelH => 3 * s.tracked.len(),
            ContactForceMag | ContactState | RefContactSelf => s.n_links,
            RefContactPartner => partners().map(|(_, p)| p.n_links).sum(),
            JointPosRel | JointVel | LastAction | RefJointPos | RefJointVel => s.n_joints,
            PartnerSummary => partners().map(|(_, p)| 6 * p.interaction.len()).sum(),
        }
    }

    fn bounds(&self) -> Option<(f32, f32)> {
        use ObsTerm::*;
        match self {
            // 0/1 masks: running statistics would blow a rarely set link up to the clip.
            ContactState | RefContactSelf | RefContactPartner => Some((0.0, 1.0)),
            _ => None,
        }
    }

    fn write(&self, c: &ObsContext<'_>, out: &mut Vec<f32>) {
        use ObsTerm::*;
        let (me, sim, r, sets) = (&c.me, c.me.sim, c.me.reference, c.me.sets);
        let root = sim.root();
        let hinv = heading_inv(&root.rotation);
        let anchor = &sim.link_pose[sets.anchor];
        let push3 = |out: &mut Vec<f32>, v: Vector3<f64>| out.extend(v.iter().map(|x| *x as f32));
        let push6 = |out: &mut Vec<f32>, q: &UnitQuaternion<f64>| {
            out.extend(rot6d(q).iter().map(|x| *x as f32))
        };
        let scalars = |out: &mut Vec<f32>, it: &mut dyn Iterator<Item = f64>| {
            out.extend(it.map(|x| x as f32))
        };
        let mask =
            |out: &mut Vec<f32>, m: &[bool]| out.extend(m.iter().map(|&b| f32::from(u8::from(b))));
        match self {
            AgentId => out.push(c.agent as f32),
            RefPhase => out.push(c.phase as f32),
            BaseAngVel => push3(
                out,
                root.rotation.inverse_transform_vector(&sim.link_angvel[0]),
            ),
            BaseLinVel => push3(
                out,
                root.rotation.inverse_transform_vector(&sim.link_linvel[0]),
            ),
            ProjectedGravity => push3(out, projected_gravity(&root.rotation)),
            RefAnchorPosB => {
                let ra = &r.link_pose[sets.anchor];
                push3(
                    out,
                    anchor.rotation.inverse_transform_vector(
                        &(ra.translation.vector - anchor.translation.vector),
                    ),
                )
            }
            RefAnchorOriB => push6(
                out,
                &(anchor.rotation.inverse() * r.link_pose[sets.anchor].rotation),
            ),
            BodyOriB => sim
                .link_pose
                .iter()
                .for_each(|p| push6(out, &(anchor.rotation.inverse() * p.rotation))),
            BodyPosB => sim.link_pose.iter().for_each(|p| {
                push3(
                    out,
                    anchor
                        .inverse_transform_point(&p.translation.vector.into())
                        .coords,
                )
            }),
            BodyPosH => sets
                .tracked
                .iter()
                .for_each(|&k| push3(out, hinv * (sim.keypoints[k] - root.translation.vector))),
            RefBodyPosH => sets
                .tracked
                .iter()
                .for_each(|&k| push3(out, hinv * (r.keypoints[k] - sim.keypoints[k]))),
            RefBodyVelH => sets
                .tracked
                .iter()
                .for_each(|&k| push3(out, hinv * (r.keypoint_vel[k] - sim.keypoint_vel[k]))),
            RefBodyRelH => {
                let rh = heading_inv(&r.root().rotation);
                sets.tracked
                    .iter()
                    .for_each(|&k| push3(out, rh * (r.keypoints[k] - r.root().translation.vector)))
            }
            ContactForceMag => scalars(
                out,
                &mut (0..sets.n_links)
                    .map(|l| 0.01 * (me.ground_force[l] + me.robot_force[l]).norm()),
            ),
            ContactState => scalars(
                out,
                &mut (0..sets.n_links).map(|l| {
                    f64::from(u8::from(
                        (me.ground_force[l] + me.robot_force[l]).norm() > c.contact_threshold,
                    ))
                }),
            ),
            RefContactSelf => mask(out, me.ref_contact),
            RefContactPartner => c.partners().for_each(|p| mask(out, p.ref_contact)),
            JointPosRel => {
                let default_q = &me.limits.default_q;
                scalars(out, &mut sim.q.iter().zip(default_q).map(|(q, d)| q - d))
            }
            JointVel => scalars(out, &mut sim.qd.iter().copied()),
            LastAction => scalars(out, &mut me.action.iter().copied()),
            RefJointPos => scalars(out, &mut r.q.iter().copied()),
            RefJointVel => scalars(out, &mut r.qd.iter().copied()),
            // Why one block per partner, in agent order: a fixed layout a network can read; for
            // two agents it is the paper's s_other.
            // The partner's own interaction keypoints: the robots may differ.
            PartnerSummary => c.partners().for_each(|partner| {
                let p = partner.sim;
                for &k in &partner.sets.interaction {
                    push3(out, hinv * (p.keypoints[k] - root.translation.vector));
                }
                for &k in &partner.sets.interaction {
                    push3(out, hinv * p.keypoint_vel[k]);
                }
            }),
        }
    }
}
