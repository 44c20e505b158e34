//! Contacts, friction and joint limits as soft constraints in joint space, solved by projected
//! Gauss–Seidel on impulses with warm starting.
//!
//! Each constraint row is a sparse Jacobian J (non-zero only on the DoFs between the touched
//! link and its robot's root, one block per robot side) and its response W = M̃⁻¹ Jᵀ, computed
//! by a path solve with the L^T D L factor (the three rows of a contact point together), where
//! M̃ = M + h D + h² K is the implicit-PD mass matrix of [`super::dynamics`]. A PGS update of a
//! row costs a dot over J's leading DoFs (ancestors precede descendants, so J ends at the
//! touched link's DoF) and a length-nv axpy per side.
//!
//! Softness follows rapier's soft constraints with the `SolverConfig` coefficients: the normal
//! row asks for a relative normal velocity `max(d, 0)/h + clamp(erp/h · d, −v_max, 0)` and its
//! impulse is scaled by the CFM factor; ground contacts use the `ground_contact_*` spring,
//! robot–robot contacts the `contact_*` spring, joint limits a stiff spring (1 MHz, ζ = 1,
//! rapier's joint default). Friction is an isotropic (elliptic, circular) cone: the two tangent
//! impulses of a point are projected onto the disk of radius μ λₙ after each update. Positions
//! are integrated with the biased velocities; then `stabilization_iterations` sweeps without
//! the position bias give the end-of-step velocities (rapier's scheme).

use nalgebra::Vector3;

use super::collide::ContactPoint;
use super::dynamics::Factor;
use super::spatial::Force;
use super::tree::{Kinematics, Tree};
use crate::rapier::ColliderTag;

/// Spring coefficients of a soft constraint: erp/h and the CFM factor (rapier's definitions).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Softness {
    pub(crate) erp_inv_dt: f64,
    pub(crate) cfm_factor: f64,
}

impl Softness {
    /// From a natural frequency (Hz) and damping ratio at step `h`.
    pub(crate) fn new(frequency: f64, damping_ratio: f64, h: f64) -> Softness {
        let w = frequency * std::f64::consts::TAU;
        let erp_inv_dt = w / (h * w + 2.0 * damping_ratio);
        let erp = h * erp_inv_dt;
        let cfm_coeff = if erp == 0.0 {
            0.0
        } else if damping_ratio == 0.0 {
            let hw = h * w;
            1.0 / (hw * (hw + 2.0 * damping_ratio))
        } else {
            let k = 1.0 / erp - 1.0;
            k * k / ((1.0 + k) * 4.0 * damping_ratio * damping_ratio)
        };
        Softness {
            erp_inv_dt,
            cfm_factor: 1.0 / (1.0 + cfm_coeff),
        }
    }
}

/// What the solver needs of one robot.
pub(crate) struct Body<'a> {
    pub(crate) tree: &'a Tree,
    pub(crate) kin: &'a Kinematics,
    /// The factor of M̃.
    pub(crate) factor: &'a Factor,
    /// Velocity being solved (free velocity on entry).
    pub(crate) v: &'a mut [f64],
}

#[derive(Clone, Copy, Debug)]
struct Side {
    robot: usize,
    /// J at `buf[off..off + nv]`, W at `buf[off + nv..off + 2 nv]`.
    off: usize,
    nv: usize,
    /// J is zero beyond its first `jlen` DoFs.
    jlen: usize,
}

#[derive(Clone, Copy, Debug)]
struct Row {
    sides: [Option<Side>; 2],
    inv_a: f64,
    rhs: f64,
    rhs_wo_bias: f64,
    lambda: f64,
}

/// One contact point: a normal row and two tangent rows.
#[derive(Clone, Copy, Debug)]
struct PointRows {
    rows: [usize; 3],
    tangents: [Vector3<f64>; 2],
    mu: f64,
    cfm: f64,
}

/// A joint-limit row of robot `robot`, joint `joint`, `upper` side.
#[derive(Clone, Copy, Debug)]
pub(crate) struct LimitRow {
    pub(crate) robot: usize,
    pub(crate) joint: usize,
    pub(crate) upper: bool,
    /// Distance to the limit (rad, negative when violated).
    pub(crate) dist: f64,
    /// Warm-start impulse.
    pub(crate) warm: f64,
}

