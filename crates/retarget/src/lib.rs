//! interplay-retarget: turn a pair of human motions into a pair of robot reference motions.
//!
//! Stages (see `ARCHITECTURE.md` and the module docs):
//! - [`shape_fit`]: PHC shape fit of the body to the robot (optionally regularised, Harmanoid);
//! - [`targets`]: the human motion on the robot-shaped body (keypoint targets);
//! - [`motion_fit`]: PHC per-frame motion fit, with the [`interaction`] term for PHC + IC;
//! - [`collide`]: the robots' collision shapes (grounding, penetration, link distances);
//! - [`contact_map`] and [`robot_refine`]: Harmanoid's contact-aware root offset and masks;
//! - [`direct_copy`]: ExBody's rotation copy;
//! - [`context`]: what every method shares (the robot and body, a prepared clip, the result);
//! - [`methods`]: the [`Retargeter`] trait, the method registry and the four built-in methods;
//! - [`quality`]: the quality report; [`reference`]: the npz export; [`pipeline`]: many clips
//!   in parallel with caching; [`bench`]: frames/s per method and stage.
//!
//! Conventions: world z-up, SI units; in-memory rotations are nalgebra `UnitQuaternion`
//! (`i, j, k, w` storage); files store quaternions `w, x, y, z`.

pub mod bench;
pub mod collide;
pub mod contact_map;
pub mod context;
pub mod direct_copy;
pub mod error;
pub mod interaction;
pub mod methods;
pub mod motion_fit;
pub mod pipeline;
pub mod quality;
pub mod reference;
pub mod robot_refine;
pub mod shape_fit;
pub mod smooth;
pub mod so3;
pub mod targets;

pub use context::{Method, PairResult, PreparedClip, RetargetContext, StageTimes};
pub use error::{Result, RetargetError};
pub use methods::{
    DirectCopy, Harmanoid, MethodKind, Phc, PhcIc, RetargetParams, Retargeter,
    register_retarget_method, retarget_methods, retargeter,
};
