//! Joint-space dynamics of one robot: the mass matrix by the composite-rigid-body algorithm,
//! its no-fill sparse L^T D L factorization over the DoF parent array, and bias forces by
//! recursive Newton–Euler (Featherstone, *Rigid Body Dynamics Algorithms*, ch. 5–6).
//!
//! Matrices are dense row-major `nv × nv` buffers of which only the entries (i, j) with j an
//! ancestor-or-self DoF of i are touched: for a tree those are the only non-zeros of M and of
//! its factor, so nothing fills in and the work is O(Σ depth²) instead of O(nv³).

// Index loops mirror the textbook algorithms (and index several arrays at once).
#![allow(clippy::needless_range_loop)]

use nalgebra::Vector3;

use super::spatial::{Force, Inertia, Motion};
use super::tree::{Kinematics, Tree};

/// The joint-space mass matrix M(q) into `m` (row-major, symmetric, ancestor entries only;
/// the other entries are zeroed).
pub(crate) fn crba(tree: &Tree, kin: &Kinematics, composite: &mut Vec<Inertia>, m: &mut [f64]) {
    let nv = tree.nv;
    m.fill(0.0);
    composite.clear();
    composite.extend_from_slice(&kin.inertia);
    // Children come after their parents in joint order: a reverse sweep sums subtrees.
    for (parent, child, _, _) in tree.joints.iter().rev() {
        let c = composite[*child];
        composite[*parent].add_assign(&c);
    }
    for i in 0..nv {
        let f = composite[tree.dof_link[i]].mul(&kin.s[i]);
        m[i * nv + i] = kin.s[i].dot(&f);
        let mut j = tree.dof_parent[i];
        while let Some(jj) = j {
            let v = kin.s[jj].dot(&f);
            m[i * nv + jj] = v;
            m[jj * nv + i] = v;
            j = tree.dof_parent[jj];
        }
    }
}

/// The strict ancestors of every DoF, nearest first, flattened (what the factorization walks;
/// a flat list avoids chasing `Option` parent links in the inner loops).
#[derive(Clone, Debug, Default)]
pub(crate) struct Ancestors {
    off: Vec<usize>,
    flat: Vec<usize>,
}

impl Ancestors {
    pub(crate) fn new(parent: &[Option<usize>]) -> Ancestors {
        let mut off = vec![0];
        let mut flat = Vec::new();
        for p in parent {
            let mut j = *p;
            while let Some(jj) = j {
                flat.push(jj);
                j = parent[jj];
            }
            off.push(flat.len());
        }
        Ancestors { off, flat }
    }

    /// Number of DoFs.
    pub(crate) fn len(&self) -> usize {
        self.off.len() - 1
    }

    /// The ancestors of DoF `i`, nearest first.
    pub(crate) fn of(&self, i: usize) -> &[usize] {
        &self.flat[self.off[i]..self.off[i + 1]]
    }
}

/// In-place L^T D L factorization (M = Lᵀ D L, L unit lower triangular with the sparsity of
/// the DoF tree): afterwards `m[k][k]` = D_k and `m[k][i]` = L_ki for i an ancestor of k.
/// Returns false if a pivot is not positive (M not positive definite).
pub(crate) fn ltdl(anc: &Ancestors, m: &mut [f64]) -> bool {
    let nv = anc.len();
    for k in (0..nv).rev() {
        let d = m[k * nv + k];
        if !(d > 0.0 && d.is_finite()) {
            return false;
        }
        let ak = anc.of(k);
        for (n, &i) in ak.iter().enumerate() {
            let a = m[k * nv + i] / d;
            // Row i over i itself and its ancestors, which are the rest of k's ancestor list.
            for &j in &ak[n..] {
                m[i * nv + j] -= a * m[k * nv + j];
            }
            m[k * nv + i] = a;
        }
    }
    true
}

/// Solves M x = b in place (`x` holds b on entry) with the factor from [`ltdl`].
pub(crate) fn ltdl_solve(anc: &Ancestors, m: &[f64], x: &mut [f64]) {
    let nv = anc.len();
    // Lᵀ y = b (a sparse b, e.g. a contact Jacobian, only touches its path to the root)
    for i in (0..nv).rev() {
        let xi = x[i];
        if xi == 0.0 {
            continue;
        }
        let row = &m[i * nv..(i + 1) * nv];
        for &j in anc.of(i) {
            x[j] -= row[j] * xi;
        }
    }
    // D z = y
    for i in 0..nv {
        x[i] /= m[i * nv + i];
    }
    // L x = z
    for i in 0..nv {
        let row = &m[i * nv..(i + 1) * nv];
        let mut acc = x[i];
        for &j in anc.of(i) {
            acc -= row[j] * x[j];
        }
        x[i] = acc;
    }
}

/// [`ltdl_solve`] for `K` right-hand sides at once (`x[i][c]`: entry i of column c); sharing
/// the index walks between the columns is what makes the per-contact-point solves cheap.
pub(crate) fn ltdl_solve_k<const K: usize>(anc: &Ancestors, m: &[f64], x: &mut [[f64; K]]) {
    let nv = anc.len();
    for i in (0..nv).rev() {
        let xi = x[i];
        if xi.iter().all(|v| *v == 0.0) {
            continue;
        }
        let row = &m[i * nv..(i + 1) * nv];
        for &j in anc.of(i) {
            let l = row[j];
            for c in 0..K {
                x[j][c] -= l * xi[c];
            }
        }
    }
    for i in 0..nv {
        let d = m[i * nv + i];
        for c in 0..K {
            x[i][c] /= d;
        }
    }
    for i in 0..nv {
        let row = &m[i * nv..(i + 1) * nv];
        let mut acc = x[i];
        for &j in anc.of(i) {
            let l = row[j];
            for c in 0..K {
                acc[c] -= l * x[j][c];
            }
        }
        x[i] = acc;
    }
}

