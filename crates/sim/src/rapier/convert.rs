//! Conversions between the crate's f64 nalgebra types and rapier's f32 glam types.

use nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion, Vector3};
use rapier3d::math::{Pose, Rotation, Vector};

/// nalgebra f64 vector → rapier vector.
pub(crate) fn vec_to_rapier(v: &Vector3<f64>) -> Vector {
    Vector::new(v.x as f32, v.y as f32, v.z as f32)
}

/// rapier vector → nalgebra f64 vector.
pub(crate) fn vec_from_rapier(v: Vector) -> Vector3<f64> {
    Vector3::new(v.x as f64, v.y as f64, v.z as f64)
}

/// nalgebra f64 rotation → rapier rotation (renormalized in f32).
pub(crate) fn rot_to_rapier(q: &UnitQuaternion<f64>) -> Rotation {
    let q = q.quaternion();
    Rotation::from_xyzw(q.i as f32, q.j as f32, q.k as f32, q.w as f32).normalize()
}

/// rapier rotation → nalgebra f64 rotation.
pub(crate) fn rot_from_rapier(q: Rotation) -> UnitQuaternion<f64> {
    UnitQuaternion::new_normalize(Quaternion::new(
        q.w as f64, q.x as f64, q.y as f64, q.z as f64,
    ))
}

/// nalgebra f64 isometry → rapier pose.
pub(crate) fn pose_to_rapier(p: &Isometry3<f64>) -> Pose {
    Pose::from_parts(
        vec_to_rapier(&p.translation.vector),
        rot_to_rapier(&p.rotation),
    )
}

/// rapier pose → nalgebra f64 isometry.
pub(crate) fn pose_from_rapier(p: &Pose) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::from(vec_from_rapier(p.translation)),
        rot_from_rapier(p.rotation),
    )
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn pose_round_trip_keeps_w_first_semantics() {
        let rot = UnitQuaternion::from_euler_angles(0.3, -0.2, 1.1);
        let p = Isometry3::from_parts(Translation3::new(1.0, -2.0, 0.5), rot);
        let back = pose_from_rapier(&pose_to_rapier(&p));
        assert!((back.translation.vector - p.translation.vector).norm() < 1e-6);
        assert!(back.rotation.angle_to(&p.rotation) < 1e-6);
        // Rotating x by 90 deg about z gives y in both libraries.
        let rz = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), std::f64::consts::FRAC_PI_2);
        let v = rot_to_rapier(&rz) * Vector::X;
        assert!((v - Vector::Y).length() < 1e-6);
    }
}
