//! SO(3) helpers for axis-angle parameters: exponential map and its right/left Jacobians.
//!
//! With `exp(φ + dφ) ≈ exp(φ)·exp(J_r(φ)·dφ) ≈ exp(J_l(φ)·dφ)·exp(φ)`, a gradient with respect
//! to a local (right) perturbation `δθ` of `R = exp(φ)` becomes `∂L/∂φ = J_r(φ)ᵀ ∂L/∂δθ`, and
//! one with respect to a world (left) perturbation becomes `J_l(φ)ᵀ ∂L/∂δθ`.

use nalgebra::{Matrix3, UnitQuaternion, Vector3};

pub use interplay_human::rotation::skew;

/// `exp([φ]×)` as a unit quaternion.
pub fn exp(phi: &Vector3<f64>) -> UnitQuaternion<f64> {
    UnitQuaternion::from_scaled_axis(*phi)
}

/// `(a, b)` with `J = I + a·[φ]× + b·[φ]×²` for the left Jacobian (`J_r` uses `−a`).
fn coefficients(phi: &Vector3<f64>) -> (f64, f64) {
    let t = phi.norm();
    if t < 1e-4 {
        // Taylor series: (1−cos t)/t² = 1/2 − t²/24, (t−sin t)/t³ = 1/6 − t²/120.
        (0.5 - t * t / 24.0, 1.0 / 6.0 - t * t / 120.0)
    } else {
        ((1.0 - t.cos()) / (t * t), (t - t.sin()) / (t * t * t))
    }
}

/// Right Jacobian `J_r(φ) = I − (1−cos θ)/θ² [φ]× + (θ−sin θ)/θ³ [φ]×²`.
pub fn right_jacobian(phi: &Vector3<f64>) -> Matrix3<f64> {
    let (a, b) = coefficients(phi);
    let k = skew(phi);
    Matrix3::identity() - k * a + k * k * b
}

/// Left Jacobian `J_l(φ) = I + (1−cos θ)/θ² [φ]× + (θ−sin θ)/θ³ [φ]×²` (`= J_r(−φ)`).
pub fn left_jacobian(phi: &Vector3<f64>) -> Matrix3<f64> {
    let (a, b) = coefficients(phi);
    let k = skew(phi);
    Matrix3::identity() + k * a + k * k * b
}

/// The heading-only (yaw about world z) part of a rotation: the rotation about z that takes
/// world x to the horizontal projection of `r·x`.
pub fn heading(r: &UnitQuaternion<f64>) -> UnitQuaternion<f64> {
    let x = r * Vector3::x();
    UnitQuaternion::from_axis_angle(&Vector3::z_axis(), x.y.atan2(x.x))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn check(phi: Vector3<f64>) {
        let h = 1e-6;
        let r = exp(&phi);
        let jr = right_jacobian(&phi);
        let jl = left_jacobian(&phi);
        for i in 0..3 {
            let mut d = Vector3::zeros();
            d[i] = h;
            let rp = exp(&(phi + d));
            let right = (r.inverse() * rp).scaled_axis() / h;
            let left = (rp * r.inverse()).scaled_axis() / h;
            assert!(
                (right - jr.column(i)).norm() < 1e-5,
                "J_r col {i} at {phi:?}"
            );
            assert!(
                (left - jl.column(i)).norm() < 1e-5,
                "J_l col {i} at {phi:?}"
            );
        }
    }

    #[test]
    fn jacobians_match_finite_differences() {
        check(Vector3::new(0.3, -0.7, 1.1));
        check(Vector3::new(2.0, 0.5, -0.4));
        check(Vector3::new(1e-6, 2e-6, -1e-6));
        check(Vector3::zeros());
    }

    #[test]
    fn heading_extracts_yaw() {
        let yaw = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), 0.8);
        let tilt = UnitQuaternion::from_axis_angle(&Vector3::y_axis(), 0.3);
        let h = heading(&(yaw * tilt));
        assert!(h.angle_to(&yaw) < 1e-12);
    }
}
