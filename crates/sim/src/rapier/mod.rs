//! The rapier3d backend.
//!
//! Each robot is one reduced-coordinate multibody with a free (floating) root joint. PD
//! actuation is integrated implicitly through rapier's per-DoF joint springs and dampers (no
//! motor constraints), so the constraint solver only handles contacts and joint limits; see
//! [`crate::actuation`]. Sleeping is disabled on every body.

pub(crate) mod build;
pub(crate) mod convert;
mod drive;
mod hooks;
mod sense;
mod state;

use std::sync::Arc;

use rapier3d::prelude::*;

use crate::actuation::{Actuation, PdCommand};
use crate::backend::{Backend, RobotSpawn, SceneSpec};
use crate::config::SimConfig;
use crate::contacts::ContactReport;
use crate::error::{SimError, check_vector};
use crate::health::Health;
use crate::spec::ArticulationSpec;
use crate::state::{LinkState, RobotState};

pub use hooks::ExcludeHooks;

/// What a collider belongs to, stored in its `user_data`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum ColliderTag {
    /// The ground.
    Ground,
    /// Link `link` of robot `robot`.
    Link {
        /// Robot index.
        robot: usize,
        /// Link index.
        link: usize,
    },
}

impl ColliderTag {
    pub(crate) fn encode(self) -> u128 {
        match self {
            ColliderTag::Ground => 0,
            ColliderTag::Link { robot, link } => ((robot as u128 + 1) << 32) | link as u128,
        }
    }

    pub(crate) fn decode(data: u128) -> ColliderTag {
        match data >> 32 {
            0 => ColliderTag::Ground,
            r => ColliderTag::Link {
                robot: (r - 1) as usize,
                link: (data & 0xffff_ffff) as usize,
            },
        }
    }
}

/// Bookkeeping of one robot inside the rapier world.
#[derive(Clone, Debug)]
pub(crate) struct RobotSlot {
    pub(crate) model: Arc<ArticulationSpec>,
    pub(crate) act: Arc<Actuation>,
    /// Rigid body of each link (model link order).
    pub(crate) bodies: Vec<RigidBodyHandle>,
    pub(crate) multibody: MultibodyIndex,
    /// Multibody link id of each model link.
    pub(crate) link_ids: Vec<usize>,
    /// Multibody link id of each joint's child.
    pub(crate) joint_links: Vec<usize>,
    /// Generalized-velocity index of each joint.
    pub(crate) joint_dofs: Vec<usize>,
    /// Link index of each foot.
    pub(crate) feet: Vec<usize>,
    /// Current PD targets.
    pub(crate) targets: Vec<f64>,
    /// Drive chosen for each joint in the current physics step.
    pub(crate) commands: Vec<PdCommand>,
    /// Joint positions at the start of the current physics step.
    pub(crate) q0: Vec<f64>,
    /// Mean applied torques over the last step.
    pub(crate) torques: Vec<f64>,
    /// Whether explicit torques were applied in the last physics step.
    pub(crate) explicit_torques: bool,
    /// Whether the root is pinned.
    pub(crate) fixed_base: bool,
    /// Whether joint position limits are enforced (toggled per joint near the limits).
    pub(crate) joint_limits: bool,
    /// Pose of the root's rapier body frame in the root link frame.
    pub(crate) root_offset: nalgebra::Isometry3<f64>,
}

