//! The articulated backend: our own tree-sparse rigid-body dynamics with parry's (rapier's)
//! contact generation.
//!
//! Per physics step and robot: forward kinematics once (world-frame spatial algebra,
//! [`spatial`]); the mass matrix by CRBA with armature, joint damping and the implicit PD
//! spring/damper folded into its diagonal (M + h (kd + damping) + h² kp), factorized by a
//! no-fill L^T D L over the DoF parent array; bias forces by RNEA; the unconstrained velocity.
//! Then the link shapes are moved to their FK poses and parry's contact generation gives
//! the contact points; contacts (with friction) and joint limits are solved together in joint
//! space by projected Gauss–Seidel ([`solver`]) and the state is integrated semi-implicitly.
//!
//! The PD semantics (implicit vs saturated drive, effort clamp, reported torques) are those of
//! [`crate::actuation`], shared with the rapier backend; contact sensing, health checks and
//! snapshots present the same interface.
//!
//! Differences from the rapier backend: no implicit Coriolis terms in M̃ (like MuJoCo's
//! `implicitfast`); `solver.substeps` is ignored (one solve per physics step); restitution is
//! not modelled; the contact point is the midpoint of the two surface points.

mod collide;
mod dynamics;
mod robot;
mod solver;
mod spatial;
mod tree;

use std::sync::Arc;

use nalgebra::{DMatrix, DVector, Vector3};

use crate::actuation::implicit_torque;
use crate::backend::{Backend, SceneSpec};
use crate::config::SimConfig;
use crate::contacts::{Accumulator, ContactReport};
use crate::error::{SimError, check_vector};
use crate::health::{Health, HealthIssue};
use crate::rapier::ColliderTag;
use crate::spec::ArticulationSpec;
use crate::state::{LinkState, RobotState};
use collide::{CollisionWorld, ContactPoint};
use robot::Robot;
use solver::{Body, LimitRow, PointImpulse, Softness, SolveParams, Solver};

/// Distance to a position limit (rad) below which its constraint row is created, plus the
/// travel of `LIMIT_LOOKAHEAD_S` seconds at the current speed (as in the rapier backend).
const LIMIT_MARGIN: f64 = 0.05;
const LIMIT_LOOKAHEAD_S: f64 = 0.02;

/// Natural frequency (Hz) and damping ratio of joint-limit constraints (rapier's joint
/// defaults: effectively rigid).
const LIMIT_SPRING: (f64, f64) = (1.0e6, 1.0);

/// Everything that evolves (cloned whole into snapshots).
#[derive(Clone)]
struct State {
    robots: Vec<Robot>,
    collision: CollisionWorld,
    /// Last step's contact impulses by contact key (sorted): normal, world tangent impulse.
    warm: Vec<([u32; 5], f64, Vector3<f64>)>,
    contacts: ContactReport,
    health: Health,
    steps: u64,
}

/// A complete copy of an [`ArticulatedScene`]'s state.
#[derive(Clone)]
pub struct ArticulatedSnapshot(State);

/// A scene of robots on a ground plane, simulated by the articulated backend.
pub struct ArticulatedScene {
    config: SimConfig,
    state: State,
    initial: Option<Box<State>>,
    solver: Solver,
    points: Vec<ContactPoint>,
    impulses: Vec<PointImpulse>,
    accum: Accumulator,
}

fn owner(t: ColliderTag) -> Option<(usize, usize)> {
    match t {
        ColliderTag::Ground => None,
        ColliderTag::Link { robot, link } => Some((robot, link)),
    }
}

impl ArticulatedScene {
    fn robot(&self, robot: usize) -> Result<&Robot, SimError> {
        self.state.robots.get(robot).ok_or(SimError::NoSuchRobot {
            index: robot,
            count: self.state.robots.len(),
        })
    }

    fn robot_mut(&mut self, robot: usize) -> Result<&mut Robot, SimError> {
        let count = self.state.robots.len();
        self.state
            .robots
            .get_mut(robot)
            .ok_or(SimError::NoSuchRobot {
                index: robot,
                count,
            })
    }

    /// Physics steps since the last reset.
    pub fn physics_steps(&self) -> u64 {
        self.state.steps
    }

    /// Contact points found by the last physics step.
    pub fn contact_points(&self) -> usize {
        self.points.len()
    }

    /// The joint-space mass matrix M(q) of robot `robot` at its current configuration, without
    /// armature or PD terms. Generalized coordinates: for a floating base the world linear
    /// velocity of the root link's origin and the world angular velocity, then the joints in
    /// model order (a fixed base has the joints only).
    pub fn mass_matrix(&self, robot: usize) -> Result<DMatrix<f64>, SimError> {
        Ok(self.robot(robot)?.mass_matrix())
    }

