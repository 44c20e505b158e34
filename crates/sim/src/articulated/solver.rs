//! Contacts, friction and joint limits as soft constraints in joint space, solved by projected
//! Gauss–Seidel on impulses with warm starting.
//!
//! Each constraint row is a sparse Jacobian J, non-zero only on the DoFs between the touched
//! link and its robot's root (one block per robot side). With M̃ = Lᵀ D L the factor of the
//! implicit-PD mass matrix ([`super::dynamics`]), a row keeps ỹ = L⁻ᵀ Jᵀ, which stays on the
//! same path: one 6-column back substitution per touched link gives the basis every contact
//! row on that link combines ([`Solver::link_basis`]). The solver does not update the
//! velocity itself but ξ, with v = v_free + L⁻¹ ξ: an impulse δ on a row adds D⁻¹ ỹ δ to ξ,
//! and the row's velocity is J v_free + ỹ · ξ, so every PGS update touches the DoFs up to the
//! touched link's own only (ancestors precede descendants: 11 of the H1's 25 for a left foot;
//! stored densely, as contiguous loops vectorize and gathers do not), and the dense v is
//! formed once after the sweeps by one forward substitution. These are the same iterates as
//! PGS on v with the dense responses M̃⁻¹ Jᵀ, in other variables.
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
    /// The free velocity on entry to [`Solver::build`]; the solved velocity after
    /// [`Solver::solve`] and [`Solver::stabilize`].
    pub(crate) v: &'a mut [f64],
}

#[derive(Clone, Copy, Debug)]
struct Side {
    robot: usize,
    /// ỹ and D⁻¹ ỹ on the DoFs `0..len` at `yt[off..off + len]` and `yd[off..off + len]`
    /// (zero beyond: `len` is one past the touched link's DoF).
    off: usize,
    len: usize,
    /// J v_free.
    jv: f64,
}

#[derive(Clone, Copy, Debug)]
struct Row {
    sides: [Option<Side>; 2],
    inv_a: f64,
    rhs: f64,
    rhs_wo_bias: f64,
    lambda: f64,
}

/// A touched link's L⁻ᵀ basis: rows `basis_buf[off..off + len]` (DoFs `0..len`), and its
/// spatial velocity at v_free, both in (ω, v) coordinates.
#[derive(Clone, Copy, Debug)]
struct LinkBasis {
    robot: usize,
    link: usize,
    off: usize,
    len: usize,
    vel: [f64; 6],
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
    yt: Vec<f64>,
    yd: Vec<f64>,
    rows: Vec<Row>,
    points: Vec<PointRows>,
    limits: Vec<(usize, f64)>,
    /// Per robot: the free velocity and ξ.
    vfree: Vec<Vec<f64>>,
    xi: Vec<Vec<f64>>,
    /// The link bases of this step ([`Solver::link_basis`]) and their rows.
    bases: Vec<LinkBasis>,
    basis_buf: Vec<[f64; 6]>,
    /// Right-hand sides of the back substitutions.
    rhs6: Vec<[f64; 6]>,
    rhs1: Vec<[f64; 1]>,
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

/// A dot product with four independent partial sums (vectorizes).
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
    /// The side of a joint-limit row: J = `sign` on DoF `dof` of robot `robot`.
    fn limit_side(&mut self, b: &Body<'_>, robot: usize, dof: usize, sign: f64) -> Side {
        let nv = b.tree.nv;
        self.rhs1.clear();
        self.rhs1.resize(nv, [0.0]);
        self.rhs1[dof] = [sign];
        b.factor
            .back_substitute_path(&b.tree.anc, dof, &mut self.rhs1);
        let off = self.yt.len();
        for (i, y) in self.rhs1[..=dof].iter().enumerate() {
            self.yt.push(y[0]);
            self.yd.push(y[0] * b.factor.dinv(i));
        }
        Side {
            robot,
            off,
            len: dof + 1,
            jv: sign * b.v[dof],
        }
    }