impl RobotSlot {
    fn new(
        world: &mut PhysicsWorld,
        spawn: &RobotSpawn,
        bodies: Vec<RigidBodyHandle>,
    ) -> Result<Self, SimError> {
        let model = spawn.model.clone();
        let link_of = |h: RigidBodyHandle| world.multibody_joints.rigid_body_link(h).copied();
        let root = link_of(bodies[0]).ok_or_else(|| {
            SimError::invalid(
                &model.name,
                "links",
                "the robot has no joint (not a multibody)",
            )
        })?;
        let mut link_ids = Vec::with_capacity(bodies.len());
        for &b in &bodies {
            let id = link_of(b).filter(|l| l.multibody == root.multibody);
            let id = id.ok_or_else(|| SimError::invalid(&model.name, "links", "disconnected"))?;
            link_ids.push(id.id);
        }
        let PhysicsWorld {
            bodies: rbs,
            multibody_joints,
            ..
        } = world;
        let mb = multibody_joints
            .get_multibody_mut(root.multibody)
            .ok_or_else(|| SimError::invalid(&model.name, "links", "multibody missing"))?;
        // Settles the root type (free or fixed) so that the DoF indices below are final.
        mb.forward_kinematics(rbs, true);
        let joint_links: Vec<usize> = model.joints.iter().map(|j| link_ids[j.child]).collect();
        let mut joint_dofs = Vec::with_capacity(joint_links.len());
        for &l in &joint_links {
            let link = mb
                .link(l)
                .ok_or_else(|| SimError::invalid(&model.name, "joints", "?"))?;
            joint_dofs.push(link.assembly_id());
        }
        mb.damping_mut().fill(0.0);
        for (j, &dof) in joint_dofs.iter().enumerate() {
            mb.armature_mut()[dof] = spawn.actuation.armature[j] as f32;
        }
        let feet = spawn
            .feet
            .iter()
            .map(|name| {
                model.link_index(name).ok_or_else(|| {
                    SimError::invalid(&model.name, "feet", format!("unknown link `{name}`"))
                })
            })
            .collect::<Result<Vec<_>, _>>()?;
        let n = model.joints.len();
        Ok(RobotSlot {
            act: spawn.actuation.clone(),
            bodies,
            multibody: root.multibody,
            link_ids,
            joint_links,
            joint_dofs,
            feet,
            targets: spawn.actuation.default_pos.clone(),
            commands: vec![PdCommand::Saturated(0.0); n],
            q0: vec![0.0; n],
            torques: vec![0.0; n],
            explicit_torques: false,
            fixed_base: false,
            joint_limits: false,
            root_offset: build::root_offset(&model),
            model,
        })
    }
}

/// A complete copy of a [`RapierScene`]'s state.
#[derive(Clone)]
pub struct RapierSnapshot {
    islands: IslandManager,
    broad_phase: BroadPhaseBvh,
    narrow_phase: NarrowPhase,
    bodies: RigidBodySet,
    colliders: ColliderSet,
    impulse_joints: ImpulseJointSet,
    multibody_joints: MultibodyJointSet,
    soft_bodies: SoftBodySet,
    ccd_solver: CCDSolver,
    robots: Vec<RobotSlot>,
    contacts: ContactReport,
    health: Health,
    steps: u64,
}

/// A scene of robots on a ground plane, simulated by rapier3d.
pub struct RapierScene {
    config: SimConfig,
    world: PhysicsWorld,
    hooks: ExcludeHooks,
    robots: Vec<RobotSlot>,
    contacts: ContactReport,
    health: Health,
    steps: u64,
    initial: Option<Box<RapierSnapshot>>,
    accum: sense::Accumulator,
}

impl RapierScene {
    fn slot(&self, robot: usize) -> Result<&RobotSlot, SimError> {
        self.robots.get(robot).ok_or(SimError::NoSuchRobot {
            index: robot,
            count: self.robots.len(),
        })
    }

    fn slot_mut(&mut self, robot: usize) -> Result<&mut RobotSlot, SimError> {
        let count = self.robots.len();
        self.robots.get_mut(robot).ok_or(SimError::NoSuchRobot {
            index: robot,
            count,
        })
    }

    /// Physics steps since the last reset.
    pub fn physics_steps(&self) -> u64 {
        self.steps
    }

    /// rapier's joint-space mass matrix of robot `robot` (from the multibody's body Jacobians,
    /// without armature) in the articulated backend's coordinates (see
    /// `ArticulatedScene::mass_matrix`), for equivalence tests.
    pub fn mass_matrix(&self, robot: usize) -> Result<nalgebra::DMatrix<f64>, SimError> {
        state::mass_matrix(&self.world, self.slot(robot)?)
    }

    /// The underlying rapier world (read-only), for diagnostics.
    pub fn world(&self) -> &PhysicsWorld {
        &self.world
    }