    /// Inverse dynamics of robot `robot` at its current state: τ = M(q) q̈ + c(q, v) with the
    /// scene's gravity (no PD, armature, damping or contact forces), in the coordinates of
    /// [`Self::mass_matrix`].
    pub fn inverse_dynamics(&self, robot: usize, qdd: &[f64]) -> Result<DVector<f64>, SimError> {
        let rb = self.robot(robot)?;
        check_vector("qdd", qdd, rb.tree.nv)?;
        let g = Vector3::from(self.config.gravity);
        Ok(DVector::from_vec(rb.inverse_dynamics(qdd, &g)))
    }

    /// Collider pairs with at least one contact point in the last physics step.
    pub fn contact_pairs(&self) -> usize {
        // Points are sorted by key, whose first two entries name the pair.
        let mut n = 0;
        let mut last = None;
        for p in &self.points {
            let pair = (p.key[0], p.key[1]);
            if last != Some(pair) {
                n += 1;
                last = Some(pair);
            }
        }
        n
    }

    fn solve_params(&self) -> SolveParams {
        let s = &self.config.solver;
        let h = self.config.dt;
        SolveParams {
            h,
            iterations: s.pgs_iterations,
            stabilization: s.stabilization_iterations,
            max_corrective_velocity: s.max_corrective_velocity,
            ground: Softness::new(
                s.ground_contact_natural_frequency,
                s.ground_contact_damping_ratio,
                h,
            ),
            robot: Softness::new(s.contact_natural_frequency, s.contact_damping_ratio, h),
            limit: Softness::new(LIMIT_SPRING.0, LIMIT_SPRING.1, h),
        }
    }

    /// Joint-limit rows of the robots near a limit (with last step's impulses).
    fn limit_rows(&self) -> Vec<LimitRow> {
        let mut rows = Vec::new();
        if !self.config.joint_limits {
            return rows;
        }
        for (r, rb) in self.state.robots.iter().enumerate() {
            for (j, spec) in rb.model.joints.iter().enumerate() {
                if !(spec.lower.is_finite() && spec.upper.is_finite()) {
                    continue;
                }
                let (q, qd) = (rb.q[j], rb.v[rb.tree.nroot + j]);
                let margin = LIMIT_MARGIN + qd.abs() * LIMIT_LOOKAHEAD_S;
                for (upper, dist) in [(false, q - spec.lower), (true, spec.upper - q)] {
                    if dist < margin {
                        rows.push(LimitRow {
                            robot: r,
                            joint: j,
                            upper,
                            dist,
                            warm: rb.limit_warm[j][upper as usize],
                        });
                    }
                }
            }
        }
        rows
    }

