//! Conversion from `interplay_robot`'s model into the simulator's [`ArticulationSpec`].

use interplay_robot::{JointKind, RobotModel, Shape};

use crate::actuation::ActuationTables;
use crate::error::SimError;
use crate::spec::{ArticulationSpec, JointSpec, LinkSpec, ShapeKind, ShapeSpec};

impl ArticulationSpec {
    /// Builds the simulation description of a robot model.
    ///
    /// Revolute and continuous joints become hinges (continuous ones without position limits);
    /// prismatic and fixed joints are not supported by the backend yet and are rejected with
    /// the joint's name. Contact excludes are given by link-name pairs.
    pub fn from_robot_model(
        model: &RobotModel,
        contact_excludes: &[(String, String)],
    ) -> Result<Self, SimError> {
        let links = model
            .links
            .iter()
            .map(|l| LinkSpec {
                name: l.name.clone(),
                mass: l.inertial.mass,
                com: l.inertial.com,
                inertia: l.inertial.inertia,
                shapes: l
                    .collisions
                    .iter()
                    .map(|c| ShapeSpec {
                        kind: shape_kind(&c.shape),
                        origin: c.origin,
                    })
                    .collect(),
            })
            .collect();
        let mut joints = Vec::with_capacity(model.joints.len());
        for j in &model.joints {
            let (lower, upper) = match j.kind {
                JointKind::Revolute => (j.limit.lower, j.limit.upper),
                JointKind::Continuous => (f64::NEG_INFINITY, f64::INFINITY),
                other => {
                    let what = format!("joints.{}", j.name);
                    let msg = format!(
                        "{} joints are not supported by the simulator",
                        other.as_str()
                    );
                    return Err(SimError::invalid(&model.name, what, msg));
                }
            };
            joints.push(JointSpec {
                name: j.name.clone(),
                parent: j.parent_link,
                child: j.child_link,
                origin: j.origin,
                axis: j.axis,
                lower,
                upper,
                effort: j.limit.effort,
                velocity: j.limit.velocity,
            });
        }
        let mut spec = ArticulationSpec {
            name: model.name.clone(),
            links,
            joints,
            contact_excludes: Vec::new(),
        };
        for (a, b) in contact_excludes {
            let find = |n: &str| {
                spec.link_index(n).ok_or_else(|| {
                    SimError::invalid(
                        &model.name,
                        "contact_excludes",
                        format!("unknown link `{n}`"),
                    )
                })
            };
            let pair = (find(a)?, find(b)?);
            spec.contact_excludes.push(pair);
        }
        spec.validate()?;
        Ok(spec)
    }
}

fn shape_kind(shape: &Shape) -> ShapeKind {
    match *shape {
        Shape::Sphere { radius } => ShapeKind::Sphere { radius },
        Shape::Capsule {
            radius,
            half_height,
        } => ShapeKind::Capsule {
            radius,
            length: 2.0 * half_height,
        },
        Shape::Cylinder {
            radius,
            half_height,
        } => ShapeKind::Cylinder {
            radius,
            length: 2.0 * half_height,
        },
        Shape::Box { half_extents } => ShapeKind::Box { half_extents },
    }
}

impl ArticulationSpec {
    /// The simulation model of a robot bundle, with its config's collision excludes.
    pub fn from_robot(robot: &interplay_robot::Robot) -> Result<Self, SimError> {
        ArticulationSpec::from_robot_model(&robot.model, &robot.config.collision_excludes)
    }
}

impl ActuationTables {
    /// Tables from a robot: per-joint kp, kd, default position, armature and action scale
    /// (each joint's own, else the config's), and the config's joint damping (when given) on
    /// every joint. Effort limits come from the model.
    pub fn from_robot(robot: &interplay_robot::Robot) -> Self {
        let (config, resolved) = (&robot.config, robot.resolved());
        let mut t = ActuationTables {
            action_scale: Some(config.action_scale),
            ..Default::default()
        };
        for (dof, name) in robot.model.dof_names().into_iter().enumerate() {
            let name = name.to_owned();
            t.kp.insert(name.clone(), resolved.kp[dof]);
            t.kd.insert(name.clone(), resolved.kd[dof]);
            t.default_pos.insert(name.clone(), resolved.default_q[dof]);
            t.armature.insert(name.clone(), resolved.armature[dof]);
            t.joint_action_scale
                .insert(name.clone(), resolved.action_scale[dof]);
            if let Some(d) = config.joint_damping {
                t.damping.insert(name, d);
            }
        }
        t
    }
}