/// Impulses of one contact point after the solve (world frame, on collider 2).
#[derive(Clone, Copy, Debug)]
pub(crate) struct PointImpulse {
    pub(crate) normal: f64,
    pub(crate) tangent: Vector3<f64>,
}

/// Reusable solver storage.
#[derive(Clone, Debug, Default)]
pub(crate) struct Solver {
    buf: Vec<f64>,
    /// Right-hand sides and solutions of the path solves.
    rhs3: Vec<[f64; 3]>,
    rhs1: Vec<[f64; 1]>,
    rows: Vec<Row>,
    points: Vec<PointRows>,
    limits: Vec<(usize, f64)>,
}

/// Solver settings for one step.
#[derive(Clone, Copy, Debug)]
pub(crate) struct SolveParams {
    pub(crate) h: f64,
    pub(crate) iterations: usize,
    pub(crate) stabilization: usize,
    pub(crate) max_corrective_velocity: f64,
    pub(crate) ground: Softness,
    pub(crate) robot: Softness,
    pub(crate) limit: Softness,
}

/// A dot product with four independent partial sums (vectorizes; J is short and dense enough
/// that skipping its zeros costs more than it saves).
fn dot(a: &[f64], b: &[f64]) -> f64 {
    let mut acc = [0.0; 4];
    let (ca, cb) = (a.chunks_exact(4), b.chunks_exact(4));
    let tail: f64 = ca
        .remainder()
        .iter()
        .zip(cb.remainder())
        .map(|(x, y)| x * y)
        .sum();
    for (x, y) in ca.zip(cb) {
        for k in 0..4 {
            acc[k] += x[k] * y[k];
        }
    }
    (acc[0] + acc[1]) + (acc[2] + acc[3]) + tail
}

/// A tangent basis of a unit normal (deterministic).
fn tangents(n: &Vector3<f64>) -> [Vector3<f64>; 2] {
    let a = if n.x.abs() < 0.57 {
        Vector3::x()
    } else {
        Vector3::y()
    };
    let t1 = n.cross(&a).normalize();
    [t1, n.cross(&t1)]
}