    /// One physics step; returns the deepest penetration, or a health issue.
    fn step_once(&mut self, accum: &mut Accumulator) -> Result<f64, HealthIssue> {
        let h = self.config.dt;
        let g = Vector3::from(self.config.gravity);
        let params = self.solve_params();
        let limits = self.limit_rows();
        let st = &mut self.state;
        for (r, rb) in st.robots.iter_mut().enumerate() {
            rb.update_kinematics();
            st.collision.place(r, &rb.kin);
            if !rb.free_velocity(h, &g) {
                return Err(HealthIssue::NonFinite { robot: r, link: 0 });
            }
        }
        let deepest = st
            .collision
            .detect(&mut self.points, self.config.robot_collision);
        let warm: Vec<(f64, Vector3<f64>)> = self
            .points
            .iter()
            .map(|c| {
                st.warm
                    .binary_search_by_key(&c.key, |w| w.0)
                    .map_or((0.0, Vector3::zeros()), |i| (st.warm[i].1, st.warm[i].2))
            })
            .collect();
        {
            let mut bodies: Vec<Body<'_>> = st
                .robots
                .iter_mut()
                .map(|rb| Body {
                    tree: &rb.tree,
                    kin: &rb.kin,
                    factor: &rb.factor,
                    v: &mut rb.v,
                })
                .collect();
            self.solver
                .build(&bodies, &self.points, &warm, &limits, &params);
            self.solver.solve(&mut bodies, &params);
        }
        for rb in &mut st.robots {
            let tree = rb.tree.clone();
            tree::integrate(&tree, &mut rb.root, &mut rb.q, &rb.v, h);
        }
        {
            let mut bodies: Vec<Body<'_>> = st
                .robots
                .iter_mut()
                .map(|rb| Body {
                    tree: &rb.tree,
                    kin: &rb.kin,
                    factor: &rb.factor,
                    v: &mut rb.v,
                })
                .collect();
            self.solver.stabilize(&mut bodies, &params);
        }
        // Sensing and warm-start bookkeeping.
        self.solver.point_impulses(&mut self.impulses);
        st.warm.clear();
        for (c, imp) in self.points.iter().zip(&self.impulses) {
            let f2 = (c.normal * imp.normal + imp.tangent) / h;
            accum.add_pair(owner(c.tag1), owner(c.tag2), f2, imp.normal / h);
            st.warm.push((c.key, imp.normal, imp.tangent));
        }
        st.warm.sort_by_key(|w| w.0);
        for rb in &mut st.robots {
            rb.limit_warm.iter_mut().for_each(|w| *w = [0.0; 2]);
        }
        for (l, lambda) in limits.iter().zip(self.solver.limit_impulses()) {
            st.robots[l.robot].limit_warm[l.joint][l.upper as usize] = lambda;
        }
        let mut torques = Vec::new();
        for (r, rb) in st.robots.iter().enumerate() {
            let nroot = rb.tree.nroot;
            torques.clear();
            torques.extend(
                (0..rb.q.len())
                    .map(|j| implicit_torque(rb.commands[j], h, rb.q0[j], rb.v[nroot + j])),
            );
            accum.add_torques(r, &torques);
        }
        accum.end_physics_step();
        check_health(&mut st.robots, &self.config)?;
        if deepest > self.config.health.max_penetration {
            return Err(HealthIssue::Penetration { depth: deepest });
        }
        Ok(deepest)
    }

    fn advance(&mut self, n: usize) -> Result<(), SimError> {
        if !self.state.health.is_healthy() {
            return Err(SimError::Unhealthy(self.state.health.to_string()));
        }
        let mut accum = std::mem::take(&mut self.accum);
        let links: Vec<usize> = self
            .state
            .robots
            .iter()
            .map(|r| r.model.links.len())
            .collect();
        let feet: Vec<Vec<usize>> = self.state.robots.iter().map(|r| r.feet.clone()).collect();
        let joints: Vec<usize> = self.state.robots.iter().map(|r| r.q.len()).collect();
        accum.begin(&links, &feet, &joints);
        for _ in 0..n {
            let result = self.step_once(&mut accum);
            self.state.steps += 1;
            if let Err(issue) = result {
                self.state.health = Health::Unhealthy {
                    issue,
                    step: self.state.steps,
                };
                break;
            }
        }
        let st = &mut self.state;
        accum.finish(
            st.robots.iter_mut().map(|r| &mut r.torques),
            &mut st.contacts,
        );
        self.accum = accum;
        if self.state.health.is_healthy() {
            Ok(())
        } else {
            Err(SimError::Unhealthy(self.state.health.to_string()))
        }
    }
}

/// NaN/inf anywhere in a robot's state, or a link (centre of mass) faster than the bounds; link
/// velocities use this step's motion subspaces with the end-of-step velocity.
fn check_health(robots: &mut [Robot], cfg: &SimConfig) -> Result<(), HealthIssue> {
    let limits = &cfg.health;
    for (r, rb) in robots.iter_mut().enumerate() {
        let t = rb.root.translation.vector;
        let finite = t.iter().all(|v| v.is_finite())
            && rb.root.rotation.coords.iter().all(|v| v.is_finite())
            && rb.q.iter().all(|v| v.is_finite())
            && rb.v.iter().all(|v| v.is_finite());
        if !finite {
            return Err(HealthIssue::NonFinite { robot: r, link: 0 });
        }
        let tree = rb.tree.clone();
        rb.kin.velocities(&tree, &rb.v);
        for (l, vel) in rb.kin.vel.iter().enumerate() {
            let com = rb.kin.poses[l] * nalgebra::Point3::from(tree.com[l]);
            let lin = vel.point_velocity(&com.coords).norm();
            let ang = vel.w.norm();
            if lin > limits.max_linear_speed || ang > limits.max_angular_speed {
                return Err(HealthIssue::ExplodingVelocity {
                    robot: r,
                    link: l,
                    linear: lin,
                    angular: ang,
                });
            }
        }
    }
    Ok(())
}

impl Backend for ArticulatedScene {
    type Snapshot = ArticulatedSnapshot;

