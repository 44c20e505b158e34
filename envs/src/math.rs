//! Frame helpers: heading (yaw-only) frames, projected gravity, rotation errors, 6-D rotations.
//!
//! In-memory rotations are nalgebra `UnitQuaternion<f64>` (stored i, j, k, w). World z-up.

use nalgebra::{UnitQuaternion, Vector3};

/// Heading angle of a rotation: the yaw of its rotated x axis, `atan2(x'.y, x'.x)` (HOVER's
/// `calc_heading`).
pub fn heading(q: &UnitQuaternion<f64>) -> f64 {
    let x = q * Vector3::x();
    x.y.atan2(x.x)
}

/// The inverse of the heading-only rotation of `q` (maps world vectors into the heading frame).
pub fn heading_inv(q: &UnitQuaternion<f64>) -> UnitQuaternion<f64> {
    UnitQuaternion::from_axis_angle(&Vector3::z_axis(), -heading(q))
}

/// Gravity direction `(0, 0, −1)` expressed in the frame of `q`.
pub fn projected_gravity(q: &UnitQuaternion<f64>) -> Vector3<f64> {
    q.inverse_transform_vector(&Vector3::new(0.0, 0.0, -1.0))
}

/// Angle of the relative rotation `a⁻¹ b` in `[0, π]` (IsaacLab `quat_error_magnitude`).
pub fn rotation_error(a: &UnitQuaternion<f64>, b: &UnitQuaternion<f64>) -> f64 {
    a.angle_to(b)
}

/// The first two columns of the rotation matrix, row-major `[m00, m01, m10, m11, m20, m21]`
/// (BeyondMimic's and HOVER's 6-D rotation encoding).
pub fn rot6d(q: &UnitQuaternion<f64>) -> [f64; 6] {
    let m = q.to_rotation_matrix();
    let m = m.matrix();
    [
        m[(0, 0)],
        m[(0, 1)],
        m[(1, 0)],
        m[(1, 1)],
        m[(2, 0)],
        m[(2, 1)],
    ]
}

/// World angular velocity that turns `q0` into `q1` in `dt` seconds: `log(q1 q0⁻¹) / dt`.
pub fn angular_velocity(
    q0: &UnitQuaternion<f64>,
    q1: &UnitQuaternion<f64>,
    dt: f64,
) -> Vector3<f64> {
    (q1 * q0.inverse()).scaled_axis() / dt
}

/// The yaw-only part of `q` (IsaacLab `yaw_quat`: the z angle of the ZYX Euler decomposition).
pub fn yaw_quat(q: &UnitQuaternion<f64>) -> UnitQuaternion<f64> {
    let (_, _, yaw) = q.euler_angles();
    UnitQuaternion::from_axis_angle(&Vector3::z_axis(), yaw)
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn heading_ignores_roll_and_pitch() {
        let q = UnitQuaternion::from_euler_angles(0.3, -0.2, 1.1);
        // x' = R x has yaw close to, but not exactly, 1.1 under roll/pitch; a pure yaw is exact.
        let pure = UnitQuaternion::from_euler_angles(0.0, 0.0, 1.1);
        assert_relative_eq!(heading(&pure), 1.1, epsilon = 1e-12);
        let h = heading(&q);
        let back = heading_inv(&q) * (q * Vector3::x());
        assert_relative_eq!(back.y, 0.0, epsilon = 1e-12);
        assert!(back.x > 0.0 && h.is_finite());
    }

    #[test]
    fn projected_gravity_upright_and_tilted() {
        let g = projected_gravity(&UnitQuaternion::identity());
        assert_relative_eq!(g, Vector3::new(0.0, 0.0, -1.0));
        // pitched forward by 90°: gravity points along +x of the body frame.
        let q = UnitQuaternion::from_euler_angles(0.0, std::f64::consts::FRAC_PI_2, 0.0);
        assert_relative_eq!(
            projected_gravity(&q),
            Vector3::new(1.0, 0.0, 0.0),
            epsilon = 1e-12
        );
    }

    #[test]
    fn rot6d_of_a_yaw() {
        let q = UnitQuaternion::from_euler_angles(0.0, 0.0, std::f64::consts::FRAC_PI_2);
        let r = rot6d(&q);
        let want = [0.0, -1.0, 1.0, 0.0, 0.0, 0.0];
        for (a, b) in r.iter().zip(want) {
            assert_relative_eq!(*a, b, epsilon = 1e-12);
        }
        assert_relative_eq!(
            rotation_error(&UnitQuaternion::identity(), &q),
            std::f64::consts::FRAC_PI_2,
            epsilon = 1e-12
        );
    }

    #[test]
    fn angular_velocity_recovers_a_constant_rate() {
        let w = Vector3::new(0.2, -0.5, 1.0);
        let q0 = UnitQuaternion::from_euler_angles(0.1, 0.2, 0.3);
        let q1 = UnitQuaternion::from_scaled_axis(w * 0.02) * q0;
        assert_relative_eq!(angular_velocity(&q0, &q1, 0.02), w, epsilon = 1e-9);
    }
}
