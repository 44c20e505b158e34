//! [`Robot`]: a model together with its validated config.

use std::path::Path;

use crate::config::{JointOverride, ResolvedConfig, RobotConfig};
use crate::error::{Result, RobotError};
use crate::kinematics::KeypointSet;
use crate::model::RobotModel;

/// A robot model and its config, checked against each other by name.
#[derive(Debug, Clone)]
pub struct Robot {
    /// The kinematic model.
    pub model: RobotModel,
    /// The config as written.
    pub config: RobotConfig,
    resolved: ResolvedConfig,
}

impl Robot {
    /// Bundles a model and a config after resolving the config against the model.
    pub fn new(model: RobotModel, config: RobotConfig) -> Result<Self> {
        let resolved = config.resolve(&model)?;
        Ok(Robot {
            model,
            config,
            resolved,
        })
    }

    /// Loads a URDF and a robot config file.
    pub fn load(urdf_path: impl AsRef<Path>, config_path: impl AsRef<Path>) -> Result<Self> {
        let model = RobotModel::from_urdf_file(urdf_path)?;
        Self::new(model, RobotConfig::from_file(config_path)?)
    }

    /// Loads a robot config and the URDF its `urdf:` key names (relative to the config file).
    pub fn from_config_file(config_path: impl AsRef<Path>) -> Result<Self> {
        let config_path = config_path.as_ref();
        let config = RobotConfig::from_file(config_path)?;
        let Some(urdf) = config.urdf.as_deref() else {
            return Err(RobotError::ConfigInvalid {
                file: config_path.display().to_string(),
                line: 0,
                key: "urdf".into(),
                message: "missing; name the URDF file relative to this config".into(),
            });
        };
        let urdf_path = config_path.parent().unwrap_or(Path::new("")).join(urdf);
        Self::new(RobotModel::from_urdf_file(urdf_path)?, config)
    }

    /// This robot with some joints' default position and gains replaced (e.g. an experiment's
    /// `robot.joints`). A joint the model does not actuate, or a gain that is negative or not
    /// finite, is an error naming the joint.
    pub fn with_joint_overrides<'a>(
        &self,
        overrides: impl IntoIterator<Item = (&'a String, &'a JointOverride)>,
    ) -> Result<Self> {
        let mut config = self.config.clone();
        let file = config.source_name().to_owned();
        for (name, o) in overrides {
            let invalid = |message: String| RobotError::ConfigInvalid {
                file: file.clone(),
                line: 0,
                key: format!("joints.{name}"),
                message,
            };
            let Some(joint) = config.joints.get_mut(name) else {
                let known: Vec<&str> = self.config.joints.keys().map(String::as_str).collect();
                return Err(invalid(format!(
                    "no actuated joint of that name (known: {})",
                    known.join(", ")
                )));
            };
            for (key, value) in [("kp", o.kp), ("kd", o.kd)] {
                if let Some(v) = value.filter(|v| !(v.is_finite() && *v >= 0.0)) {
                    return Err(invalid(format!("{key} must be finite and >= 0, got {v}")));
                }
            }
            if let Some(v) = o.default_pos.filter(|v| !v.is_finite()) {
                return Err(invalid(format!("default_pos must be finite, got {v}")));
            }
            joint.default_pos = o.default_pos.unwrap_or(joint.default_pos);
            joint.kp = o.kp.unwrap_or(joint.kp);
            joint.kd = o.kd.unwrap_or(joint.kd);
        }
        Self::new(self.model.clone(), config)
    }

    /// The config resolved to indices in model order.
    pub fn resolved(&self) -> &ResolvedConfig {
        &self.resolved
    }

    /// All links followed by the config's extended keypoints.
    pub fn keypoints(&self) -> &KeypointSet {
        &self.resolved.keypoints
    }

    /// Default joint positions in `q` order.
    pub fn default_q(&self) -> &[f64] {
        &self.resolved.default_q
    }
}
