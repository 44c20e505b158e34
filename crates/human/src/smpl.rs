//! SMPL-format model files (`.npz` with `v_template`, `shapedirs`, `posedirs`,
//! `J_regressor`, `weights`, `kintree_table`, `f`): loading (SMPL, and the body subset of
//! SMPL-H / SMPL-X) and writing in the same key layout.
//!
//! Model files are licence-restricted: users bring their own (convert the official pkl
//! once to npz with dense `J_regressor`).

use crate::error::{HumanError, Result};
use crate::lbs::LbsModel;
use crate::npz::{NpzIn, NpzOut, check_shape};
use crate::skeleton::{NUM_JOINTS, NUM_POSED_JOINTS, PARENTS};
use nalgebra::Vector3;
use ndarray::ArrayD;
use std::path::Path;

/// Which model family a file holds (read from the joint count).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ModelKind {
    /// SMPL, 24 joints.
    Smpl,
    /// SMPL-H, 52 joints (body subset used: 22 joints).
    SmplH,
    /// SMPL-X, 55 joints (body subset used: 22 joints).
    SmplX,
}

impl ModelKind {
    fn from_joints(n: usize) -> Option<Self> {
        match n {
            24 => Some(Self::Smpl),
            52 => Some(Self::SmplH),
            55 => Some(Self::SmplX),
            _ => None,
        }
    }
}

/// Weights below this are dropped from the sparse weight and regressor tables.
const SPARSE_EPS: f64 = 1e-12;

/// Loads an SMPL-format npz. `num_betas` limits the shape components used (default: all for
/// SMPL, 10 for SMPL-H/X whose shapedirs also hold expression components).
///
/// For SMPL-H/X the body subset is kept: joints 0..=21 (same semantics and parents as
/// SMPL), hand/face joints folded into their nearest body ancestor (wrist or head), and
/// only the body joints' pose blend shapes. This is exact for zero hand and face poses.
pub fn load_smpl_npz(path: &Path, num_betas: Option<usize>) -> Result<(LbsModel, ModelKind)> {
    let mut z = NpzIn::open(path)?;
    let vt = z.f64_shaped("v_template", &[None, Some(3)])?;
    let nv = vt.shape()[0];
    let kin = z.f64("kintree_table")?;
    if kin.ndim() != 2 || kin.shape()[0] != 2 {
        return Err(bad(
            path,
            "kintree_table",
            format!("expected shape (2, J), found {:?}", kin.shape()),
        ));
    }
    let nj = kin.shape()[1];
    let kind = ModelKind::from_joints(nj).ok_or_else(|| {
        bad(
            path,
            "kintree_table",
            format!("{nj} joints: expected 24 (SMPL), 52 (SMPL-H) or 55 (SMPL-X)"),
        )
    })?;
    let full_parents = parents_from_kintree(path, &kin)?;
    let keep = if kind == ModelKind::Smpl {
        NUM_JOINTS
    } else {
        NUM_POSED_JOINTS
    };
    if full_parents[..keep] != PARENTS[..keep] {
        return Err(bad(
            path,
            "kintree_table",
            format!("parents {:?} differ from SMPL's", &full_parents[..keep]),
        ));
    }
    let fold = fold_map(&full_parents, keep);
    let sd = z.f64("shapedirs")?;
    if sd.ndim() != 3 || sd.shape()[0] != nv || sd.shape()[1] != 3 {
        return Err(bad(
            path,
            "shapedirs",
            format!("expected shape ({nv}, 3, K), found {:?}", sd.shape()),
        ));
    }
    let default_k = if kind == ModelKind::Smpl {
        sd.shape()[2]
    } else {
        10
    };
    let k = num_betas.unwrap_or(default_k).min(sd.shape()[2]);
    let pd = z.f64_shaped("posedirs", &[Some(nv), Some(3), Some(9 * (nj - 1))])?;
    let jr = z.f64_shaped("J_regressor", &[Some(nj), Some(nv)])?;
    let w = z.f64_shaped("weights", &[Some(nv), Some(nj)])?;
    let f = z.f64_shaped("f", &[None, Some(3)])?;
    let model = LbsModel {
        v_template: rows3(&vt),
        shapedirs: take_last(&sd, k),
        num_betas: k,
        posedirs: posedirs_subset(&pd, keep),
        j_regressor: (0..keep).map(|j| sparse_row(&jr, j)).collect(),
        weights: fold_weights(&w, &fold),
        parents: full_parents[..keep].to_vec(),
        faces: faces(path, &f, nv)?,
    };
    model.validate(&path.display().to_string())?;
    Ok((model, kind))
}

