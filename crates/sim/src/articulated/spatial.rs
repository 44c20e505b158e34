//! Spatial (6-D) vectors and rigid-body inertias, all expressed in the world frame at the world
//! origin (Plücker coordinates, Featherstone's convention: motion = (ω, v_O), force = (n_O, f)).
//!
//! Why world coordinates: composite inertias of a subtree are plain sums, motion subspaces need
//! no frame transforms between links, and a contact force at a world point `p` along `d` is
//! simply `(p × d, d)`. The scenes stay within metres of the origin, so nothing is lost to
//! rounding.

use nalgebra::{Matrix3, Vector3};

/// A spatial motion vector: angular velocity `w` and the velocity `v` of the body-fixed point
/// momentarily at the world origin.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct Motion {
    pub(crate) w: Vector3<f64>,
    pub(crate) v: Vector3<f64>,
}

/// A spatial force: moment `n` about the world origin and force `f`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct Force {
    pub(crate) n: Vector3<f64>,
    pub(crate) f: Vector3<f64>,
}

impl Motion {
    pub(crate) const ZERO: Motion = Motion {
        w: Vector3::new(0.0, 0.0, 0.0),
        v: Vector3::new(0.0, 0.0, 0.0),
    };

    /// Velocity of the world point `p` moving with this motion.
    pub(crate) fn point_velocity(&self, p: &Vector3<f64>) -> Vector3<f64> {
        self.v + self.w.cross(p)
    }

    /// `self ×m other` (the spatial cross product of two motions).
    pub(crate) fn cross_motion(&self, o: &Motion) -> Motion {
        Motion {
            w: self.w.cross(&o.w),
            v: self.w.cross(&o.v) + self.v.cross(&o.w),
        }
    }

    /// `self ×f force` (the dual cross product).
    pub(crate) fn cross_force(&self, o: &Force) -> Force {
        Force {
            n: self.w.cross(&o.n) + self.v.cross(&o.f),
            f: self.w.cross(&o.f),
        }
    }

    /// The power pairing `self · force`.
    pub(crate) fn dot(&self, f: &Force) -> f64 {
        self.w.dot(&f.n) + self.v.dot(&f.f)
    }

    pub(crate) fn scaled(&self, s: f64) -> Motion {
        Motion {
            w: self.w * s,
            v: self.v * s,
        }
    }

    pub(crate) fn add(&self, o: &Motion) -> Motion {
        Motion {
            w: self.w + o.w,
            v: self.v + o.v,
        }
    }
}

impl Force {
    pub(crate) const ZERO: Force = Force {
        n: Vector3::new(0.0, 0.0, 0.0),
        f: Vector3::new(0.0, 0.0, 0.0),
    };

    /// A unit force along `d` applied at the world point `p`.
    pub(crate) fn at_point(p: &Vector3<f64>, d: &Vector3<f64>) -> Force {
        Force {
            n: p.cross(d),
            f: *d,
        }
    }

    pub(crate) fn add_assign(&mut self, o: &Force) {
        self.n += o.n;
        self.f += o.f;
    }
}

/// A rigid-body (or composite) inertia about the world origin: mass, first moment `h = m c`
/// and the rotational inertia about the origin.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Inertia {
    pub(crate) m: f64,
    pub(crate) h: Vector3<f64>,
    pub(crate) i: Matrix3<f64>,
}

impl Inertia {
    pub(crate) const ZERO: Inertia = Inertia {
        m: 0.0,
        h: Vector3::new(0.0, 0.0, 0.0),
        i: Matrix3::new(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
    };

    /// A body of mass `m`, world centre of mass `c` and world-oriented inertia `ic` about `c`.
    pub(crate) fn from_com(m: f64, c: &Vector3<f64>, ic: &Matrix3<f64>) -> Inertia {
        // Parallel axis theorem: I_O = I_c + m (|c|² 1 − c cᵀ).
        let i = ic + (Matrix3::identity() * c.norm_squared() - c * c.transpose()) * m;
        Inertia { m, h: c * m, i }
    }

    /// The momentum `I · motion`.
    pub(crate) fn mul(&self, x: &Motion) -> Force {
        Force {
            n: self.i * x.w + self.h.cross(&x.v),
            f: x.v * self.m - self.h.cross(&x.w),
        }
    }

    pub(crate) fn add_assign(&mut self, o: &Inertia) {
        self.m += o.m;
        self.h += o.h;
        self.i += o.i;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn momentum_of_a_point_mass_matches_hand_numbers() {
        // 2 kg at (1, 0, 0) rotating about z at 3 rad/s about the origin: v = (0, 3, 0),
        // p = (0, 6, 0), L = r × p = (0, 0, 6).
        let b = Inertia::from_com(2.0, &Vector3::x(), &Matrix3::zeros());
        let m = b.mul(&Motion {
            w: Vector3::new(0.0, 0.0, 3.0),
            v: Vector3::zeros(),
        });
        assert!((m.f - Vector3::new(0.0, 6.0, 0.0)).norm() < 1e-12);
        assert!((m.n - Vector3::new(0.0, 0.0, 6.0)).norm() < 1e-12);
    }

    #[test]
    fn unit_force_moment_and_power() {
        let f = Force::at_point(&Vector3::new(0.0, 1.0, 0.0), &Vector3::x());
        assert_eq!(f.n, Vector3::new(0.0, 0.0, -1.0));
        // A rotation about z through the origin moves (0,1,0) along −x: power +ω.
        let m = Motion {
            w: Vector3::new(0.0, 0.0, -2.0),
            v: Vector3::zeros(),
        };
        assert!((m.dot(&f) - 2.0).abs() < 1e-12);
        assert!((m.point_velocity(&Vector3::y()) - Vector3::new(2.0, 0.0, 0.0)).norm() < 1e-12);
    }
}
