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
use super::tree::{Ancestors, Kinematics, Tree};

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

/// The factor of [`ltdl`] gathered for fast solves: the L entries of each row in the order of
/// its ancestor list, and the inverse pivots (the solves then stream through flat arrays).
#[derive(Clone, Debug, Default)]
pub(crate) struct Factor {
    l: Vec<f64>,
    dinv: Vec<f64>,
}

impl Factor {
    /// Gathers the factor from the in-place result of [`ltdl`].
    pub(crate) fn gather(&mut self, anc: &Ancestors, m: &[f64]) {
        let nv = anc.len();
        self.l.clear();
        self.dinv.clear();
        for i in 0..nv {
            let row = &m[i * nv..(i + 1) * nv];
            self.l.extend(anc.of(i).iter().map(|&j| row[j]));
            self.dinv.push(1.0 / row[i]);
        }
    }

    /// The inverse pivot 1 / D_i.
    pub(crate) fn dinv(&self, i: usize) -> f64 {
        self.dinv[i]
    }

    /// Lᵀ Y = B in place for `N` right-hand sides stored per DoF (`x[i][k]`: DoF i of column
    /// k), when B is non-zero only on DoF `first` and its ancestors (a constraint on one link:
    /// its Jacobian lives on the link's path to the root). Y stays on that path, so only the
    /// path is visited. With Y, M⁻¹ B = L⁻¹ D⁻¹ Y and Bᵀ M⁻¹ B = Yᵀ D⁻¹ Y.
    pub(crate) fn back_substitute_path<const N: usize>(
        &self,
        anc: &Ancestors,
        first: usize,
        x: &mut [[f64; N]],
    ) {
        // The path in descending order (ancestors have lower indices): y_i is final once all
        // of i's descendants on the path were visited.
        for i in std::iter::once(first).chain(anc.of(first).iter().copied()) {
            let yi = x[i];
            let (a, b) = (anc.off[i], anc.off[i + 1]);
            for (l, &j) in self.l[a..b].iter().zip(&anc.flat[a..b]) {
                for k in 0..N {
                    x[j][k] -= l * yi[k];
                }
            }
        }
    }

    /// L x = z in place over every DoF (the last step of a solve).
    pub(crate) fn forward_substitute(&self, anc: &Ancestors, x: &mut [f64]) {
        for i in 0..anc.len() {
            let (a, b) = (anc.off[i], anc.off[i + 1]);
            let mut acc = x[i];
            for (l, &j) in self.l[a..b].iter().zip(&anc.flat[a..b]) {
                acc -= l * x[j];
            }
            x[i] = acc;
        }
    }

    /// Solves M x = b in place (`x` holds b on entry).
    pub(crate) fn solve(&self, anc: &Ancestors, x: &mut [f64]) {
        let nv = anc.len();
        // Lᵀ y = b (a sparse b, e.g. a unit vector, only touches its path to the root)
        for i in (0..nv).rev() {
            let xi = x[i];
            if xi == 0.0 {
                continue;
            }
            let (a, b) = (anc.off[i], anc.off[i + 1]);
            for (l, &j) in self.l[a..b].iter().zip(&anc.flat[a..b]) {
                x[j] -= l * xi;
            }
        }
        // D z = y
        for (v, d) in x.iter_mut().zip(&self.dinv) {
            *v *= d;
        }
        // L x = z
        self.forward_substitute(anc, x);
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
    fn ltdl_factor_solve_and_path_solves_match_dense_solves() {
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
        let mut f = Factor::default();
        f.gather(&anc, &buf);
        f.solve(&anc, &mut x);
        let r = &m * nalgebra::DVector::from_vec(x) - b;
        assert!(r.norm() < 1e-12, "residual {r}");
        // Path solves: right-hand sides on one DoF's path to the root, checked against the
        // dense solve by nalgebra's Cholesky (back substitution on the path, D, forward).
        let chol = m.clone().cholesky().unwrap();
        for first in 0..nv {
            let mut path = vec![first];
            let mut j = parent[first];
            while let Some(jj) = j {
                path.push(jj);
                j = parent[jj];
            }
            let mut x = vec![[0.0; 2]; nv];
            for (n, &i) in path.iter().enumerate() {
                x[i] = [1.0 + n as f64, -0.5 * n as f64 + 0.25];
            }
            let cols: Vec<_> = (0..2)
                .map(|k| chol.solve(&nalgebra::DVector::from_fn(nv, |i, _| x[i][k])))
                .collect();
            f.back_substitute_path(&anc, first, &mut x);
            for (i, xi) in x.iter().enumerate() {
                assert!(
                    path.contains(&i) || xi == &[0.0; 2],
                    "fill off the path at {i}"
                );
            }
            for k in 0..2 {
                let mut col: Vec<f64> = (0..nv).map(|i| x[i][k] * f.dinv(i)).collect();
                f.forward_substitute(&anc, &mut col);
                let e = (0..nv)
                    .map(|i| (col[i] - cols[k][i]).abs())
                    .fold(0.0, f64::max);
                assert!(e < 1e-12, "path solve of DoF {first}, column {k}: {e}");
            }
        }
    }
}
