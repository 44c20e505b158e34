//! The per-robot YAML config (`assets/robots/<robot>/<robot>.yaml`) and its validation
//! against a [`RobotModel`] by name.
//!
//! Parsing rejects unknown keys (serde-saphyr reports file, line and column). Resolving checks
//! every joint and link name against the model and reports the file, dotted key and the line
//! where the offending name appears.

use std::collections::{BTreeMap, HashSet};
use std::path::Path;

use nalgebra::Vector3;
use serde::Deserialize;

use crate::error::{Result, RobotError};
use crate::kinematics::{Keypoint, KeypointSet};
use crate::model::{JointKind, RobotModel};

pub use interplay_core::smpl::SMPL_JOINT_NAMES;

/// Default position and PD gains of one actuated joint.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JointConfig {
    /// Default (nominal) joint position (rad or m); 0 when omitted.
    #[serde(default)]
    pub default_pos: f64,
    /// Proportional gain (N·m/rad).
    pub kp: f64,
    /// Derivative gain (N·m·s/rad).
    pub kd: f64,
    /// Reflected rotor inertia of this joint (kg·m²); the config's `armature` when omitted.
    #[serde(default)]
    pub armature: Option<f64>,
    /// PD target offset per unit action (rad); the config's `action_scale` when omitted.
    #[serde(default)]
    pub action_scale: Option<f64>,
}

/// A partial change of one joint's [`JointConfig`] (an experiment's `robot.joints.<name>`):
/// the keys given replace the robot config's values, the others stay.
#[derive(Debug, Clone, Copy, Default, PartialEq, Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct JointOverride {
    /// Default (nominal) joint position (rad or m).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub default_pos: Option<f64>,
    /// Proportional gain (N·m/rad).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub kp: Option<f64>,
    /// Derivative gain (N·m·s/rad).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub kd: Option<f64>,
}

/// A point fixed in a parent link's frame (e.g. a hand at elbow + (0.3, 0, 0)).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ExtendedKeypoint {
    /// Keypoint name; must not clash with a link name.
    pub name: String,
    /// Parent link name.
    pub parent: String,
    /// Offset in the parent link's frame (m).
    pub offset: [f64; 3],
}

/// Named keypoint sets of a robot (links or extended keypoints): the env's defaults for what
/// it tracks (`env.bodies` overrides any of them).
#[derive(Debug, Clone, PartialEq, Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct BodySetNames {
    /// Keypoints tracked by body rewards, terminations, observations and metrics.
    pub tracked: Vec<String>,
    /// The subset of `tracked` that counts as lower body.
    pub lower: Vec<String>,
    /// VR keypoints (hands and head).
    pub vr: Vec<String>,
    /// Upper-body keypoints compared by the interaction reward and the partner summary.
    pub interaction: Vec<String>,
}

/// A robot config file as written. Names are resolved against a model by
/// [`RobotConfig::resolve`].
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobotConfig {
    /// Robot name.
    pub name: String,
    /// URDF file, relative to the config file (used by [`crate::Robot::from_config_file`]).
    #[serde(default)]
    pub urdf: Option<String>,
    /// Root (pelvis) height at spawn (m).
    pub spawn_height: f64,
    /// Link whose pose anchors tracking (e.g. `torso_link`).
    pub anchor_body: String,
    /// Foot links.
    pub feet: Vec<String>,
    /// PD target = default_pos + action_scale · action (a joint's own `action_scale` replaces it).
    pub action_scale: f64,
    /// Optional reflected rotor inertia for every actuated joint (kg·m²); a joint's own
    /// `armature` replaces it.
    #[serde(default)]
    pub armature: Option<f64>,
    /// Optional viscous damping for every actuated joint (N·m·s/rad); overrides URDF dynamics.
    #[serde(default)]
    pub joint_damping: Option<f64>,
    /// Per actuated joint (by name): default position and PD gains.
    pub joints: BTreeMap<String, JointConfig>,
    /// Lower-body joint names.
    #[serde(default)]
    pub lower_body_joints: Vec<String>,
    /// Upper-body joint names.
    #[serde(default)]
    pub upper_body_joints: Vec<String>,
    /// Extra keypoints fixed in link frames.
    #[serde(default)]
    pub extended_keypoints: Vec<ExtendedKeypoint>,
    /// `(robot keypoint, SMPL joint)` pairs used for retargeting.
    #[serde(default)]
    pub smpl_correspondence: Vec<(String, String)>,
    /// Link pairs excluded from self-collision.
    #[serde(default)]
    pub collision_excludes: Vec<(String, String)>,
    /// SMPL joint name → the link that carries that SMPL body part (a face's part is its
    /// dominant skinning joint): contact-aware retargeting's per-link contact masks. Either
    /// empty or all 24 SMPL joints.
    #[serde(default)]
    pub smpl_part_links: BTreeMap<String, String>,
    /// `(robot link, SMPL joint)` pairs for direct-copy retargeting (ExBody): the link whose
    /// world rotation copies that SMPL joint's, in file order.
    #[serde(default)]
    pub direct_copy_pairs: Vec<(String, String)>,
    /// The env's default keypoint sets for this robot.
    #[serde(default)]
    pub body_sets: Option<BodySetNames>,
    #[serde(skip)]
    source_name: String,
    /// The file's key paths and their lines (core's provenance), for errors found after typing.
    #[serde(skip)]
    spans: Option<interplay_core::config::Config>,
}