    /// Advances `n` physics steps, accumulating contacts and torques over all of them.
    fn advance(&mut self, n: usize) -> Result<(), SimError> {
        if !self.health.is_healthy() {
            return Err(SimError::Unhealthy(self.health.to_string()));
        }
        self.accum.begin(&self.robots);
        for _ in 0..n {
            for slot in &mut self.robots {
                drive::apply_pd(&mut self.world, slot);
            }
            self.world.step_with_events(&self.hooks, &());
            self.steps += 1;
            let h = self.config.dt / self.config.solver.substeps as f64;
            for (r, slot) in self.robots.iter().enumerate() {
                let torques = drive::applied_torques(&self.world, slot, h);
                self.accum.add_torques(r, &torques);
            }
            let depth = self
                .accum
                .add_contacts(&self.world, &self.robots, self.config.dt);
            self.health = sense::check_health(&self.world, &self.robots, &self.config, depth)
                .map_or(Health::Healthy, |issue| Health::Unhealthy {
                    issue,
                    step: self.steps,
                });
            if !self.health.is_healthy() {
                break;
            }
        }
        self.accum.finish(&mut self.robots, &mut self.contacts);
        if self.health.is_healthy() {
            Ok(())
        } else {
            Err(SimError::Unhealthy(self.health.to_string()))
        }
    }

    fn snapshot_inner(&self) -> RapierSnapshot {
        let w = &self.world;
        RapierSnapshot {
            islands: w.islands.clone(),
            broad_phase: w.broad_phase.clone(),
            narrow_phase: w.narrow_phase.clone(),
            bodies: w.bodies.clone(),
            colliders: w.colliders.clone(),
            impulse_joints: w.impulse_joints.clone(),
            multibody_joints: w.multibody_joints.clone(),
            soft_bodies: w.soft_bodies.clone(),
            ccd_solver: w.ccd_solver.clone(),
            robots: self.robots.clone(),
            contacts: self.contacts.clone(),
            health: self.health.clone(),
            steps: self.steps,
        }
    }

    fn restore_inner(&mut self, s: &RapierSnapshot) {
        let w = &mut self.world;
        w.islands = s.islands.clone();
        w.broad_phase = s.broad_phase.clone();
        w.narrow_phase = s.narrow_phase.clone();
        w.bodies = s.bodies.clone();
        w.colliders = s.colliders.clone();
        w.impulse_joints = s.impulse_joints.clone();
        w.multibody_joints = s.multibody_joints.clone();
        w.soft_bodies = s.soft_bodies.clone();
        w.ccd_solver = s.ccd_solver.clone();
        // The pipeline holds only workspaces, but it memoizes selections against the joint
        // set it last saw: a fresh one guarantees nothing stale survives the swap.
        w.physics_pipeline = PhysicsPipeline::new();
        self.robots = s.robots.clone();
        self.contacts = s.contacts.clone();
        self.health = s.health.clone();
        self.steps = s.steps;
        // A snapshot's colliders carry the groups of its time; the switch is a setting.
        self.apply_robot_groups();
    }

    /// Gives every link collider its robot's groups under the current config. Only the
    /// colliders whose groups differ are touched: rapier counts every mutable access as a
    /// modification, and a modified collider changes the next step's narrow phase.
    fn apply_robot_groups(&mut self) {
        let stale: Vec<(ColliderHandle, InteractionGroups)> = (self.world.colliders.iter())
            .filter_map(|(h, c)| match ColliderTag::decode(c.user_data) {
                ColliderTag::Link { robot, .. } => {
                    let groups = build::robot_groups(robot, &self.config);
                    (c.collision_groups() != groups).then_some((h, groups))
                }
                ColliderTag::Ground => None,
            })
            .collect();
        for (h, groups) in stale {
            if let Some(c) = self.world.colliders.get_mut(h) {
                c.set_collision_groups(groups);
            }
        }
    }
}

impl Backend for RapierScene {
    type Snapshot = RapierSnapshot;

