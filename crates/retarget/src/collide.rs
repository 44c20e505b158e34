//! The robots' collision shapes as parry shapes: lowest point (for grounding), inter-robot
//! penetration depth and link-to-link distance (for the quality report).
//!
//! Shapes come from the robot model's `<collision>` primitives (capsules and cylinders along
//! their local z, as in [`interplay_robot::Shape`]). parry works in `f32`; depths and
//! distances are therefore good to about 1e-6 m.

use interplay_robot::{RobotModel, Shape};
use nalgebra::{Isometry3, Vector3};
use rapier3d::parry::math::{Pose, Rotation, Vector};
use rapier3d::parry::query::{self, ClosestPoints};
use rapier3d::parry::shape::{Ball, Capsule, Cuboid, Cylinder, SharedShape};

/// One collision primitive of one link.
#[derive(Clone)]
pub struct LinkShape {
    /// Link index in the model.
    pub link: usize,
    /// Shape frame in the link frame.
    pub origin: Isometry3<f64>,
    /// The model's description of the shape.
    pub shape: Shape,
    parry: SharedShape,
    /// parry cylinders lie along y: this rotation maps our z-axis shapes onto parry's.
    align: Isometry3<f64>,
}

/// All collision primitives of a robot model, by link.
#[derive(Clone)]
pub struct CollisionSet {
    /// The primitives.
    pub shapes: Vec<LinkShape>,
}

impl CollisionSet {
    /// The collision primitives of `model`.
    pub fn of_model(model: &RobotModel) -> Self {
        let mut shapes = Vec::new();
        for (link, l) in model.links.iter().enumerate() {
            for c in &l.collisions {
                let (parry, align) = to_parry(&c.shape);
                shapes.push(LinkShape {
                    link,
                    origin: c.origin,
                    shape: c.shape,
                    parry,
                    align,
                });
            }
        }
        Self { shapes }
    }

    /// The same links and shape frames with every primitive replaced by `shape` (e.g.
    /// spheres, whose distances are smooth everywhere, for gradient checks).
    pub fn with_shape(&self, shape: Shape) -> Self {
        let (parry, align) = to_parry(&shape);
        let shapes = self
            .shapes
            .iter()
            .map(|s| LinkShape {
                link: s.link,
                origin: s.origin,
                shape,
                parry: parry.clone(),
                align,
            })
            .collect();
        Self { shapes }
    }

    /// Lowest world z of any shape for link poses `poses` (from FK).
    pub fn lowest_z(&self, poses: &[Isometry3<f64>]) -> f64 {
        self.shapes
            .iter()
            .map(|s| lowest_point(&(poses[s.link] * s.origin), &s.shape))
            .fold(f64::INFINITY, f64::min)
    }

    /// Lowest world z of the shapes of link `link`.
    pub fn lowest_z_of_link(&self, poses: &[Isometry3<f64>], link: usize) -> f64 {
        self.shapes
            .iter()
            .filter(|s| s.link == link)
            .map(|s| lowest_point(&(poses[s.link] * s.origin), &s.shape))
            .fold(f64::INFINITY, f64::min)
    }

    fn pose(&self, s: &LinkShape, poses: &[Isometry3<f64>]) -> Pose {
        to_pose(&(poses[s.link] * s.origin * s.align))
    }

    /// Largest penetration depth (m, ≥ 0) between any shape of this robot at `poses_a` and
    /// any shape of `other` at `poses_b`.
    pub fn max_penetration(
        &self,
        poses_a: &[Isometry3<f64>],
        other: &CollisionSet,
        poses_b: &[Isometry3<f64>],
    ) -> f64 {
        let pb: Vec<Pose> = other
            .shapes
            .iter()
            .map(|s| other.pose(s, poses_b))
            .collect();
        let mut depth = 0.0f64;
        for sa in &self.shapes {
            let pa = self.pose(sa, poses_a);
            for (sb, pb) in other.shapes.iter().zip(&pb) {
                if let Ok(Some(c)) =
                    query::contact(&pa, sa.parry.as_ref(), pb, sb.parry.as_ref(), 0.0)
                {
                    depth = depth.max(-(c.dist as f64));
                }
            }
        }
        depth
    }