/// Per-joint tables in `q` order (see [`ResolvedConfig`]).
struct JointTables {
    default_q: Vec<f64>,
    kp: Vec<f64>,
    kd: Vec<f64>,
    armature: Vec<f64>,
    action_scale: Vec<f64>,
}

/// A config resolved against a model: everything by index, in model order.
#[derive(Debug, Clone, PartialEq)]
pub struct ResolvedConfig {
    /// Default joint positions, length dof, `q` order.
    pub default_q: Vec<f64>,
    /// Proportional gains, `q` order.
    pub kp: Vec<f64>,
    /// Derivative gains, `q` order.
    pub kd: Vec<f64>,
    /// Armature per joint (kg·m²), `q` order: the joint's own, else the config's, else 0.
    pub armature: Vec<f64>,
    /// Action scale per joint (rad per unit action), `q` order.
    pub action_scale: Vec<f64>,
    /// dof indices of the lower body.
    pub lower_body: Vec<usize>,
    /// dof indices of the upper body.
    pub upper_body: Vec<usize>,
    /// Link index of the anchor body.
    pub anchor_link: usize,
    /// Link indices of the feet.
    pub feet: Vec<usize>,
    /// All links (in link order) followed by the extended keypoints (in file order).
    pub keypoints: KeypointSet,
    /// `(keypoint index, SMPL joint index)` pairs, in file order.
    pub smpl_pairs: Vec<(usize, usize)>,
    /// Link index pairs excluded from self-collision.
    pub collision_excludes: Vec<(usize, usize)>,
    /// Link index per SMPL joint (SMPL order, 24) for contact masks; empty when the config
    /// gives no `smpl_part_links`.
    pub smpl_part_links: Vec<usize>,
    /// `(link index, SMPL joint index)` pairs of direct-copy retargeting, in file order.
    pub direct_copy_pairs: Vec<(usize, usize)>,
}

impl RobotConfig {
    /// Parses YAML text; `source_name` names the file in errors.
    pub fn from_yaml_str(text: &str, source_name: &str) -> Result<Self> {
        let mut config: RobotConfig =
            serde_saphyr::from_str(text).map_err(|e| RobotError::ConfigParse {
                file: source_name.to_owned(),
                message: e.to_string(),
            })?;
        config.source_name = source_name.to_owned();
        let spans =
            interplay_core::config::Config::from_yaml_str(text, source_name).map_err(|e| {
                RobotError::ConfigParse {
                    file: source_name.to_owned(),
                    message: e.to_string(),
                }
            })?;
        config.spans = Some(spans);
        Ok(config)
    }