    /// The basis of link `link` of robot `robot` (computed on first use in a step): L⁻ᵀ
    /// applied to the six coordinate columns of the link's motion subspaces on its path, and
    /// the link's spatial velocity at v_free. A row of a force F on the link then has
    /// ỹ = Σ_k F_k Y_k and J v_free = F · V: the back substitution is shared by every contact
    /// point on the link (a foot has four to eight).
    fn link_basis(&mut self, b: &Body<'_>, robot: usize, link: usize) -> Option<LinkBasis> {
        if let Some(l) = self
            .bases
            .iter()
            .find(|l| l.robot == robot && l.link == link)
        {
            return Some(*l);
        }
        let first = (*b.tree.link_dof.get(link)?)?;
        let (nv, anc) = (b.tree.nv, &b.tree.anc);
        self.rhs6.clear();
        self.rhs6.resize(nv, [0.0; 6]);
        let mut vel = [0.0; 6];
        for i in std::iter::once(first).chain(anc.of(first).iter().copied()) {
            let s = &b.kin.s[i];
            let m = [s.w.x, s.w.y, s.w.z, s.v.x, s.v.y, s.v.z];
            for k in 0..6 {
                vel[k] += m[k] * b.v[i];
            }
            self.rhs6[i] = m;
        }
        b.factor.back_substitute_path(anc, first, &mut self.rhs6);
        let basis = LinkBasis {
            robot,
            link,
            len: first + 1,
            off: self.basis_buf.len(),
            vel,
        };
        self.basis_buf.extend_from_slice(&self.rhs6[..basis.len]);
        self.bases.push(basis);
        Some(basis)
    }

