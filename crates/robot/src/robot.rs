//! [`Robot`]: a model together with its validated config.

use std::path::Path;

use crate::config::{ResolvedConfig, RobotConfig};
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

    /// The embedded Unitree H1 model and config.
    pub fn h1() -> Self {
        // Both assets are embedded and covered by the test suite.
        #[allow(clippy::expect_used)]
        Self::new(RobotModel::h1(), RobotConfig::h1()).expect("embedded H1 config matches model")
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
