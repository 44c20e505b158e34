//! Contact sensing results, averaged over one control step.
//!
//! Forces are mean forces over the control step (N, world frame): rapier reports the total
//! impulse of each physics step; the backend divides by dt and averages over the physics steps
//! of the control step. "Force on link A" is the force the other body exerts on A.

use nalgebra::Vector3;

/// One touching pair of links of two robots (or of one robot, with self-collision on).
#[derive(Clone, Debug, PartialEq)]
pub struct LinkPairContact {
    /// Robot of link `a`.
    pub robot_a: usize,
    /// Link index of `a` in its robot.
    pub link_a: usize,
    /// Robot of link `b`.
    pub robot_b: usize,
    /// Link index of `b` in its robot.
    pub link_b: usize,
    /// Mean force exerted by `b` on `a` (the force on `b` is its negative).
    pub force_on_a: Vector3<f64>,
    /// Mean of the summed contact-point normal force magnitudes (N).
    pub normal_magnitude: f64,
}

/// Contact forces of one scene over the last control step.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ContactReport {
    /// `ground[robot][link]`: mean force of the ground on that link.
    pub ground: Vec<Vec<Vector3<f64>>>,
    /// `from_robots[robot][link]`: mean total force of the *other* robots on that link.
    pub from_robots: Vec<Vec<Vector3<f64>>>,
    /// Every link pair that touched during the step (a contact list for rewards and metrics),
    /// sorted by (robot_a, link_a, robot_b, link_b) with robot_a <= robot_b.
    pub pairs: Vec<LinkPairContact>,
    /// `feet[robot][i]`: mean ground force on the robot's i-th foot link.
    pub feet: Vec<Vec<Vector3<f64>>>,
}

impl ContactReport {
    /// Magnitude of the force of other robots on each link of `robot` (a per-link contact
    /// signal, e.g. for Harmanoid's contact masks). Empty if the robot does not exist.
    pub fn robot_contact_magnitudes(&self, robot: usize) -> Vec<f64> {
        self.from_robots
            .get(robot)
            .map(|links| links.iter().map(|f| f.norm()).collect())
            .unwrap_or_default()
    }

    /// Total ground force on a robot (sum over its links).
    pub fn total_ground_force(&self, robot: usize) -> Vector3<f64> {
        self.ground
            .get(robot)
            .map(|links| links.iter().sum())
            .unwrap_or_else(Vector3::zeros)
    }

    /// The pairs in which `robot`'s links touch another robot, with the force on `robot`'s link
    /// first: `(own link, other robot, other link, force on own link)`.
    pub fn touches_of(&self, robot: usize) -> Vec<(usize, usize, usize, Vector3<f64>)> {
        let mut out = Vec::new();
        for p in self.pairs.iter().filter(|p| p.robot_a != p.robot_b) {
            if p.robot_a == robot {
                out.push((p.link_a, p.robot_b, p.link_b, p.force_on_a));
            } else if p.robot_b == robot {
                out.push((p.link_b, p.robot_a, p.link_a, -p.force_on_a));
            }
        }
        out
    }
}