impl Solver {
    /// The three rows' sides of unit forces `dirs` at world point `p` on a robot link: their
    /// Jacobians (non-zero on the link's path to the root only) and responses W = M̃⁻¹ Jᵀ, by
    /// one path solve for the three.
    fn sides3(
        &mut self,
        bodies: &[Body<'_>],
        robot: usize,
        link: usize,
        p: &Vector3<f64>,
        dirs: &[Vector3<f64>; 3],
    ) -> Option<[Side; 3]> {
        let b = bodies.get(robot)?;
        let nv = b.tree.nv;
        let first = (*b.tree.link_dof.get(link)?)?;
        let forces = dirs.map(|d| Force::at_point(p, &d));
        let off = self.buf.len();
        self.buf.resize(off + 6 * nv, 0.0);
        self.rhs3.clear();
        self.rhs3.resize(nv, [0.0; 3]);
        let block = &mut self.buf[off..off + 6 * nv];
        for &i in std::iter::once(&first).chain(b.tree.anc.of(first)) {
            let s = &b.kin.s[i];
            let a = [s.dot(&forces[0]), s.dot(&forces[1]), s.dot(&forces[2])];
            for (k, &ak) in a.iter().enumerate() {
                block[2 * nv * k + i] = ak;
            }
            self.rhs3[i] = a;
        }
        b.factor.solve_path(&b.tree.anc, first, &mut self.rhs3);
        for (k, chunk) in block.chunks_exact_mut(2 * nv).enumerate() {
            for (w, x) in chunk[nv..].iter_mut().zip(&self.rhs3) {
                *w = x[k];
            }
        }
        Some([0, 1, 2].map(|c| Side {
            robot,
            off: off + 2 * nv * c,
            nv,
            jlen: first + 1,
        }))
    }

    fn push_row(
        &mut self,
        sides: [Option<Side>; 2],
        rhs: f64,
        rhs_wo_bias: f64,
        warm: f64,
    ) -> usize {
        let mut a = 0.0;
        for s in sides.iter().flatten() {
            let (j, w) = self.buf[s.off..s.off + 2 * s.nv].split_at(s.nv);
            a += j.iter().zip(w).map(|(x, y)| x * y).sum::<f64>();
        }
        self.rows.push(Row {
            sides,
            inv_a: if a > 1e-12 { 1.0 / a } else { 0.0 },
            rhs,
            rhs_wo_bias,
            lambda: warm,
        });
        self.rows.len() - 1
    }

    /// The sides of a contact point's normal and tangent rows: +d on collider 2's link, −d on
    /// collider 1's link.
    fn contact_sides(
        &mut self,
        bodies: &[Body<'_>],
        c: &ContactPoint,
        dirs: &[Vector3<f64>; 3],
    ) -> [[Option<Side>; 2]; 3] {
        let mut sides = [[None; 2]; 3];
        let on = |t: ColliderTag| match t {
            ColliderTag::Link { robot, link } => Some((robot, link)),
            ColliderTag::Ground => None,
        };
        if let Some(s) = on(c.tag2).and_then(|(r, l)| self.sides3(bodies, r, l, &c.point, dirs)) {
            for k in 0..3 {
                sides[k][0] = Some(s[k]);
            }
        }
        let neg = dirs.map(|d| -d);
        if let Some(s) = on(c.tag1).and_then(|(r, l)| self.sides3(bodies, r, l, &c.point, &neg)) {
            for k in 0..3 {
                sides[k][1] = Some(s[k]);
            }
        }
        sides
    }

    /// Builds the rows of this step's contacts and limits. `warm[i]` is the warm-start impulse
    /// of contact `i` (normal, world tangent impulse).
    pub(crate) fn build(
        &mut self,
        bodies: &[Body<'_>],
        contacts: &[ContactPoint],
        warm: &[(f64, Vector3<f64>)],
        limits: &[LimitRow],
        p: &SolveParams,
    ) {
        self.buf.clear();
        self.rows.clear();
        self.points.clear();
        self.limits.clear();
        let inv_h = 1.0 / p.h;
        for (c, &(wn, wt)) in contacts.iter().zip(warm) {
            let soft = if c.ground { p.ground } else { p.robot };
            let rhs_wo_bias = c.dist.max(0.0) * inv_h;
            let bias = (soft.erp_inv_dt * c.dist).clamp(-p.max_corrective_velocity, 0.0);
            let t = tangents(&c.normal);
            let sides = self.contact_sides(bodies, c, &[c.normal, t[0], t[1]]);
            let n = self.push_row(sides[0], rhs_wo_bias + bias, rhs_wo_bias, wn);
            let mut rows = [n, 0, 0];
            for k in 0..2 {
                rows[k + 1] = self.push_row(sides[k + 1], 0.0, 0.0, wt.dot(&t[k]));
            }
            self.points.push(PointRows {
                rows,
                tangents: t,
                mu: c.mu,
                cfm: soft.cfm_factor,
            });
        }
        for l in limits {
            let Some(b) = bodies.get(l.robot) else {
                continue;
            };
            let nv = b.tree.nv;
            let dof = b.tree.nroot + l.joint;
            let off = self.buf.len();
            self.buf.resize(off + 2 * nv, 0.0);
            let sign = if l.upper { -1.0 } else { 1.0 };
            self.buf[off + dof] = sign;
            self.rhs1.clear();
            self.rhs1.resize(nv, [0.0]);
            self.rhs1[dof] = [sign];
            b.factor.solve_path(&b.tree.anc, dof, &mut self.rhs1);
            for (w, x) in self.buf[off + nv..off + 2 * nv].iter_mut().zip(&self.rhs1) {
                *w = x[0];
            }
            let rhs_wo_bias = l.dist.max(0.0) * inv_h;
            let bias = (p.limit.erp_inv_dt * l.dist).clamp(-p.max_corrective_velocity, 0.0);
            let side = Some(Side {
                robot: l.robot,
                off,
                nv,
                jlen: dof + 1,
            });
            let row = self.push_row([side, None], rhs_wo_bias + bias, rhs_wo_bias, l.warm);
            self.limits.push((row, p.limit.cfm_factor));
        }
    }

    fn velocity(&self, bodies: &[Body<'_>], row: &Row) -> f64 {
        let mut v = 0.0;
        for s in row.sides.iter().flatten() {
            v += dot(
                &self.buf[s.off..s.off + s.jlen],
                &bodies[s.robot].v[..s.jlen],
            );
        }
        v
    }

    fn apply(&self, bodies: &mut [Body<'_>], row: usize, dl: f64) {
        if dl == 0.0 {
            return;
        }
        for s in self.rows[row].sides.iter().flatten() {
            let w = &self.buf[s.off + s.nv..s.off + 2 * s.nv];
            for (v, w) in bodies[s.robot].v.iter_mut().zip(w) {
                *v += w * dl;
            }
        }
    }

    fn unilateral(&mut self, bodies: &mut [Body<'_>], r: usize, cfm: f64, bias: bool) {
        let row = self.rows[r];
        let rhs = if bias { row.rhs } else { row.rhs_wo_bias };
        let dvel = self.velocity(bodies, &row) + rhs;
        let new = (cfm * (row.lambda - row.inv_a * dvel)).max(0.0);
        self.rows[r].lambda = new;
        self.apply(bodies, r, new - row.lambda);
    }

    fn sweep(&mut self, bodies: &mut [Body<'_>], bias: bool) {
        for i in 0..self.limits.len() {
            let (r, cfm) = self.limits[i];
            self.unilateral(bodies, r, cfm, bias);
        }
        for i in 0..self.points.len() {
            let pr = self.points[i];
            self.unilateral(bodies, pr.rows[0], pr.cfm, bias);
            let limit = pr.mu * self.rows[pr.rows[0]].lambda;
            let (r1, r2) = (self.rows[pr.rows[1]], self.rows[pr.rows[2]]);
            let mut l1 = r1.lambda - r1.inv_a * self.velocity(bodies, &r1);
            let mut l2 = r2.lambda - r2.inv_a * self.velocity(bodies, &r2);
            let norm = (l1 * l1 + l2 * l2).sqrt();
            if norm > limit {
                let s = if norm > 0.0 { limit / norm } else { 0.0 };
                l1 *= s;
                l2 *= s;
            }
            self.rows[pr.rows[1]].lambda = l1;
            self.rows[pr.rows[2]].lambda = l2;
            self.apply(bodies, pr.rows[1], l1 - r1.lambda);
            self.apply(bodies, pr.rows[2], l2 - r2.lambda);
        }
    }

    /// Applies the warm-start impulses and runs the biased PGS sweeps.
    pub(crate) fn solve(&mut self, bodies: &mut [Body<'_>], p: &SolveParams) {
        for r in 0..self.rows.len() {
            let l = self.rows[r].lambda;
            self.apply(bodies, r, l);
        }
        for _ in 0..p.iterations {
            self.sweep(bodies, true);
        }
    }

    /// Sweeps without the position bias (after the positions were integrated).
    pub(crate) fn stabilize(&mut self, bodies: &mut [Body<'_>], p: &SolveParams) {
        for _ in 0..p.stabilization {
            self.sweep(bodies, false);
        }
    }

    /// The impulse of each contact point (on collider 2, world frame).
    pub(crate) fn point_impulses(&self, out: &mut Vec<PointImpulse>) {
        out.clear();
        for pr in &self.points {
            let [n, t1, t2] = pr.rows;
            out.push(PointImpulse {
                normal: self.rows[n].lambda,
                tangent: pr.tangents[0] * self.rows[t1].lambda
                    + pr.tangents[1] * self.rows[t2].lambda,
            });
        }
    }

    /// The impulse of each limit row, in the order given to [`Solver::build`].
    pub(crate) fn limit_impulses(&self) -> impl Iterator<Item = f64> + '_ {
        self.limits.iter().map(|&(r, _)| self.rows[r].lambda)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn softness_matches_rapier_formulas_by_hand() {
        // 60 Hz, ζ = 10, h = 5 ms: ω = 376.99; erp/h = ω / (hω + 2ζ) = 376.99 / 21.885 = 17.226.
        let s = Softness::new(60.0, 10.0, 0.005);
        assert!((s.erp_inv_dt - 17.2258).abs() < 1e-3, "{}", s.erp_inv_dt);
        // erp = 0.086129; k = 1/erp − 1 = 10.6104; cfm = k² / ((1 + k) 4 ζ²) = 0.024243.
        assert!(
            (s.cfm_factor - 1.0 / 1.024243).abs() < 1e-4,
            "{}",
            s.cfm_factor
        );
    }

    #[test]
    fn tangents_are_orthonormal() {
        for n in [Vector3::z(), Vector3::x(), Vector3::new(0.6, 0.0, 0.8)] {
            let [a, b] = tangents(&n);
            assert!(a.dot(&n).abs() < 1e-12 && b.dot(&n).abs() < 1e-12 && a.dot(&b).abs() < 1e-12);
            assert!((a.norm() - 1.0).abs() < 1e-12 && (b.norm() - 1.0).abs() < 1e-12);
        }
    }
}
