//! Contact-force accumulation over the physics steps of a control step, and health checks.

use nalgebra::Vector3;
use rapier3d::prelude::*;

use super::convert::vec_from_rapier;
use super::{ColliderTag, RobotSlot};
use crate::config::SimConfig;
use crate::contacts::{ContactReport, LinkPairContact};
use crate::health::HealthIssue;

/// A report with zero forces and the right shape.
pub(crate) fn empty_report(robots: &[RobotSlot]) -> ContactReport {
    let per_link = |s: &RobotSlot| vec![Vector3::zeros(); s.model.links.len()];
    ContactReport {
        ground: robots.iter().map(per_link).collect(),
        from_robots: robots.iter().map(per_link).collect(),
        pairs: Vec::new(),
        feet: robots
            .iter()
            .map(|s| vec![Vector3::zeros(); s.feet.len()])
            .collect(),
    }
}

/// Sums over physics steps; averaged by [`Accumulator::finish`].
#[derive(Clone, Debug, Default)]
pub(crate) struct Accumulator {
    steps: usize,
    report: ContactReport,
    torques: Vec<Vec<f64>>,
}

impl Accumulator {
    /// Starts a new control step.
    pub(crate) fn begin(&mut self, robots: &[RobotSlot]) {
        self.steps = 0;
        self.report = empty_report(robots);
        self.torques = robots.iter().map(|s| vec![0.0; s.torques.len()]).collect();
    }

    /// Adds one physics step's torques of robot `r`.
    pub(crate) fn add_torques(&mut self, r: usize, torques: &[f64]) {
        for (acc, t) in self.torques[r].iter_mut().zip(torques) {
            *acc += t;
        }
    }

    /// Adds one physics step's contact forces; returns the deepest penetration seen (m).
    pub(crate) fn add_contacts(
        &mut self,
        world: &PhysicsWorld,
        robots: &[RobotSlot],
        dt: f64,
    ) -> f64 {
        self.steps += 1;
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
            let t1 = ColliderTag::decode(c1.user_data);
            let t2 = ColliderTag::decode(c2.user_data);
            self.add_pair(robots, t1, t2, force2, magnitude);
        }
        deepest
    }

    fn add_pair(
        &mut self,
        robots: &[RobotSlot],
        t1: ColliderTag,
        t2: ColliderTag,
        force2: Vector3<f64>,
        magnitude: f64,
    ) {
        match (t1, t2) {
            (ColliderTag::Ground, ColliderTag::Link { robot, link }) => {
                self.add_ground(robots, robot, link, force2)
            }
            (ColliderTag::Link { robot, link }, ColliderTag::Ground) => {
                self.add_ground(robots, robot, link, -force2)
            }
            (
                ColliderTag::Link {
                    robot: r1,
                    link: l1,
                },
                ColliderTag::Link {
                    robot: r2,
                    link: l2,
                },
            ) => self.add_link_pair((r1, l1), (r2, l2), force2, magnitude),
            (ColliderTag::Ground, ColliderTag::Ground) => {}
        }
    }

    fn add_ground(&mut self, robots: &[RobotSlot], robot: usize, link: usize, f: Vector3<f64>) {
        if let Some(slot) = self
            .report
            .ground
            .get_mut(robot)
            .and_then(|l| l.get_mut(link))
        {
            *slot += f;
        }
        if let Some(feet) = robots.get(robot).map(|s| &s.feet) {
            for (i, _) in feet.iter().enumerate().filter(|(_, l)| **l == link) {
                self.report.feet[robot][i] += f;
            }
        }
    }

    fn add_link_pair(
        &mut self,
        a: (usize, usize),
        b: (usize, usize),
        force_on_b: Vector3<f64>,
        magnitude: f64,
    ) {
        // Canonical order a < b; the stored force is the one on `a`.
        let (a, b, force_on_a) = if a <= b {
            (a, b, -force_on_b)
        } else {
            (b, a, force_on_b)
        };
        if a.0 != b.0 {
            self.report.from_robots[a.0][a.1] += force_on_a;
            self.report.from_robots[b.0][b.1] -= force_on_a;
        }
        let pairs = &mut self.report.pairs;
        let key = |p: &LinkPairContact| (p.robot_a, p.link_a, p.robot_b, p.link_b);
        if let Some(p) = pairs.iter_mut().find(|p| key(p) == (a.0, a.1, b.0, b.1)) {
            p.force_on_a += force_on_a;
            p.normal_magnitude += magnitude;
        } else {
            pairs.push(LinkPairContact {
                robot_a: a.0,
                link_a: a.1,
                robot_b: b.0,
                link_b: b.1,
                force_on_a,
                normal_magnitude: magnitude,
            });
        }
    }

    /// Averages over the steps and writes the results into the robots and the report.
    pub(crate) fn finish(&mut self, robots: &mut [RobotSlot], out: &mut ContactReport) {
        let inv = if self.steps == 0 {
            0.0
        } else {
            1.0 / self.steps as f64
        };
        let scale = |v: &mut Vec<Vec<Vector3<f64>>>| {
            v.iter_mut().flatten().for_each(|f| *f *= inv);
        };
        scale(&mut self.report.ground);
        scale(&mut self.report.from_robots);
        scale(&mut self.report.feet);
        for p in &mut self.report.pairs {
            p.force_on_a *= inv;
            p.normal_magnitude *= inv;
        }
        self.report
            .pairs
            .sort_by_key(|p| (p.robot_a, p.link_a, p.robot_b, p.link_b));
        std::mem::swap(out, &mut self.report);
        for (slot, acc) in robots.iter_mut().zip(&self.torques) {
            for (t, a) in slot.torques.iter_mut().zip(acc) {
                *t = a * inv;
            }
        }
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