/// Writes `model` in the SMPL npz key layout (dense `J_regressor` and `weights`, `J` rest
/// joints, root parent 4294967295 as in the official files).
pub fn write_smpl_npz(model: &LbsModel, path: &Path) -> Result<()> {
    let (nv, nj, k) = (model.num_vertices(), model.num_joints(), model.num_betas);
    let mut out = NpzOut::new();
    out.f64("v_template", &[nv, 3], flat3(&model.v_template))?;
    out.f64("shapedirs", &[nv, 3, k], model.shapedirs.clone())?;
    let p = 9 * (nj - 1);
    let zeros;
    let pd = match &model.posedirs {
        Some(pd) => pd,
        None => {
            zeros = vec![0.0; nv * 3 * p];
            &zeros
        }
    };
    out.f32("posedirs", &[nv, 3, p], pd)?;
    let mut jr = vec![0.0; nj * nv];
    for (j, row) in model.j_regressor.iter().enumerate() {
        for &(v, w) in row {
            jr[j * nv + v as usize] = w;
        }
    }
    out.f64("J_regressor", &[nj, nv], jr)?;
    let mut w = vec![0.0; nv * nj];
    for (v, ws) in model.weights.iter().enumerate() {
        for &(j, x) in ws {
            w[v * nj + j as usize] = x;
        }
    }
    out.f64("weights", &[nv, nj], w)?;
    let mut kin: Vec<i64> = model
        .parents
        .iter()
        .map(|&p| if p < 0 { 4294967295 } else { p as i64 })
        .collect();
    kin.extend(0..nj as i64);
    out.i64("kintree_table", &[2, nj], kin)?;
    let f: Vec<i64> = model.faces.iter().flatten().map(|&i| i as i64).collect();
    out.i64("f", &[model.faces.len(), 3], f)?;
    out.f64("J", &[nj, 3], flat3(&model.shape(&[]).joints))?;
    out.write(path)
}

fn bad(path: &Path, key: &str, message: String) -> HumanError {
    HumanError::BadArray {
        path: path.to_path_buf(),
        key: key.to_string(),
        message,
    }
}

fn parents_from_kintree(path: &Path, kin: &ArrayD<f64>) -> Result<Vec<i32>> {
    let nj = kin.shape()[1];
    (0..nj)
        .map(|j| {
            let p = kin[[0, j]];
            if j == 0 {
                Ok(-1)
            } else if p >= 0.0 && (p as usize) < j && p.fract() == 0.0 {
                Ok(p as i32)
            } else {
                Err(bad(
                    path,
                    "kintree_table",
                    format!("joint {j} has invalid parent {p}"),
                ))
            }
        })
        .collect()
}

/// Maps every joint to itself (if kept) or to its nearest kept ancestor.
fn fold_map(parents: &[i32], keep: usize) -> Vec<usize> {
    (0..parents.len())
        .map(|mut j| {
            while j >= keep {
                j = parents[j] as usize;
            }
            j
        })
        .collect()
}

fn rows3(a: &ArrayD<f64>) -> Vec<Vector3<f64>> {
    (0..a.shape()[0])
        .map(|i| Vector3::new(a[[i, 0]], a[[i, 1]], a[[i, 2]]))
        .collect()
}

fn flat3(v: &[Vector3<f64>]) -> Vec<f64> {
    v.iter().flat_map(|p| [p.x, p.y, p.z]).collect()
}

fn take_last(a: &ArrayD<f64>, k: usize) -> Vec<f64> {
    let (nv, kk) = (a.shape()[0], a.shape()[2]);
    let mut out = Vec::with_capacity(nv * 3 * k);
    for v in 0..nv {
        for c in 0..3 {
            out.extend((0..k.min(kk)).map(|i| a[[v, c, i]]));
        }
    }
    out
}

fn posedirs_subset(a: &ArrayD<f64>, keep: usize) -> Option<Vec<f64>> {
    let p = 9 * (keep - 1);
    let v = take_last(a, p);
    v.iter().any(|x| *x != 0.0).then_some(v)
}

fn sparse_row(jr: &ArrayD<f64>, j: usize) -> Vec<(u32, f64)> {
    (0..jr.shape()[1])
        .filter_map(|v| {
            let w = jr[[j, v]];
            (w.abs() > SPARSE_EPS).then_some((v as u32, w))
        })
        .collect()
}

fn fold_weights(w: &ArrayD<f64>, fold: &[usize]) -> Vec<Vec<(u32, f64)>> {
    let keep = fold.iter().copied().max().map_or(0, |m| m + 1);
    (0..w.shape()[0])
        .map(|v| {
            let mut acc = vec![0.0; keep];
            for (j, &to) in fold.iter().enumerate() {
                acc[to] += w[[v, j]];
            }
            acc.iter()
                .enumerate()
                .filter(|(_, x)| x.abs() > SPARSE_EPS)
                .map(|(j, &x)| (j as u32, x))
                .collect()
        })
        .collect()
}

fn faces(path: &Path, f: &ArrayD<f64>, nv: usize) -> Result<Vec<[u32; 3]>> {
    check_shape(path, "f", f.shape(), &[None, Some(3)])?;
    (0..f.shape()[0])
        .map(|i| {
            let mut tri = [0u32; 3];
            for c in 0..3 {
                let x = f[[i, c]];
                if x < 0.0 || x >= nv as f64 || x.fract() != 0.0 {
                    return Err(bad(
                        path,
                        "f",
                        format!("face {i} has vertex index {x} outside 0..{nv}"),
                    ));
                }
                tri[c] = x as u32;
            }
            Ok(tri)
        })
        .collect()
}
