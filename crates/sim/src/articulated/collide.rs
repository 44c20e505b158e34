//! Collision detection through rapier: every link shape is a parent-less rapier collider whose
//! pose is written from forward kinematics each physics step; rapier's collision pipeline (BVH
//! broad phase + narrow phase with persistent manifolds) then produces the contact points.
//! Collision groups, friction combination and the self-collision excludes are those of the
//! rapier backend ([`crate::rapier`]).

use nalgebra::{Isometry3, Point3, Vector3};
use rapier3d::na::Unit;
use rapier3d::prelude::*;

use super::tree::Kinematics;
use crate::backend::SceneSpec;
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

/// The rapier collision state of a scene (cloned whole into snapshots).
#[derive(Clone)]
pub(crate) struct CollisionWorld {
    colliders: ColliderSet,
    bodies: RigidBodySet,
    islands: IslandManager,
    broad_phase: BroadPhaseBvh,
    narrow_phase: NarrowPhase,
    /// Per robot: collider, link and pose of the collider in the link frame.
    shapes: Vec<Vec<(ColliderHandle, usize, Isometry3<f64>)>>,
    hooks: ExcludeHooks,
    prediction: f32,
    ground_mu: f64,
    robot_mu: f64,
}

impl CollisionWorld {
    /// Colliders of the ground and of every robot's link shapes.
    pub(crate) fn new(spec: &SceneSpec) -> CollisionWorld {
        let cfg = &spec.config;
        let mut colliders = ColliderSet::new();
        if cfg.ground.enabled {
            let ground = ColliderBuilder::halfspace(Unit::new_unchecked(Vector::Z))
                .translation(Vector::new(0.0, 0.0, cfg.ground.height as f32))
                .collision_groups(InteractionGroups::new(
                    Group::GROUP_32,
                    Group::ALL,
                    InteractionTestMode::And,
                ))
                .active_collision_types(ActiveCollisionTypes::all())
                .user_data(ColliderTag::Ground.encode());
            colliders.insert(ground);
        }
        let mut shapes = Vec::with_capacity(spec.robots.len());
        for (r, spawn) in spec.robots.iter().enumerate() {
            let model = &spawn.model;
            let groups = robot_groups(r, cfg);
            let hooks = if cfg.self_collision {
                ActiveHooks::FILTER_CONTACT_PAIRS
            } else {
                ActiveHooks::empty()
            };
            let mut own = Vec::new();
            for (l, link) in model.links.iter().enumerate() {
                for shape in &link.shapes {
                    let (builder, local) = shape_builder(shape);
                    let c = builder
                        .density(0.0)
                        .collision_groups(groups)
                        .active_hooks(hooks)
                        .active_collision_types(ActiveCollisionTypes::all())
                        .user_data(ColliderTag::Link { robot: r, link: l }.encode());
                    own.push((colliders.insert(c), l, local));
                }
            }
            shapes.push(own);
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
        CollisionWorld {
            colliders,
            bodies: RigidBodySet::new(),
            islands: IslandManager::new(),
            broad_phase: BroadPhaseBvh::new(),
            narrow_phase: NarrowPhase::new(),
            shapes,
            hooks: ExcludeHooks::new(models.iter()),
            prediction: cfg.solver.prediction_distance as f32,
            // rapier's Multiply rule on the ground collider, Average between robot colliders.
            ground_mu: cfg.ground.friction * cfg.robot_friction,
            robot_mu: cfg.robot_friction,
        }
    }

    /// Moves the colliders of robot `r` to its link poses.
    pub(crate) fn place(&mut self, r: usize, kin: &Kinematics) {
        for (h, link, local) in &self.shapes[r] {
            if let Some(c) = self.colliders.get_mut(*h) {
                c.set_position(pose_to_rapier(&(kin.poses[*link] * local)));
            }
        }
    }

    /// Runs broad and narrow phase and returns the contact points, sorted by their key so that
    /// the solver's order never depends on rapier's internal pair storage.
    pub(crate) fn detect(
        &mut self,
        pipeline: &mut CollisionPipeline,
        out: &mut Vec<ContactPoint>,
    ) -> f64 {
        pipeline.step(
            self.prediction,
            &mut self.islands,
            &mut self.broad_phase,
            &mut self.narrow_phase,
            &mut self.bodies,
            &mut self.colliders,
            &self.hooks,
            &(),
        );
        out.clear();
        let mut deepest = 0.0f64;
        for pair in self.narrow_phase.contact_pairs() {
            let (Some(c1), Some(c2)) = (
                self.colliders.get(pair.collider1),
                self.colliders.get(pair.collider2),
            ) else {
                continue;
            };
            let (tag1, tag2) = (
                ColliderTag::decode(c1.user_data),
                ColliderTag::decode(c2.user_data),
            );
            let ground = matches!(tag1, ColliderTag::Ground) || matches!(tag2, ColliderTag::Ground);
            let mu = if ground {
                self.ground_mu
            } else {
                self.robot_mu
            };
            let (pos1, pos2) = (c1.position(), c2.position());
            let i1 = pair.collider1.into_raw_parts().0;
            let i2 = pair.collider2.into_raw_parts().0;
            for (mi, m) in pair.manifolds().iter().enumerate() {
                let normal = vec_from_rapier(pos1.rotation * m.local_n1);
                for p in &m.points {
                    if p.dist >= self.prediction {
                        continue;
                    }
                    let w1 = vec_from_rapier(pos1 * p.local_p1);
                    let w2 = vec_from_rapier(pos2 * p.local_p2);
                    deepest = deepest.max(-p.dist as f64);
                    out.push(ContactPoint {
                        tag1,
                        tag2,
                        key: [i1, i2, mi as u32, p.fid1.0, p.fid2.0],
                        point: (Point3::from(w1) + (w2 - w1) * 0.5).coords,
                        normal,
                        dist: p.dist as f64,
                        mu,
                        ground,
                    });
                }
            }
        }
        out.sort_by_key(|c| c.key);
        deepest
    }
}
