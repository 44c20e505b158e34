//! Joint-space dynamics of one robot: the mass matrix by the composite-rigid-body algorithm,
//! its no-fill sparse L^T D L factorization over the DoF parent array, and bias forces by
//! recursive Newton–Euler (Featherstone, *Rigid Body Dynamics Algorithms*, ch. 5–6).
//!
//! Matrices are dense row-major `nv × nv` buffers of which only the entries (i, j) with j an
//! ancestor-or-self DoF of i are touched: for a tree those are the only non-zeros of M and of
//! its factor, so nothing fills in and the work is O(Σ depth²) instead of O(nv³).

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

/// In-place L^T D L factorization (M = Lᵀ D L, L unit lower triangular with the sparsity of
/// the DoF tree): afterwards `m[k][k]` = D_k and `m[k][i]` = L_ki for i an ancestor of k.
/// Returns false if a pivot is not positive (M not positive definite).
pub(crate) fn ltdl(parent: &[Option<usize>], m: &mut [f64]) -> bool {
    let nv = parent.len();
    for k in (0..nv).rev() {
        let d = m[k * nv + k];
        if !(d > 0.0 && d.is_finite()) {
            return false;
        }
        let mut i = parent[k];
        while let Some(ii) = i {
            let a = m[k * nv + ii] / d;
            let mut j = Some(ii);
            while let Some(jj) = j {
                m[ii * nv + jj] -= a * m[k * nv + jj];
                j = parent[jj];
            }
            m[k * nv + ii] = a;
            i = parent[ii];
        }
    }
    true
}

/// Solves M x = b in place (`x` holds b on entry) with the factor from [`ltdl`].
pub(crate) fn ltdl_solve(parent: &[Option<usize>], m: &[f64], x: &mut [f64]) {
    let nv = parent.len();
    // Lᵀ y = b
    for i in (0..nv).rev() {
        let xi = x[i];
        let mut j = parent[i];
        while let Some(jj) = j {
            x[jj] -= m[i * nv + jj] * xi;
            j = parent[jj];
        }
    }
    // D z = y
    for i in 0..nv {
        x[i] /= m[i * nv + i];
    }
    // L x = z
    for i in 0..nv {
        let mut acc = x[i];
        let mut j = parent[i];
        while let Some(jj) = j {
            acc -= m[i * nv + jj] * x[jj];
            j = parent[jj];
        }
        x[i] = acc;
    }
}

/// Inverse dynamics by recursive Newton–Euler: the generalized force that produces `qdd` at
/// velocity `v` under gravity `g`, with `kin.vel` already filled for `v`. With `qdd = None`
/// this is the bias force c(q, v) (Coriolis, centrifugal, gravity). `acc` and `force` are
/// per-link workspaces.
pub(crate) fn rnea(
    tree: &Tree,
    kin: &Kinematics,
    v: &[f64],
    qdd: Option<&[f64]>,
    g: &Vector3<f64>,
    acc: &mut Vec<Motion>,
    force: &mut Vec<Force>,
    tau: &mut [f64],
) {
    let n = tree.nlinks();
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
        assert!(ltdl(&parent, &mut buf));
        for i in 0..nv {
            assert!((buf[i * nv + i] - d[(i, i)]).abs() < 1e-12);
        }
        let b = nalgebra::DVector::from_vec(vec![1.0, -2.0, 0.5, 3.0, -1.0]);
        let mut x: Vec<f64> = b.iter().copied().collect();
        ltdl_solve(&parent, &buf, &mut x);
        let r = &m * nalgebra::DVector::from_vec(x) - b;
        assert!(r.norm() < 1e-12, "residual {r}");
    }
}