/// Per-link workspaces of [`rnea`].
#[derive(Clone, Debug, Default)]
pub(crate) struct RneaWork {
    acc: Vec<Motion>,
    force: Vec<Force>,
}

/// Inverse dynamics by recursive Newton–Euler: the generalized force that produces `qdd` at
/// velocity `v` under gravity `g`, with `kin.vel` already filled for `v`. With `qdd = None`
/// this is the bias force c(q, v) (Coriolis, centrifugal, gravity).
pub(crate) fn rnea(
    tree: &Tree,
    kin: &Kinematics,
    v: &[f64],
    qdd: Option<&[f64]>,
    g: &Vector3<f64>,
    work: &mut RneaWork,
    tau: &mut [f64],
) {
    let n = tree.nlinks();
    let RneaWork { acc, force } = work;
    acc.resize(n, Motion::ZERO);
    force.resize(n, Force::ZERO);
    let dd = |i: usize| qdd.map_or(0.0, |a| a[i]);
    // Gravity as a fictitious upward acceleration of the base.
    let mut a0 = Motion {
        w: Vector3::zeros(),
        v: -g,
    };
    if tree.nroot == 6 {
        for k in 0..6 {
            a0 = a0.add(&kin.s[k].scaled(dd(k)));
        }
        // The rotation axes ride on the translating frame: Ṡ ω = (0, v_lin) ×m (S ω).
        let lin = Motion {
            w: Vector3::zeros(),
            v: Vector3::new(v[0], v[1], v[2]),
        };
        let mut rot = Motion::ZERO;
        for k in 3..6 {
            rot = rot.add(&kin.s[k].scaled(v[k]));
        }
        a0 = a0.add(&lin.cross_motion(&rot));
    }
    acc[0] = a0;
    for (j, (parent, child, _, _)) in tree.joints.iter().enumerate() {
        let d = tree.nroot + j;
        let sq = kin.s[d].scaled(v[d]);
        acc[*child] = acc[*parent]
            .add(&kin.s[d].scaled(dd(d)))
            .add(&kin.vel[*parent].cross_motion(&sq));
    }
    for l in 0..n {
        let iv = kin.inertia[l].mul(&kin.vel[l]);
        let mut f = kin.inertia[l].mul(&acc[l]);
        f.add_assign(&kin.vel[l].cross_force(&iv));
        force[l] = f;
    }
    for (j, (parent, child, _, _)) in tree.joints.iter().enumerate().rev() {
        tau[tree.nroot + j] = kin.s[tree.nroot + j].dot(&force[*child]);
        let fc = force[*child];
        force[*parent].add_assign(&fc);
    }
    for k in 0..tree.nroot {
        tau[k] = kin.s[k].dot(&force[0]);
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    /// A random tree-sparse SPD matrix: M = Lᵀ D L from a random factor.
    #[test]
    fn ltdl_factor_and_solve_invert_a_tree_sparse_matrix() {
        // Tree: 0 ← 1 ← 2, 0 ← 3 ← 4.
        let parent = [None, Some(0), Some(1), Some(0), Some(3)];
        let nv = parent.len();
        let mut l = nalgebra::DMatrix::<f64>::identity(nv, nv);
        let vals = [0.3, -0.7, 0.2, 0.9, -0.4, 0.5, 0.1];
        let mut k = 0;
        for i in 0..nv {
            let mut j = parent[i];
            while let Some(jj) = j {
                l[(i, jj)] = vals[k % vals.len()];
                k += 1;
                j = parent[jj];
            }
        }
        let d = nalgebra::DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![
            2.0, 1.5, 0.7, 3.0, 1.1,
        ]));
        let m = l.transpose() * &d * &l;
        let mut buf: Vec<f64> = (0..nv * nv).map(|i| m[(i / nv, i % nv)]).collect();
        let anc = Ancestors::new(&parent);
        assert!(ltdl(&anc, &mut buf));
        for i in 0..nv {
            assert!((buf[i * nv + i] - d[(i, i)]).abs() < 1e-12);
        }
        let b = nalgebra::DVector::from_vec(vec![1.0, -2.0, 0.5, 3.0, -1.0]);
        let mut x: Vec<f64> = b.iter().copied().collect();
        ltdl_solve(&anc, &buf, &mut x);
        let mut x3: Vec<[f64; 3]> = b.iter().map(|&v| [v, 2.0 * v, 0.0]).collect();
        ltdl_solve_k(&anc, &buf, &mut x3);
        for (a, c) in x.iter().zip(&x3) {
            assert!((a - c[0]).abs() < 1e-14 && (2.0 * a - c[1]).abs() < 1e-13 && c[2] == 0.0);
        }
        let r = &m * nalgebra::DVector::from_vec(x) - b;
        assert!(r.norm() < 1e-12, "residual {r}");
    }
}