    /// Reads and parses a YAML file.
    pub fn from_file(path: impl AsRef<Path>) -> Result<Self> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|source| RobotError::Io {
            path: path.to_owned(),
            source,
        })?;
        Self::from_yaml_str(&text, &path.display().to_string())
    }

    /// The file (or source name) this config was read from.
    pub fn source_name(&self) -> &str {
        &self.source_name
    }

    /// Checks every name against `model` and returns the config by index.
    pub fn resolve(&self, model: &RobotModel) -> Result<ResolvedConfig> {
        self.check_scalars()?;
        let joints = self.resolve_joints(model)?;
        let lower_body = self.dof_list(model, "lower_body_joints", &self.lower_body_joints)?;
        let upper_body = self.dof_list(model, "upper_body_joints", &self.upper_body_joints)?;
        self.check_split(model, &lower_body, &upper_body)?;
        let anchor_link = self.link(model, "anchor_body", &self.anchor_body)?;
        let feet = self
            .feet
            .iter()
            .map(|f| self.link(model, "feet", f))
            .collect::<Result<_>>()?;
        let keypoints = self.keypoints(model)?;
        let smpl_pairs = self.smpl_pairs(&keypoints)?;
        let collision_excludes = self
            .collision_excludes
            .iter()
            .map(|(a, b)| {
                let key = "collision_excludes";
                Ok((self.link(model, key, a)?, self.link(model, key, b)?))
            })
            .collect::<Result<_>>()?;
        let smpl_part_links = self.part_links(model)?;
        let direct_copy_pairs = self
            .direct_copy_pairs
            .iter()
            .map(|(link, smpl)| {
                let key = "direct_copy_pairs";
                Ok((self.link(model, key, link)?, self.smpl_joint(key, smpl)?))
            })
            .collect::<Result<_>>()?;
        if let Some(sets) = &self.body_sets {
            self.check_body_sets(sets, &keypoints)?;
        }
        Ok(ResolvedConfig {
            default_q: joints.default_q,
            kp: joints.kp,
            kd: joints.kd,
            armature: joints.armature,
            action_scale: joints.action_scale,
            lower_body,
            upper_body,
            anchor_link,
            feet,
            keypoints,
            smpl_pairs,
            collision_excludes,
            smpl_part_links,
            direct_copy_pairs,
        })
    }

    fn invalid(&self, key: &str, needle: &str, message: String) -> RobotError {
        RobotError::ConfigInvalid {
            file: self.source_name.clone(),
            line: self
                .spans
                .as_ref()
                .and_then(|c| c.locate(key, needle))
                .map_or(0, |o| match o {
                    interplay_core::config::Origin::File { line, .. } => *line as usize,
                    interplay_core::config::Origin::Override(_) => 0,
                }),
            key: key.to_owned(),
            message,
        }
    }

    fn check_scalars(&self) -> Result<()> {
        let checks = [
            ("action_scale", self.action_scale, self.action_scale > 0.0),
            (
                "spawn_height",
                self.spawn_height,
                self.spawn_height.is_finite(),
            ),
            (
                "armature",
                self.armature.unwrap_or(0.0),
                self.armature.unwrap_or(0.0) >= 0.0,
            ),
            (
                "joint_damping",
                self.joint_damping.unwrap_or(0.0),
                self.joint_damping.unwrap_or(0.0) >= 0.0,
            ),
        ];
        for (key, value, ok) in checks {
            if !ok {
                let message = format!("value {value} is out of range");
                return Err(self.invalid(key, &format!("{key}:"), message));
            }
        }
        Ok(())
    }

    /// Default pose, gains, armature and action scale in `q` order; every actuated joint
    /// exactly once.
    fn resolve_joints(&self, model: &RobotModel) -> Result<JointTables> {
        let n = model.dof();
        let mut t = JointTables {
            default_q: vec![0.0; n],
            kp: vec![0.0; n],
            kd: vec![0.0; n],
            armature: vec![self.armature.unwrap_or(0.0); n],
            action_scale: vec![self.action_scale; n],
        };
        for (name, jc) in &self.joints {
            let key = format!("joints.{name}");
            let dof = self.dof(model, &key, name)?;
            let limit = model.joints[model.actuated_joints()[dof]].limit;
            if !(limit.lower..=limit.upper).contains(&jc.default_pos) {
                let message = format!(
                    "default_pos {} is outside the joint limits [{}, {}]",
                    jc.default_pos, limit.lower, limit.upper
                );
                return Err(self.invalid(&key, name, message));
            }
            if !(jc.kp >= 0.0 && jc.kd >= 0.0) {
                let message = format!("gains kp {} / kd {} must be >= 0", jc.kp, jc.kd);
                return Err(self.invalid(&key, name, message));
            }
            if let Some(a) = jc.armature.filter(|a| !(a.is_finite() && *a >= 0.0)) {
                let message = format!("armature {a} must be finite and >= 0");
                return Err(self.invalid(&key, name, message));
            }
            if let Some(s) = jc.action_scale.filter(|s| !(s.is_finite() && *s > 0.0)) {
                let message = format!("action_scale {s} must be finite and > 0");
                return Err(self.invalid(&key, name, message));
            }
            (t.default_q[dof], t.kp[dof], t.kd[dof]) = (jc.default_pos, jc.kp, jc.kd);
            t.armature[dof] = jc.armature.unwrap_or(t.armature[dof]);
            t.action_scale[dof] = jc.action_scale.unwrap_or(t.action_scale[dof]);
        }
        if let Some(missing) = model
            .dof_names()
            .into_iter()
            .find(|n| !self.joints.contains_key(*n))
        {
            let message = format!("actuated joint '{missing}' has no entry");
            return Err(self.invalid("joints", "joints:", message));
        }
        Ok(t)
    }

    /// `smpl_part_links` by SMPL index: empty, or every SMPL joint naming a link.
    fn part_links(&self, model: &RobotModel) -> Result<Vec<usize>> {
        let key = "smpl_part_links";
        if self.smpl_part_links.is_empty() {
            return Ok(Vec::new());
        }
        if let Some(unknown) = self
            .smpl_part_links
            .keys()
            .find(|k| !SMPL_JOINT_NAMES.contains(&k.as_str()))
        {
            let message = format!(
                "unknown SMPL joint '{unknown}' (known: {})",
                SMPL_JOINT_NAMES.join(", ")
            );
            return Err(self.invalid(&format!("{key}.{unknown}"), unknown, message));
        }
        SMPL_JOINT_NAMES
            .iter()
            .map(|smpl| match self.smpl_part_links.get(*smpl) {
                Some(link) => self.link(model, &format!("{key}.{smpl}"), link),
                None => Err(self.invalid(
                    key,
                    "smpl_part_links:",
                    format!("SMPL joint '{smpl}' has no link (give all 24)"),
                )),
            })
            .collect()
    }

    fn check_body_sets(&self, sets: &BodySetNames, keypoints: &KeypointSet) -> Result<()> {
        let lists = [
            ("tracked", &sets.tracked),
            ("lower", &sets.lower),
            ("vr", &sets.vr),
            ("interaction", &sets.interaction),
        ];
        for (set, names) in lists {
            if let Some(n) = names.iter().find(|n| keypoints.index(n).is_none()) {
                let key = format!("body_sets.{set}");
                return Err(self.invalid(&key, n, format!("unknown keypoint '{n}'")));
            }
        }
        Ok(())
    }

    fn dof(&self, model: &RobotModel, key: &str, name: &str) -> Result<usize> {
        match model.joint_index(name) {
            None => Err(self.invalid(key, name, format!("unknown joint '{name}'"))),
            Some(j) if model.joints[j].kind == JointKind::Fixed => {
                Err(self.invalid(key, name, format!("joint '{name}' is fixed")))
            }
            Some(j) => Ok(model.dof_of_joint(j).unwrap_or(0)),
        }
    }

    fn link(&self, model: &RobotModel, key: &str, name: &str) -> Result<usize> {
        model
            .link_index(name)
            .ok_or_else(|| self.invalid(key, name, format!("unknown link '{name}'")))
    }

    fn dof_list(&self, model: &RobotModel, key: &str, names: &[String]) -> Result<Vec<usize>> {
        names.iter().map(|n| self.dof(model, key, n)).collect()
    }

    /// When a split is given, lower and upper must partition the actuated joints.
    fn check_split(&self, model: &RobotModel, lower: &[usize], upper: &[usize]) -> Result<()> {
        if lower.is_empty() && upper.is_empty() {
            return Ok(());
        }
        let mut count = vec![0usize; model.dof()];
        lower.iter().chain(upper).for_each(|&d| count[d] += 1);
        let names = model.dof_names();
        if let Some(d) = count.iter().position(|&c| c != 1) {
            let message = format!(
                "joint '{}' appears {} times in lower_body_joints + upper_body_joints (expected once)",
                names[d], count[d]
            );
            return Err(self.invalid("lower_body_joints", "lower_body_joints:", message));
        }
        Ok(())
    }

    fn keypoints(&self, model: &RobotModel) -> Result<KeypointSet> {
        let mut set = KeypointSet::links(model);
        let mut seen: HashSet<String> = set.points.iter().map(|p| p.name.clone()).collect();
        for ext in &self.extended_keypoints {
            let key = format!("extended_keypoints.{}", ext.name);
            let link = self.link(model, &key, &ext.parent)?;
            if !seen.insert(ext.name.clone()) {
                let message = format!("keypoint name '{}' is already used", ext.name);
                return Err(self.invalid(&key, &ext.name, message));
            }
            set.points.push(Keypoint {
                name: ext.name.clone(),
                link,
                offset: Vector3::from(ext.offset),
            });
        }
        Ok(set)
    }

    fn smpl_pairs(&self, keypoints: &KeypointSet) -> Result<Vec<(usize, usize)>> {
        let key = "smpl_correspondence";
        self.smpl_correspondence
            .iter()
            .map(|(robot, smpl)| {
                let k = keypoints.index(robot).ok_or_else(|| {
                    self.invalid(key, robot, format!("unknown keypoint '{robot}'"))
                })?;
                Ok((k, self.smpl_joint(key, smpl)?))
            })
            .collect()
    }

    fn smpl_joint(&self, key: &str, name: &str) -> Result<usize> {
        SMPL_JOINT_NAMES
            .iter()
            .position(|n| *n == name)
            .ok_or_else(|| self.invalid(key, name, format!("unknown SMPL joint '{name}'")))
    }
}
