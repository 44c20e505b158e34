//! Rotation helpers on axis-angle vectors (the SMPL pose representation).
//!
//! In-memory quaternions are nalgebra's `UnitQuaternion` (constructed `w, i, j, k`);
//! files store quaternions `w, x, y, z`.

use nalgebra::{Matrix3, Rotation3, UnitQuaternion, Vector3};

/// Rodrigues' formula: the rotation matrix of axis-angle `v` (angle = |v|).
pub fn rodrigues(v: &Vector3<f64>) -> Matrix3<f64> {
    let angle = v.norm();
    if angle < 1e-12 {
        return Matrix3::identity() + skew(v);
    }
    let k = skew(&(v / angle));
    Matrix3::identity() + k * angle.sin() + k * k * (1.0 - angle.cos())
}

/// The skew-symmetric cross-product matrix `[v]×`.
pub fn skew(v: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -v.z, v.y, v.z, 0.0, -v.x, -v.y, v.x, 0.0)
}

/// Axis-angle vector of a rotation matrix (angle in `[0, π]`).
pub fn axis_angle(m: &Matrix3<f64>) -> Vector3<f64> {
    Rotation3::from_matrix(m).scaled_axis()
}

/// Axis-angle → unit quaternion.
pub fn quat(v: &Vector3<f64>) -> UnitQuaternion<f64> {
    UnitQuaternion::from_scaled_axis(*v)
}

/// Spherical interpolation between two axis-angle rotations along the shortest arc.
pub fn slerp(a: &Vector3<f64>, b: &Vector3<f64>, t: f64) -> Vector3<f64> {
    let qa = quat(a);
    let mut qb = quat(b);
    if qa.coords.dot(&qb.coords) < 0.0 {
        qb = UnitQuaternion::new_unchecked(-qb.into_inner());
    }
    match qa.try_slerp(&qb, t, 1e-12) {
        Some(q) => q.scaled_axis(),
        None => qa.scaled_axis(),
    }
}

/// Rotation about world/body axis `axis` (unit) by `angle` radians, as a matrix.
pub fn about(axis: Vector3<f64>, angle: f64) -> Matrix3<f64> {
    rodrigues(&(axis * angle))
}