    fn new(spec: &SceneSpec) -> Result<Self, SimError> {
        spec.config.validate()?;
        if spec.robots.len() > build::MAX_ROBOTS {
            let msg = format!("at most {} robots per scene", build::MAX_ROBOTS);
            return Err(SimError::param("robots", msg));
        }
        let mut world = build::new_world(&spec.config);
        build::add_ground(&mut world, &spec.config);
        let mut robots = Vec::with_capacity(spec.robots.len());
        for (r, spawn) in spec.robots.iter().enumerate() {
            spawn.model.validate()?;
            spawn.actuation.validate(&spawn.model)?;
            robots.push(build::add_robot(&mut world, r, spawn, &spec.config)?);
            robots[r].fixed_base = spawn.fixed_base;
            robots[r].joint_limits = spec.config.joint_limits;
        }
        let hooks = ExcludeHooks::new(spec.robots.iter().map(|s| s.model.as_ref()));
        let mut scene = RapierScene {
            contacts: sense::empty_report(&robots),
            accum: sense::Accumulator::default(),
            config: spec.config.clone(),
            world,
            hooks,
            robots,
            health: Health::Healthy,
            steps: 0,
            initial: None,
        };
        for (r, spawn) in spec.robots.iter().enumerate() {
            scene.set_robot_state(r, &spawn.initial)?;
        }
        scene.initial = Some(Box::new(scene.snapshot_inner()));
        Ok(scene)
    }

    fn config(&self) -> &SimConfig {
        &self.config
    }

    fn set_robot_collision(&mut self, on: bool) {
        self.config.robot_collision = on;
        self.apply_robot_groups();
    }

    fn num_robots(&self) -> usize {
        self.robots.len()
    }

    fn model(&self, robot: usize) -> Result<&ArticulationSpec, SimError> {
        Ok(self.slot(robot)?.model.as_ref())
    }

    fn set_action(&mut self, robot: usize, action: &[f64]) -> Result<(), SimError> {
        let slot = self.slot_mut(robot)?;
        let act = slot.act.clone();
        act.targets_from_action(action, &mut slot.targets)
    }

    fn set_targets(&mut self, robot: usize, targets: &[f64]) -> Result<(), SimError> {
        let slot = self.slot_mut(robot)?;
        check_vector("PD targets", targets, slot.targets.len())?;
        slot.targets.copy_from_slice(targets);
        Ok(())
    }

    fn targets(&self, robot: usize) -> Result<&[f64], SimError> {
        Ok(&self.slot(robot)?.targets)
    }

    fn step(&mut self) -> Result<(), SimError> {
        self.advance(self.config.decimation)
    }

    fn physics_step(&mut self) -> Result<(), SimError> {
        self.advance(1)
    }

    fn time(&self) -> f64 {
        self.steps as f64 * self.config.dt
    }

    fn robot_state(&self, robot: usize) -> Result<RobotState, SimError> {
        state::robot_state(&self.world, self.slot(robot)?)
    }

    fn set_robot_state(&mut self, robot: usize, s: &RobotState) -> Result<(), SimError> {
        let slot = self.slot(robot)?.clone();
        state::set_robot_state(&mut self.world, &slot, s)
    }

    fn link_states(&self, robot: usize) -> Result<Vec<LinkState>, SimError> {
        state::link_states(&self.world, self.slot(robot)?)
    }

    fn applied_torques(&self, robot: usize) -> Result<&[f64], SimError> {
        Ok(&self.slot(robot)?.torques)
    }

    fn contacts(&self) -> &ContactReport {
        &self.contacts
    }

    fn health(&self) -> &Health {
        &self.health
    }

    fn snapshot(&self) -> RapierSnapshot {
        self.snapshot_inner()
    }

    fn restore(&mut self, snapshot: &RapierSnapshot) -> Result<(), SimError> {
        let same_shape = snapshot.robots.len() == self.robots.len()
            && snapshot
                .robots
                .iter()
                .zip(&self.robots)
                .all(|(a, b)| Arc::ptr_eq(&a.model, &b.model) || a.model == b.model);
        if !same_shape {
            return Err(SimError::SnapshotMismatch("different robots".into()));
        }
        self.restore_inner(snapshot);
        Ok(())
    }

    fn reset(&mut self) {
        if let Some(initial) = self.initial.take() {
            self.restore_inner(&initial);
            self.initial = Some(initial);
        }
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn collider_tags_round_trip() {
        for tag in [
            ColliderTag::Ground,
            ColliderTag::Link { robot: 0, link: 0 },
            ColliderTag::Link {
                robot: 30,
                link: 19,
            },
        ] {
            assert_eq!(ColliderTag::decode(tag.encode()), tag);
        }
    }
}
