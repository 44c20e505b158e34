//! Building the rapier world: ground, robots as floating-base multibodies, colliders with the
//! model's inertials, collision groups.

use nalgebra::{Isometry3, UnitQuaternion, Vector3};
use rapier3d::na::Unit;
use rapier3d::prelude::*;

use super::convert::{pose_to_rapier, rot_to_rapier, vec_to_rapier};
use super::{ColliderTag, RobotSlot};
use crate::backend::RobotSpawn;
use crate::config::SimConfig;
use crate::error::SimError;
use crate::spec::{ArticulationSpec, ShapeKind, ShapeSpec};

/// Most robots a scene may hold (one collision-group bit each, one bit for the ground).
pub(crate) const MAX_ROBOTS: usize = 31;

/// Creates an empty world with the configured integration parameters.
pub(crate) fn new_world(cfg: &SimConfig) -> PhysicsWorld {
    let mut world = PhysicsWorld::new();
    let g = cfg.gravity;
    world.gravity = Vector::new(g[0] as f32, g[1] as f32, g[2] as f32);
    let p = &mut world.integration_parameters;
    p.dt = cfg.dt as f32;
    p.num_solver_iterations = cfg.solver.substeps;
    p.num_internal_pgs_iterations = cfg.solver.pgs_iterations;
    p.num_internal_stabilization_iterations = cfg.solver.stabilization_iterations;
    let softness = SpringCoefficients::new(
        cfg.solver.contact_natural_frequency as f32,
        cfg.solver.contact_damping_ratio as f32,
    );
    p.contact_softness = softness;
    p.static_contact_softness = SpringCoefficients::new(
        cfg.solver.ground_contact_natural_frequency as f32,
        cfg.solver.ground_contact_damping_ratio as f32,
    );
    p.normalized_max_corrective_velocity = cfg.solver.max_corrective_velocity as f32;
    p.normalized_prediction_distance = cfg.solver.prediction_distance as f32;
    p.contact_recycling = cfg.solver.contact_recycling;
    world
}

/// Adds the ground half-space z >= height.
pub(crate) fn add_ground(world: &mut PhysicsWorld, cfg: &SimConfig) {
    if !cfg.ground.enabled {
        return;
    }
    let body = world.insert_body(RigidBodyBuilder::fixed().translation(Vector::new(
        0.0,
        0.0,
        cfg.ground.height as f32,
    )));
    // Multiply (friction) and Max (restitution) win over the robots' Average rule, so the
    // robot–ground coefficients are exactly the configured ground values.
    let collider = ColliderBuilder::halfspace(Unit::new_unchecked(Vector::Z))
        .friction(cfg.ground.friction as f32)
        .friction_combine_rule(CoefficientCombineRule::Multiply)
        .restitution(cfg.ground.restitution as f32)
        .restitution_combine_rule(CoefficientCombineRule::Max)
        .collision_groups(InteractionGroups::new(
            Group::GROUP_32,
            Group::ALL,
            InteractionTestMode::And,
        ))
        .user_data(ColliderTag::Ground.encode());
    world.insert_collider(collider, Some(body));
}

/// Collision groups of robot `r`: its own bit; collides with the ground, the other robots and,
/// with self-collision on, itself (other robots only with `robot_collision`).
pub(crate) fn robot_groups(r: usize, cfg: &SimConfig) -> InteractionGroups {
    let own = Group::from_bits_retain(1 << r);
    let mut filter = if cfg.robot_collision {
        Group::ALL
    } else {
        own | Group::GROUP_32
    };
    if !cfg.self_collision {
        filter.remove(own);
    }
    InteractionGroups::new(own, filter, InteractionTestMode::And)
}