    /// The three rows' sides of unit forces `dirs` at world point `p` on a robot link.
    fn sides3(
        &mut self,
        bodies: &[Body<'_>],
        robot: usize,
        link: usize,
        p: &Vector3<f64>,
        dirs: &[Vector3<f64>; 3],
    ) -> Option<[Side; 3]> {
        let b = bodies.get(robot)?;
        let basis = self.link_basis(b, robot, link)?;
        let mut sides = [Side {
            robot,
            off: 0,
            len: basis.len,
            jv: 0.0,
        }; 3];
        for (side, d) in sides.iter_mut().zip(dirs) {
            // The power pairing of motion (ω, v) with force (n, f) = (p × d, d).
            let f = Force::at_point(p, d);
            let f = [f.n.x, f.n.y, f.n.z, f.f.x, f.f.y, f.f.z];
            let dot6 = |m: &[f64; 6]| (0..6).map(|k| m[k] * f[k]).sum::<f64>();
            side.off = self.yt.len();
            side.jv = dot6(&basis.vel);
            let ys = &self.basis_buf[basis.off..basis.off + basis.len];
            for (i, y6) in ys.iter().enumerate() {
                let y = dot6(y6);
                self.yt.push(y);
                self.yd.push(y * b.factor.dinv(i));
            }
        }
        Some(sides)
    }

    fn push_row(
        &mut self,
        sides: [Option<Side>; 2],
        rhs: f64,
        rhs_wo_bias: f64,
        warm: f64,
    ) -> usize {
        // J M̃⁻¹ Jᵀ = ỹᵀ D⁻¹ ỹ per side (as the dense form did, a row with both sides on one
        // robot leaves out their cross term).
        let mut a = 0.0;
        for s in sides.iter().flatten() {
            let r = s.off..s.off + s.len;
            a += self.yt[r.clone()]
                .iter()
                .zip(&self.yd[r])
                .map(|(x, y)| x * y)
                .sum::<f64>();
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

    /// Builds the rows of this step's contacts and limits at the bodies' free velocities.
    /// `warm[i]` is the warm-start impulse of contact `i` (normal, world tangent impulse).
    pub(crate) fn build(
        &mut self,
        bodies: &[Body<'_>],
        contacts: &[ContactPoint],
        warm: &[(f64, Vector3<f64>)],
        limits: &[LimitRow],
        p: &SolveParams,
    ) {
        self.yt.clear();
        self.yd.clear();
        self.bases.clear();
        self.basis_buf.clear();
        self.rows.clear();
        self.points.clear();
        self.limits.clear();
        self.vfree.resize_with(bodies.len(), Vec::new);
        self.xi.resize_with(bodies.len(), Vec::new);
        for ((b, vfree), xi) in bodies.iter().zip(&mut self.vfree).zip(&mut self.xi) {
            vfree.clear();
            vfree.extend_from_slice(b.v);
            xi.clear();
            xi.resize(b.v.len(), 0.0);
        }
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
            let dof = b.tree.nroot + l.joint;
            let sign = if l.upper { -1.0 } else { 1.0 };
            let side = self.limit_side(b, l.robot, dof, sign);
            let rhs_wo_bias = l.dist.max(0.0) * inv_h;
            let bias = (p.limit.erp_inv_dt * l.dist).clamp(-p.max_corrective_velocity, 0.0);
            let row = self.push_row([Some(side), None], rhs_wo_bias + bias, rhs_wo_bias, l.warm);
            self.limits.push((row, p.limit.cfm_factor));
        }
    }

    /// J v of a row at the current impulses.
    fn velocity(&self, row: &Row) -> f64 {
        let mut v = 0.0;
        for s in row.sides.iter().flatten() {
            v += s.jv + dot(&self.yt[s.off..s.off + s.len], &self.xi[s.robot][..s.len]);
        }
        v
    }

    fn apply(&mut self, row: usize, dl: f64) {
        if dl == 0.0 {
            return;
        }
        for s in self.rows[row].sides.iter().flatten() {
            let xi = &mut self.xi[s.robot][..s.len];
            for (x, y) in xi.iter_mut().zip(&self.yd[s.off..s.off + s.len]) {
                *x += y * dl;
            }
        }
    }

    /// v = v_free + L⁻¹ ξ for every body.
    fn write_velocities(&self, bodies: &mut [Body<'_>]) {
        if self.rows.is_empty() {
            return; // ξ = 0: v is the free velocity
        }
        for ((b, vfree), xi) in bodies.iter_mut().zip(&self.vfree).zip(&self.xi) {
            b.v.copy_from_slice(xi);
            b.factor.forward_substitute(&b.tree.anc, b.v);
            for (v, f) in b.v.iter_mut().zip(vfree) {
                *v += f;
            }
        }
    }

    fn unilateral(&mut self, r: usize, cfm: f64, bias: bool) {
        let row = self.rows[r];
        let rhs = if bias { row.rhs } else { row.rhs_wo_bias };
        let dvel = self.velocity(&row) + rhs;
        let new = (cfm * (row.lambda - row.inv_a * dvel)).max(0.0);
        self.rows[r].lambda = new;
        self.apply(r, new - row.lambda);
    }

    fn sweep(&mut self, bias: bool) {
        for i in 0..self.limits.len() {
            let (r, cfm) = self.limits[i];
            self.unilateral(r, cfm, bias);
        }
        for i in 0..self.points.len() {
            let pr = self.points[i];
            self.unilateral(pr.rows[0], pr.cfm, bias);
            let limit = pr.mu * self.rows[pr.rows[0]].lambda;
            let (r1, r2) = (self.rows[pr.rows[1]], self.rows[pr.rows[2]]);
            let mut l1 = r1.lambda - r1.inv_a * self.velocity(&r1);
            let mut l2 = r2.lambda - r2.inv_a * self.velocity(&r2);
            let norm = (l1 * l1 + l2 * l2).sqrt();
            if norm > limit {
                let s = if norm > 0.0 { limit / norm } else { 0.0 };
                l1 *= s;
                l2 *= s;
            }
            self.rows[pr.rows[1]].lambda = l1;
            self.rows[pr.rows[2]].lambda = l2;
            self.apply(pr.rows[1], l1 - r1.lambda);
            self.apply(pr.rows[2], l2 - r2.lambda);
        }
    }

    /// Applies the warm-start impulses, runs the biased PGS sweeps and writes the bodies'
    /// velocities (those the positions are integrated with).
    pub(crate) fn solve(&mut self, bodies: &mut [Body<'_>], p: &SolveParams) {
        for r in 0..self.rows.len() {
            let l = self.rows[r].lambda;
            self.apply(r, l);
        }
        for _ in 0..p.iterations {
            self.sweep(true);
        }
        self.write_velocities(bodies);
    }

    /// Sweeps without the position bias (after the positions were integrated) and writes the
    /// end-of-step velocities.
    pub(crate) fn stabilize(&mut self, bodies: &mut [Body<'_>], p: &SolveParams) {
        for _ in 0..p.stabilization {
            self.sweep(false);
        }
        self.write_velocities(bodies);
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