    /// Smallest distance (m, 0 when touching or overlapping) between the shapes of link
    /// `link_a` of this robot and link `link_b` of `other`; `None` if either has no shape.
    pub fn link_distance(
        &self,
        poses_a: &[Isometry3<f64>],
        link_a: usize,
        other: &CollisionSet,
        poses_b: &[Isometry3<f64>],
        link_b: usize,
    ) -> Option<f64> {
        let mut best: Option<f64> = None;
        for sa in self.shapes.iter().filter(|s| s.link == link_a) {
            let pa = self.pose(sa, poses_a);
            for sb in other.shapes.iter().filter(|s| s.link == link_b) {
                let pb = other.pose(sb, poses_b);
                if let Ok(d) = query::distance(&pa, sa.parry.as_ref(), &pb, sb.parry.as_ref()) {
                    let d = d.distance as f64;
                    best = Some(best.map_or(d, |b| b.min(d)));
                }
            }
        }
        best
    }

    /// Signed distance (negative = penetration), witness point on shape `ia` and the unit
    /// normal from shape `ia` (this robot) towards shape `ib` (of `other`), when the shapes
    /// are closer than `prediction`.
    pub fn signed_contact(
        &self,
        poses_a: &[Isometry3<f64>],
        ia: usize,
        other: &CollisionSet,
        poses_b: &[Isometry3<f64>],
        ib: usize,
        prediction: f64,
    ) -> Option<(f64, Vector3<f64>, Vector3<f64>)> {
        let (sa, sb) = (&self.shapes[ia], &other.shapes[ib]);
        let (pa, pb) = (self.pose(sa, poses_a), other.pose(sb, poses_b));
        let (ga, gb) = (sa.parry.as_ref(), sb.parry.as_ref());
        let v = |x: Vector| Vector3::new(x.x as f64, x.y as f64, x.z as f64);
        // Separated: exact closest points (parry's `contact` with a large prediction can
        // return a non-closest pair); overlapping: the contact's minimum translation.
        match query::closest_points(&pa, ga, &pb, gb, prediction as f32).ok()? {
            ClosestPoints::WithinMargin(p1, p2) => {
                let (p1, p2) = (v(p1), v(p2));
                let n = (p2 - p1).try_normalize(1e-12)?;
                Some(((p2 - p1).norm(), p1, n))
            }
            ClosestPoints::Intersecting => {
                let c = query::contact(&pa, ga, &pb, gb, 0.0).ok()??;
                Some((c.dist as f64, v(c.point1), v(c.normal1)))
            }
            ClosestPoints::Disjoint => None,
        }
    }

    /// World centre of shape `i` and a radius bounding it.
    pub fn bounding_sphere(&self, poses: &[Isometry3<f64>], i: usize) -> (Vector3<f64>, f64) {
        let s = &self.shapes[i];
        let c = (poses[s.link] * s.origin).translation.vector;
        let r = match s.shape {
            Shape::Sphere { radius } => radius,
            Shape::Capsule {
                radius,
                half_height,
            }
            | Shape::Cylinder {
                radius,
                half_height,
            } => radius + half_height,
            Shape::Box { half_extents } => half_extents.norm(),
        };
        (c, r)
    }

    /// Links that own at least one shape.
    pub fn has_shapes(&self, link: usize) -> bool {
        self.shapes.iter().any(|s| s.link == link)
    }
}

fn to_parry(shape: &Shape) -> (SharedShape, Isometry3<f64>) {
    let id = Isometry3::identity();
    match *shape {
        Shape::Sphere { radius } => (SharedShape::new(Ball::new(radius as f32)), id),
        Shape::Capsule {
            radius,
            half_height,
        } => (
            SharedShape::new(Capsule::new_z(half_height as f32, radius as f32)),
            id,
        ),
        Shape::Cylinder {
            radius,
            half_height,
        } => {
            // parry's cylinder is along y; rotate y onto our z.
            let align = Isometry3::rotation(Vector3::x() * std::f64::consts::FRAC_PI_2);
            (
                SharedShape::new(Cylinder::new(half_height as f32, radius as f32)),
                align,
            )
        }
        Shape::Box { half_extents } => (
            SharedShape::new(Cuboid::new(Vector::new(
                half_extents.x as f32,
                half_extents.y as f32,
                half_extents.z as f32,
            ))),
            id,
        ),
    }
}