/// Builds robot `r` as a floating-base multibody and returns its bookkeeping.
pub(crate) fn add_robot(
    world: &mut PhysicsWorld,
    r: usize,
    spawn: &RobotSpawn,
    cfg: &SimConfig,
) -> Result<RobotSlot, SimError> {
    let spec = &spawn.model;
    let poses = zero_pose_fk(spec, &spawn.initial.root_pose);
    let groups = robot_groups(r, cfg);
    let hooks = if cfg.self_collision && !spec.contact_excludes.is_empty() {
        ActiveHooks::FILTER_CONTACT_PAIRS
    } else {
        ActiveHooks::empty()
    };
    // rapier integrates a free root's origin with its centre-of-mass velocity, so the root
    // body's frame is put at the root link's centre of mass (see `root_offset`).
    let offset = root_offset(spec);
    let mut bodies = Vec::with_capacity(spec.links.len());
    for (i, link) in spec.links.iter().enumerate() {
        let (body_pose, com, shift) = if i == 0 {
            (
                poses[0] * offset,
                nalgebra::Vector3::zeros(),
                offset.inverse(),
            )
        } else {
            (poses[i], link.com, Isometry3::identity())
        };
        let mprops = MassProperties::with_inertia_matrix(
            vec_to_rapier(&com),
            link.mass as f32,
            mat_to_rapier(&link.inertia),
        );
        let rb = if i == 0 && spawn.fixed_base {
            RigidBodyBuilder::fixed()
        } else {
            RigidBodyBuilder::dynamic()
        };
        let rb = rb
            .pose(pose_to_rapier(&body_pose))
            .additional_mass_properties(mprops)
            .can_sleep(false);
        let handle = world.insert_body(rb);
        for shape in &link.shapes {
            let tag = ColliderTag::Link { robot: r, link: i };
            let collider = collider_for(shape, &shift)
                .density(0.0)
                .friction(cfg.robot_friction as f32)
                .collision_groups(groups)
                .active_hooks(hooks)
                .user_data(tag.encode());
            world.insert_collider(collider, Some(handle));
        }
        bodies.push(handle);
    }
    for joint in &spec.joints {
        let origin = if joint.parent == 0 {
            offset.inverse() * joint.origin
        } else {
            joint.origin
        };
        let data = revolute(origin, joint.axis.into_inner(), joint, cfg.joint_limits);
        let inserted =
            world
                .multibody_joints
                .insert(bodies[joint.parent], bodies[joint.child], data, true);
        if inserted.is_none() {
            let what = format!("joints.{}", joint.name);
            return Err(SimError::invalid(
                &spec.name,
                what,
                "rapier rejected the joint",
            ));
        }
    }
    RobotSlot::new(world, spawn, bodies)
}

/// A revolute multibody joint: frame 1 = the URDF origin in the parent, rotated so that its
/// x axis is the joint axis; frame 2 = the same axis basis in the child.
fn revolute(
    origin: Isometry3<f64>,
    axis: Vector3<f64>,
    joint: &crate::spec::JointSpec,
    limits: bool,
) -> GenericJoint {
    let basis = Rotation::from_rotation_arc(Vector::X, vec_to_rapier(&axis).normalize());
    let frame1 = Pose::from_parts(
        vec_to_rapier(&origin.translation.vector),
        rot_to_rapier(&origin.rotation) * basis,
    );
    let frame2 = Pose::from_parts(Vector::ZERO, basis);
    let mut builder = GenericJointBuilder::new(JointAxesMask::LOCKED_REVOLUTE_AXES)
        .local_frame1(frame1)
        .local_frame2(frame2)
        .contacts_enabled(false);
    if limits && joint.lower.is_finite() && joint.upper.is_finite() {
        builder = builder.limits(JointAxis::AngX, [joint.lower as f32, joint.upper as f32]);
    }
    builder.build()
}

/// A collider for one primitive; rapier cylinders are along y, ours along z.
fn collider_for(shape: &ShapeSpec, shift: &Isometry3<f64>) -> ColliderBuilder {
    let (builder, pose) = shape_builder(shape);
    builder.position(pose_to_rapier(&(shift * pose)))
}

/// A collider builder for one primitive and the pose of the rapier shape frame in the link
/// frame (the shape's origin, turned for cylinders: rapier's are along y, ours along z).
pub(crate) fn shape_builder(shape: &ShapeSpec) -> (ColliderBuilder, Isometry3<f64>) {
    let (builder, extra) = match &shape.kind {
        ShapeKind::Sphere { radius } => (ColliderBuilder::ball(*radius as f32), None),
        ShapeKind::Capsule { radius, length } => (
            ColliderBuilder::capsule_z((*length / 2.0) as f32, *radius as f32),
            None,
        ),
        ShapeKind::Cylinder { radius, length } => {
            let y_to_z =
                UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::FRAC_PI_2);
            (
                ColliderBuilder::cylinder((*length / 2.0) as f32, *radius as f32),
                Some(y_to_z),
            )
        }
        ShapeKind::Box { half_extents: h } => (
            ColliderBuilder::cuboid(h.x as f32, h.y as f32, h.z as f32),
            None,
        ),
    };
    let mut pose = shape.origin;
    if let Some(rot) = extra {
        pose.rotation *= rot;
    }
    (builder, pose)
}

fn mat_to_rapier(m: &nalgebra::Matrix3<f64>) -> Matrix {
    let c = |j: usize| Vector::new(m[(0, j)] as f32, m[(1, j)] as f32, m[(2, j)] as f32);
    Matrix::from_cols(c(0), c(1), c(2))
}

/// Pose of the root's rapier body frame in the root link frame: a translation to its centre of
/// mass.
pub(crate) fn root_offset(spec: &ArticulationSpec) -> Isometry3<f64> {
    Isometry3::translation(
        spec.links[0].com.x,
        spec.links[0].com.y,
        spec.links[0].com.z,
    )
}

/// World poses of all links with every joint at zero.
pub(crate) fn zero_pose_fk(spec: &ArticulationSpec, root: &Isometry3<f64>) -> Vec<Isometry3<f64>> {
    let mut poses = vec![*root; spec.links.len()];
    for joint in &spec.joints {
        poses[joint.child] = poses[joint.parent] * joint.origin;
    }
    poses
}
