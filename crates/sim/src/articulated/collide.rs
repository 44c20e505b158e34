//! Collision detection with parry (rapier's geometry library): every link shape is a parry
//! shape whose pose is written from forward kinematics each physics step. The candidate pairs
//! are fixed when the scene is built (collision groups and self-collision excludes as in the
//! rapier backend, [`crate::rapier`]); each step an AABB test (a height test against the
//! ground) selects the pairs that can be within the prediction distance, and parry's contact
//! manifold generator (the one rapier's narrow phase calls) updates their persistent
//! manifolds. Why not rapier's `CollisionPipeline`: its BVH broad phase and per-pair
//! bookkeeping cost three times the manifold generation itself on a two-robot scene, and
//! the half-space ground overlaps every link's AABB, so every link was a narrow-phase pair.

use nalgebra::{Isometry3, Point3, Vector3};
use rapier3d::parry::bounding_volume::{Aabb, BoundingVolume};
use rapier3d::parry::query::{ContactManifold, DefaultQueryDispatcher, PersistentQueryDispatcher};
use rapier3d::prelude::*;

use super::tree::Kinematics;
use crate::backend::SceneSpec;
use crate::config::SimConfig;
use crate::rapier::ColliderTag;
use crate::rapier::ExcludeHooks;
use crate::rapier::build::{robot_groups, shape_builder};
use crate::rapier::convert::{pose_to_rapier, vec_from_rapier};
use crate::spec::ArticulationSpec;

/// One contact point between two colliders, in world coordinates.
#[derive(Clone, Copy, Debug)]
pub(crate) struct ContactPoint {
    /// Owner of collider 1 and collider 2.
    pub(crate) tag1: ColliderTag,
    pub(crate) tag2: ColliderTag,
    /// Identity across steps (collider indices, manifold, feature ids) for warm starting.
    pub(crate) key: [u32; 5],
    /// Application point (midway between the two surface points).
    pub(crate) point: Vector3<f64>,
    /// Unit normal from collider 1 towards collider 2.
    pub(crate) normal: Vector3<f64>,
    /// Signed distance (negative: penetration).
    pub(crate) dist: f64,
    /// Friction coefficient of the pair.
    pub(crate) mu: f64,
    /// One side is the ground (static contact softness applies).
    pub(crate) ground: bool,
}

/// One collision shape: the ground (index 0 when enabled) or a link shape.
#[derive(Clone)]
struct Collider {
    tag: ColliderTag,
    shape: SharedShape,
    /// Link and shape pose in the link frame (unused for the ground).
    link: usize,
    local: Isometry3<f64>,
    /// World pose, and AABB loosened by half the prediction distance (two of them overlap
    /// when the shapes may be within the prediction distance), updated by
    /// [`CollisionWorld::place`].
    pose: Pose,
    aabb: Aabb,
}

/// A candidate pair (collider indices, `a < b`) and its persistent manifolds.
#[derive(Clone)]
struct Pair {
    a: usize,
    b: usize,
    /// Between two robots: tested only while robot–robot collision is on.
    cross: bool,
    manifolds: Vec<ContactManifold<(), ()>>,
}

/// The collision state of a scene (cloned whole into snapshots).
#[derive(Clone)]
pub(crate) struct CollisionWorld {
    colliders: Vec<Collider>,
    /// Per robot: its colliders' indices.
    of_robot: Vec<Vec<usize>>,
    pairs: Vec<Pair>,
    ground_height: Option<f32>,
    prediction: f32,
    ground_mu: f64,
    robot_mu: f64,
}

