//! The built-in robots: the one place that maps a robot's name to its files.
//!
//! A robot is data: a URDF and a robot config under `assets/robots/<name>/`. The files are
//! embedded so the binary and the Python wheel carry them; adding a robot is adding its two
//! files and one line to [`BUILTIN`]. Every command that takes a robot name goes through
//! [`Robot::builtin`].

use std::path::Path;

use crate::config::RobotConfig;
use crate::error::{Result, RobotError};
use crate::model::RobotModel;
use crate::robot::Robot;

/// A built-in robot's embedded files.
#[derive(Debug, Clone, Copy)]
pub struct BuiltinRobot {
    /// The name experiments use (`robot.name`).
    pub name: &'static str,
    /// What it is, for `interplay robot list`.
    pub description: &'static str,
    /// The URDF text.
    pub urdf: &'static str,
    /// The robot config text.
    pub config: &'static str,
}

/// The H1's URDF (`assets/robots/h1/h1.urdf`).
pub const H1_URDF: &str = include_str!("../../../assets/robots/h1/h1.urdf");
/// The H1's robot config (`assets/robots/h1/h1.yaml`).
pub const H1_CONFIG_YAML: &str = include_str!("../../../assets/robots/h1/h1.yaml");

/// The robot an experiment uses when it names none.
pub const DEFAULT_ROBOT: &str = "h1";

/// Every built-in robot.
pub const BUILTIN: &[BuiltinRobot] = &[
    BuiltinRobot {
        name: "h1",
        description: "Unitree H1, 19 DoF, 51.4 kg (assets/robots/h1)",
        urdf: H1_URDF,
        config: H1_CONFIG_YAML,
    },
    BuiltinRobot {
        name: "g1",
        description: "Unitree G1, 29 DoF, 33.3 kg (assets/robots/g1)",
        urdf: include_str!("../../../assets/robots/g1/g1.urdf"),
        config: include_str!("../../../assets/robots/g1/g1.yaml"),
    },
];

/// The built-in robot called `name`.
pub fn builtin(name: &str) -> Result<&'static BuiltinRobot> {
    BUILTIN
        .iter()
        .find(|r| r.name == name)
        .ok_or_else(|| RobotError::UnknownBuiltin {
            name: name.to_owned(),
            known: builtin_names().join(", "),
        })
}

/// The built-in robots' names.
pub fn builtin_names() -> Vec<&'static str> {
    BUILTIN.iter().map(|r| r.name).collect()
}

impl BuiltinRobot {
    /// Its kinematic model.
    pub fn model(&self) -> Result<RobotModel> {
        RobotModel::from_urdf_str(self.urdf, &format!("{}.urdf (embedded)", self.name))
    }

    /// Its config as written.
    pub fn robot_config(&self) -> Result<RobotConfig> {
        RobotConfig::from_yaml_str(self.config, &format!("{}.yaml (embedded)", self.name))
    }

    /// The model and config, checked against each other.
    pub fn load(&self) -> Result<Robot> {
        Robot::new(self.model()?, self.robot_config()?)
    }
}

impl Robot {
    /// The built-in robot called `name` (see [`BUILTIN`]).
    pub fn builtin(name: &str) -> Result<Self> {
        builtin(name)?.load()
    }

    /// The built-in Unitree H1.
    pub fn h1() -> Self {
        // The embedded files are covered by the test suite; failing here is a build defect.
        #[allow(clippy::expect_used)]
        Self::builtin("h1").expect("built-in H1 loads")
    }
}

impl RobotModel {
    /// The built-in Unitree H1 model (19 revolute joints, 20 links, 51.437 kg).
    pub fn h1() -> Self {
        #[allow(clippy::expect_used)]
        builtin("h1")
            .and_then(BuiltinRobot::model)
            .expect("built-in H1 URDF is valid")
    }
}

impl RobotConfig {
    /// The built-in H1 config.
    pub fn h1() -> Self {
        #[allow(clippy::expect_used)]
        builtin("h1")
            .and_then(BuiltinRobot::robot_config)
            .expect("built-in H1 config parses")
    }
}

/// A robot named on a command line: a built-in name, a robot config `.yaml`/`.yml` (whose
/// `urdf:` key names the URDF), or a URDF (with the `<stem>.yaml` beside it when present).
#[derive(Debug, Clone)]
pub struct RobotTarget {
    /// Where it came from, for messages (`built-in h1`, a path).
    pub source: String,
    /// The kinematic model.
    pub model: RobotModel,
    /// The model with its config, when a config is known.
    pub robot: Option<Robot>,
}

impl RobotTarget {
    /// Resolves `target` (see [`RobotTarget`]).
    pub fn resolve(target: &str) -> Result<Self> {
        let with = |source: String, robot: Robot| RobotTarget {
            source,
            model: robot.model.clone(),
            robot: Some(robot),
        };
        if let Ok(builtin) = builtin(target) {
            return Ok(with(format!("built-in {target}"), builtin.load()?));
        }
        let path = Path::new(target);
        if !path.exists() {
            return Err(RobotError::UnknownTarget {
                target: target.to_owned(),
                known: builtin_names().join(", "),
            });
        }
        let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("");
        if ext == "yaml" || ext == "yml" {
            return Ok(with(target.to_owned(), Robot::from_config_file(path)?));
        }
        let model = RobotModel::from_urdf_file(path)?;
        let config = path.with_extension("yaml");
        if !config.exists() {
            return Ok(RobotTarget {
                source: target.to_owned(),
                model,
                robot: None,
            });
        }
        let robot = Robot::new(model, RobotConfig::from_file(&config)?)?;
        Ok(with(
            format!("{target} (config {})", config.display()),
            robot,
        ))
    }

    /// Whether `target` names a robot (a built-in name or an existing file) rather than, say,
    /// a clip.
    pub fn names_a_robot(target: &str) -> bool {
        builtin(target).is_ok() || Path::new(target).exists()
    }
}