    fn new(spec: &SceneSpec) -> Result<Self, SimError> {
        spec.config.validate()?;
        if spec.robots.len() > crate::rapier::build::MAX_ROBOTS {
            let msg = format!(
                "at most {} robots per scene",
                crate::rapier::build::MAX_ROBOTS
            );
            return Err(SimError::param("robots", msg));
        }
        let mut robots = Vec::with_capacity(spec.robots.len());
        for spawn in &spec.robots {
            spawn.model.validate()?;
            spawn.actuation.validate(&spawn.model)?;
            let model = &spawn.model;
            let feet = spawn
                .feet
                .iter()
                .map(|name| {
                    model.link_index(name).ok_or_else(|| {
                        SimError::invalid(&model.name, "feet", format!("unknown link `{name}`"))
                    })
                })
                .collect::<Result<Vec<_>, _>>()?;
            let mut rb = Robot::new(
                spawn.model.clone(),
                spawn.actuation.clone(),
                feet,
                spawn.fixed_base,
            );
            rb.set_state(&spawn.initial)?;
            robots.push(rb);
        }
        let links: Vec<usize> = robots.iter().map(|r| r.model.links.len()).collect();
        let feet: Vec<Vec<usize>> = robots.iter().map(|r| r.feet.clone()).collect();
        let state = State {
            contacts: Accumulator::empty_report(&links, &feet),
            collision: CollisionWorld::new(spec),
            robots,
            warm: Vec::new(),
            health: Health::Healthy,
            steps: 0,
        };
        Ok(ArticulatedScene {
            config: spec.config.clone(),
            initial: Some(Box::new(state.clone())),
            state,
            solver: Solver::default(),
            points: Vec::new(),
            impulses: Vec::new(),
            accum: Accumulator::default(),
        })
    }

    fn config(&self) -> &SimConfig {
        &self.config
    }

    fn set_robot_collision(&mut self, on: bool) {
        self.config.robot_collision = on;
    }

    fn num_robots(&self) -> usize {
        self.state.robots.len()
    }

    fn model(&self, robot: usize) -> Result<&ArticulationSpec, SimError> {
        Ok(self.robot(robot)?.model.as_ref())
    }

    fn set_action(&mut self, robot: usize, action: &[f64]) -> Result<(), SimError> {
        let rb = self.robot_mut(robot)?;
        let act = rb.act.clone();
        act.targets_from_action(action, &mut rb.targets)
    }

    fn set_targets(&mut self, robot: usize, targets: &[f64]) -> Result<(), SimError> {
        let rb = self.robot_mut(robot)?;
        check_vector("PD targets", targets, rb.targets.len())?;
        rb.targets.copy_from_slice(targets);
        Ok(())
    }

    fn targets(&self, robot: usize) -> Result<&[f64], SimError> {
        Ok(&self.robot(robot)?.targets)
    }

    fn step(&mut self) -> Result<(), SimError> {
        self.advance(self.config.decimation)
    }

    fn physics_step(&mut self) -> Result<(), SimError> {
        self.advance(1)
    }

    fn time(&self) -> f64 {
        self.state.steps as f64 * self.config.dt
    }

    fn robot_state(&self, robot: usize) -> Result<RobotState, SimError> {
        Ok(self.robot(robot)?.state())
    }

    fn set_robot_state(&mut self, robot: usize, s: &RobotState) -> Result<(), SimError> {
        self.robot_mut(robot)?.set_state(s)
    }

    fn link_states(&self, robot: usize) -> Result<Vec<LinkState>, SimError> {
        Ok(self.robot(robot)?.link_states())
    }

    fn applied_torques(&self, robot: usize) -> Result<&[f64], SimError> {
        Ok(&self.robot(robot)?.torques)
    }

    fn contacts(&self) -> &ContactReport {
        &self.state.contacts
    }

    fn health(&self) -> &Health {
        &self.state.health
    }

    fn snapshot(&self) -> ArticulatedSnapshot {
        ArticulatedSnapshot(self.state.clone())
    }

    fn restore(&mut self, snapshot: &ArticulatedSnapshot) -> Result<(), SimError> {
        let s = &snapshot.0;
        let same_shape = s.robots.len() == self.state.robots.len()
            && s.robots
                .iter()
                .zip(&self.state.robots)
                .all(|(a, b)| Arc::ptr_eq(&a.model, &b.model) || a.model == b.model);
        if !same_shape {
            return Err(SimError::SnapshotMismatch("different robots".into()));
        }
        self.state = s.clone();
        Ok(())
    }

    fn reset(&mut self) {
        if let Some(initial) = &self.initial {
            self.state = (**initial).clone();
        }
    }
}
