//! Contact-force accumulation over the physics steps of a control step, and health checks.

use rapier3d::prelude::*;

use super::convert::vec_from_rapier;
use super::{ColliderTag, RobotSlot};
use crate::config::SimConfig;
use crate::contacts::{self, ContactReport};
use crate::health::HealthIssue;

fn shape(robots: &[RobotSlot]) -> (Vec<usize>, Vec<Vec<usize>>, Vec<usize>) {
    (
        robots.iter().map(|s| s.model.links.len()).collect(),
        robots.iter().map(|s| s.feet.clone()).collect(),
        robots.iter().map(|s| s.torques.len()).collect(),
    )
}

/// A report with zero forces and the right shape.
pub(crate) fn empty_report(robots: &[RobotSlot]) -> ContactReport {
    let (links, feet, _) = shape(robots);
    contacts::Accumulator::empty_report(&links, &feet)
}

/// Sums over physics steps; averaged by [`Accumulator::finish`].
#[derive(Clone, Debug, Default)]
pub(crate) struct Accumulator {
    inner: contacts::Accumulator,
}

fn owner(t: ColliderTag) -> Option<(usize, usize)> {
    match t {
        ColliderTag::Ground => None,
        ColliderTag::Link { robot, link } => Some((robot, link)),
    }
}

impl Accumulator {
    /// Starts a new control step.
    pub(crate) fn begin(&mut self, robots: &[RobotSlot]) {
        let (links, feet, joints) = shape(robots);
        self.inner.begin(&links, &feet, &joints);
    }

    /// Adds one physics step's torques of robot `r`.
    pub(crate) fn add_torques(&mut self, r: usize, torques: &[f64]) {
        self.inner.add_torques(r, torques);
    }

    /// Adds one physics step's contact forces; returns the deepest penetration seen (m).
    pub(crate) fn add_contacts(
        &mut self,
        world: &PhysicsWorld,
        _robots: &[RobotSlot],
        dt: f64,
    ) -> f64 {
        self.inner.end_physics_step();
        let substeps = world.integration_parameters.num_solver_iterations.max(1) as f32;
        let mut deepest = 0.0f64;
        for pair in world.narrow_phase.contact_pairs() {
            if !pair.has_any_active_contact() {
                continue;
            }
            let (Some(c1), Some(c2)) = (
                world.colliders.get(pair.collider1),
                world.colliders.get(pair.collider2),
            ) else {
                continue;
            };
            let (impulse, magnitude, depth) = pair_impulse(pair, substeps);
            deepest = deepest.max(depth);
            // `impulse` acts on collider 2; collider 1 receives its negative.
            let force2 = vec_from_rapier(impulse) / dt;
            let magnitude = magnitude as f64 / dt;
            let t1 = owner(ColliderTag::decode(c1.user_data));
            let t2 = owner(ColliderTag::decode(c2.user_data));
            self.inner.add_pair(t1, t2, force2, magnitude);
        }
        deepest
    }

    /// Averages over the steps and writes the results into the robots and the report.
    pub(crate) fn finish(&mut self, robots: &mut [RobotSlot], out: &mut ContactReport) {
        self.inner
            .finish(robots.iter_mut().map(|s| &mut s.torques), out);
    }
}

/// Total impulse on collider 2 over the step (normal + friction), the summed normal impulse
/// magnitude, and the deepest penetration of the pair.
///
/// Friction: rapier keeps the world-space tangent impulse of the last substep per contact
/// point (as applied to collider 1, opposite to the normal-impulse convention); with
/// `substeps` > 1 it is scaled by the substep count (exact for one substep). The sign was
/// checked against momentum balance (tests/physics.rs: pressing hands).
fn pair_impulse(pair: &ContactPair, substeps: f32) -> (Vector, f32, f64) {
    let mut impulse = Vector::ZERO;
    let mut magnitude = 0.0;
    let mut depth = 0.0f64;
    for m in pair.solver_manifolds() {
        for p in &m.points {
            // The stored world tangent impulse is the one applied to collider 1.
            impulse += m.data.normal * p.data.impulse - p.data.warmstart_tangent_world * substeps;
            magnitude += p.data.impulse;
            depth = depth.max(-p.dist as f64);
        }
    }
    (impulse, magnitude, depth)
}

/// The first health issue of the scene, if any.
pub(crate) fn check_health(
    world: &PhysicsWorld,
    robots: &[RobotSlot],
    cfg: &SimConfig,
    deepest: f64,
) -> Option<HealthIssue> {
    let limits = &cfg.health;
    for (r, slot) in robots.iter().enumerate() {
        for (l, &b) in slot.bodies.iter().enumerate() {
            let Some(rb) = world.bodies.get(b) else {
                return Some(HealthIssue::NonFinite { robot: r, link: l });
            };
            let (v, w) = (rb.linvel(), rb.angvel());
            if !(rb.position().is_finite() && v.is_finite() && w.is_finite() && rb.is_enabled()) {
                return Some(HealthIssue::NonFinite { robot: r, link: l });
            }
            let (lin, ang) = (v.length() as f64, w.length() as f64);
            if lin > limits.max_linear_speed || ang > limits.max_angular_speed {
                return Some(HealthIssue::ExplodingVelocity {
                    robot: r,
                    link: l,
                    linear: lin,
                    angular: ang,
                });
            }
        }
    }
    if deepest > limits.max_penetration {
        return Some(HealthIssue::Penetration { depth: deepest });
    }
    None
}