fn to_pose(iso: &Isometry3<f64>) -> Pose {
    let t = iso.translation.vector;
    let q = iso.rotation;
    Pose::from_parts(
        Vector::new(t.x as f32, t.y as f32, t.z as f32),
        Rotation::from_xyzw(q.i as f32, q.j as f32, q.k as f32, q.w as f32),
    )
}

/// Lowest world z of a primitive at world pose `pose` (capsules and cylinders along local z).
pub fn lowest_point(pose: &Isometry3<f64>, shape: &Shape) -> f64 {
    let c = pose.translation.vector;
    let axis = pose.rotation * Vector3::z();
    match *shape {
        Shape::Sphere { radius } => c.z - radius,
        Shape::Capsule {
            radius,
            half_height,
        } => c.z - half_height * axis.z.abs() - radius,
        Shape::Cylinder {
            radius,
            half_height,
        } => {
            let disk = radius * (1.0 - axis.z * axis.z).max(0.0).sqrt();
            c.z - half_height * axis.z.abs() - disk
        }
        Shape::Box { half_extents } => {
            let r = pose.rotation.to_rotation_matrix();
            let m = r.matrix();
            c.z - (0..3)
                .map(|i| half_extents[i] * m[(2, i)].abs())
                .sum::<f64>()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Translation3, UnitQuaternion};

    #[test]
    fn lowest_points_by_hand() {
        let tilt = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::FRAC_PI_2);
        let at = |z| Isometry3::from_parts(Translation3::new(0.0, 0.0, z), tilt);
        let cap = Shape::Capsule {
            radius: 0.1,
            half_height: 0.3,
        };
        // Horizontal capsule: just the radius below the centre.
        assert!((lowest_point(&at(1.0), &cap) - 0.9).abs() < 1e-12);
        let cyl = Shape::Cylinder {
            radius: 0.2,
            half_height: 0.5,
        };
        assert!((lowest_point(&at(1.0), &cyl) - 0.8).abs() < 1e-12);
        let upright = Isometry3::translation(0.0, 0.0, 1.0);
        assert!((lowest_point(&upright, &cyl) - 0.5).abs() < 1e-12);
        let bx = Shape::Box {
            half_extents: Vector3::new(0.1, 0.2, 0.3),
        };
        assert!((lowest_point(&at(1.0), &bx) - 0.8).abs() < 1e-12);
    }

    #[test]
    fn h1_zero_pose_is_grounded_at_the_documented_height() {
        // h1.md §6: with the pelvis at 1.06 the lowest foot point is 0.0158 m above ground.
        let model = RobotModel::h1();
        let set = CollisionSet::of_model(&model);
        let poses = model
            .fk(
                &Isometry3::translation(0.0, 0.0, 1.06),
                &vec![0.0; model.dof()],
            )
            .expect("fk");
        assert!(
            (set.lowest_z(&poses) - 0.0158).abs() < 5e-4,
            "{}",
            set.lowest_z(&poses)
        );
    }

    #[test]
    fn penetration_and_distance_between_two_robots() {
        let model = RobotModel::h1();
        let set = CollisionSet::of_model(&model);
        let q = vec![0.0; model.dof()];
        let a = model
            .fk(&Isometry3::translation(0.0, 0.0, 1.06), &q)
            .expect("fk");
        let far = model
            .fk(&Isometry3::translation(3.0, 0.0, 1.06), &q)
            .expect("fk");
        assert_eq!(set.max_penetration(&a, &set, &far), 0.0);
        // The same pose overlaps itself: the torso box (half-depth 0.07) is fully shared.
        let overlap = set.max_penetration(&a, &set, &a);
        assert!(overlap > 0.1, "{overlap}");
        let torso = model.link_index("torso_link").expect("torso");
        // Closest torso-link pair 3 m apart along x: robot A's helmet sphere (r 0.073 at
        // (0.045, 0, 1.74)) to the top back edge of robot B's torso box ((2.93, ·, 1.53)).
        let d = set
            .link_distance(&a, torso, &set, &far, torso)
            .expect("shapes");
        let expected = (2.885f64.powi(2) + 0.21f64.powi(2)).sqrt() - 0.073;
        assert!((d - expected).abs() < 1e-5, "{d} vs {expected}");
    }
}
