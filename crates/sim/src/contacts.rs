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

/// Sums contact forces and joint torques over the physics steps of a control step; shared by
/// both backends so that both report in exactly the same way.
#[derive(Clone, Debug, Default)]
pub(crate) struct Accumulator {
    steps: usize,
    report: ContactReport,
    torques: Vec<Vec<f64>>,
    feet: Vec<Vec<usize>>,
}

impl Accumulator {
    /// A zero report shaped for robots with these link counts and foot links.
    pub(crate) fn empty_report(links: &[usize], feet: &[Vec<usize>]) -> ContactReport {
        ContactReport {
            ground: links.iter().map(|&n| vec![Vector3::zeros(); n]).collect(),
            from_robots: links.iter().map(|&n| vec![Vector3::zeros(); n]).collect(),
            pairs: Vec::new(),
            feet: feet
                .iter()
                .map(|f| vec![Vector3::zeros(); f.len()])
                .collect(),
        }
    }

    /// Starts a control step for robots with these link counts, foot links and joint counts.
    pub(crate) fn begin(&mut self, links: &[usize], feet: &[Vec<usize>], joints: &[usize]) {
        self.steps = 0;
        self.report = Self::empty_report(links, feet);
        self.feet = feet.to_vec();
        self.torques = joints.iter().map(|&n| vec![0.0; n]).collect();
    }

    /// Counts one physics step.
    pub(crate) fn end_physics_step(&mut self) {
        self.steps += 1;
    }

    /// Adds one physics step's torques of robot `r`.
    pub(crate) fn add_torques(&mut self, r: usize, torques: &[f64]) {
        if let Some(acc) = self.torques.get_mut(r) {
            for (a, t) in acc.iter_mut().zip(torques) {
                *a += t;
            }
        }
    }

    /// Adds the force between two colliders' owners (`None`: the ground); `force2` acts on
    /// owner 2, owner 1 receives its negative; `magnitude` is the summed normal force.
    pub(crate) fn add_pair(
        &mut self,
        o1: Option<(usize, usize)>,
        o2: Option<(usize, usize)>,
        force2: Vector3<f64>,
        magnitude: f64,
    ) {
        match (o1, o2) {
            (None, Some((robot, link))) => self.add_ground(robot, link, force2),
            (Some((robot, link)), None) => self.add_ground(robot, link, -force2),
            (Some(a), Some(b)) => self.add_link_pair(a, b, force2, magnitude),
            (None, None) => {}
        }
    }

    fn add_ground(&mut self, robot: usize, link: usize, f: Vector3<f64>) {
        if let Some(slot) = self
            .report
            .ground
            .get_mut(robot)
            .and_then(|l| l.get_mut(link))
        {
            *slot += f;
        }
        if let Some(feet) = self.feet.get(robot) {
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

    /// Averages over the steps; writes the report into `out` and the mean torques of robot r
    /// into `torques[r]`.
    pub(crate) fn finish<'a>(
        &mut self,
        torques: impl Iterator<Item = &'a mut Vec<f64>>,
        out: &mut ContactReport,
    ) {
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
        for (slot, acc) in torques.zip(&self.torques) {
            for (t, a) in slot.iter_mut().zip(acc) {
                *t = a * inv;
            }
        }
    }
}