impl CollisionWorld {
    /// Colliders of the ground and of every robot's link shapes, and the pairs that may touch.
    pub(crate) fn new(spec: &SceneSpec) -> CollisionWorld {
        // The robot–robot pairs exist whatever `robot_collision` says, so that it can be
        // switched during a run (`detect` skips them while it is off).
        let cfg = &SimConfig {
            robot_collision: true,
            ..spec.config.clone()
        };
        let ground_groups =
            InteractionGroups::new(Group::GROUP_32, Group::ALL, InteractionTestMode::And);
        let mut colliders = Vec::new();
        let mut groups = Vec::new();
        if cfg.ground.enabled {
            let shape = SharedShape::halfspace(Vector::Z);
            let pose = Pose::translation(0.0, 0.0, cfg.ground.height as f32);
            colliders.push(Collider {
                aabb: shape.compute_aabb(&pose),
                tag: ColliderTag::Ground,
                shape,
                link: 0,
                local: Isometry3::identity(),
                pose,
            });
            groups.push(ground_groups);
        }
        let mut of_robot = Vec::with_capacity(spec.robots.len());
        for (r, spawn) in spec.robots.iter().enumerate() {
            let mut own = Vec::new();
            for (l, link) in spawn.model.links.iter().enumerate() {
                for shape in &link.shapes {
                    let (builder, local) = shape_builder(shape);
                    own.push(colliders.len());
                    colliders.push(Collider {
                        tag: ColliderTag::Link { robot: r, link: l },
                        aabb: builder.shape.compute_aabb(&Pose::IDENTITY),
                        shape: builder.shape,
                        link: l,
                        local,
                        pose: Pose::IDENTITY,
                    });
                    groups.push(robot_groups(r, cfg));
                }
            }
            of_robot.push(own);
        }
        // As on rapier bodies: the shapes of one link never collide with each other, and links
        // joined by a joint never collide (the rapier backend disables joint contacts).
        let models: Vec<ArticulationSpec> = spec
            .robots
            .iter()
            .map(|s| {
                let mut m = (*s.model).clone();
                let mut pairs: Vec<_> = m.joints.iter().map(|j| (j.parent, j.child)).collect();
                pairs.extend((0..m.links.len()).map(|l| (l, l)));
                m.contact_excludes.extend(pairs);
                m
            })
            .collect();
        let excludes = ExcludeHooks::new(models.iter());
        let mut pairs = Vec::new();
        for a in 0..colliders.len() {
            for b in a + 1..colliders.len() {
                let (ta, tb) = (colliders[a].tag, colliders[b].tag);
                let (same_robot, cross) = match (ta, tb) {
                    (ColliderTag::Link { robot: r1, .. }, ColliderTag::Link { robot: r2, .. }) => {
                        (r1 == r2, r1 != r2)
                    }
                    _ => (false, false),
                };
                if groups[a].test(groups[b]) && !(same_robot && excludes.is_excluded(ta, tb)) {
                    pairs.push(Pair {
                        a,
                        b,
                        cross,
                        manifolds: Vec::new(),
                    });
                }
            }
        }
        CollisionWorld {
            colliders,
            of_robot,
            pairs,
            ground_height: cfg.ground.enabled.then_some(cfg.ground.height as f32),
            prediction: cfg.solver.prediction_distance as f32,
            // rapier's Multiply rule on the ground collider, Average between robot colliders.
            ground_mu: cfg.ground.friction * cfg.robot_friction,
            robot_mu: cfg.robot_friction,
        }
    }

    /// Moves the colliders of robot `r` to its link poses.
    pub(crate) fn place(&mut self, r: usize, kin: &Kinematics) {
        for &i in &self.of_robot[r] {
            let c = &mut self.colliders[i];
            c.pose = pose_to_rapier(&(kin.poses[c.link] * c.local));
            c.aabb = c
                .shape
                .compute_aabb(&c.pose)
                .loosened(self.prediction / 2.0);
        }
    }

    /// Whether pair `p`'s shapes may be within the prediction distance.
    fn near(&self, p: &Pair) -> bool {
        let (a, b) = (&self.colliders[p.a], &self.colliders[p.b]);
        match (a.tag, self.ground_height) {
            // The ground is collider 0 and a half-space: only the other shape's lowest point counts.
            (ColliderTag::Ground, Some(h)) => b.aabb.mins.z < h + self.prediction / 2.0,
            _ => a.aabb.intersects(&b.aabb),
        }
    }

    /// Updates the manifolds of the near pairs and returns the contact points, sorted by their
    /// key so that the solver's order never depends on storage order. Pairs between two
    /// robots count only with `robot_collision`.
    pub(crate) fn detect(&mut self, out: &mut Vec<ContactPoint>, robot_collision: bool) -> f64 {
        out.clear();
        let mut deepest = 0.0f64;
        let dispatcher = DefaultQueryDispatcher;
        let mut pairs = std::mem::take(&mut self.pairs);
        for pair in &mut pairs {
            if (pair.cross && !robot_collision) || !self.near(pair) {
                pair.manifolds.clear();
                continue;
            }
            let (c1, c2) = (&self.colliders[pair.a], &self.colliders[pair.b]);
            let pos12 = c1.pose.inv_mul(&c2.pose);
            // All our shapes are convex primitives: parry needs no workspace for them.
            let mut workspace = None;
            if dispatcher
                .contact_manifolds(
                    &pos12,
                    c1.shape.as_ref(),
                    c2.shape.as_ref(),
                    self.prediction,
                    &mut pair.manifolds,
                    &mut workspace,
                )
                .is_err()
            {
                pair.manifolds.clear();
                continue;
            }
            let ground = matches!(c1.tag, ColliderTag::Ground);
            let mu = if ground {
                self.ground_mu
            } else {
                self.robot_mu
            };
            for (mi, m) in pair.manifolds.iter().enumerate() {
                let normal = vec_from_rapier(c1.pose.rotation * m.local_n1);
                for p in &m.points {
                    if p.dist >= self.prediction {
                        continue;
                    }
                    let w1 = vec_from_rapier(c1.pose * p.local_p1);
                    let w2 = vec_from_rapier(c2.pose * p.local_p2);
                    deepest = deepest.max(-p.dist as f64);
                    out.push(ContactPoint {
                        tag1: c1.tag,
                        tag2: c2.tag,
                        key: [pair.a as u32, pair.b as u32, mi as u32, p.fid1.0, p.fid2.0],
                        point: (Point3::from(w1) + (w2 - w1) * 0.5).coords,
                        normal,
                        dist: p.dist as f64,
                        mu,
                        ground,
                    });
                }
            }
        }
        self.pairs = pairs;
        // Pairs are visited in key order, and points within a manifold in feature order.
        out.sort_by_key(|c| c.key);
        deepest
    }
}
