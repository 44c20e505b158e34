//! interplay-human: the human side of the pipeline.
//!
//! - [`body`]: the [`body::BodyModel`] trait, with an SMPL-format file loader
//!   ([`body::SmplModel`], [`smpl`]) and the embedded [`builtin_body::BuiltinBody`];
//! - [`lbs`]: linear blend skinning with shape and pose blend shapes;
//! - [`clip`]: two-person motion clips (resampling, cropping, mirroring, y-up → z-up);
//! - [`loaders`]: Inter-X, AMASS-style and our own clip npz files;
//! - [`library`]: the built-in library of procedurally generated interaction clips;
//! - [`contact`]: mesh–mesh contact detection between two skinned bodies.
//!
//! Conventions: world z-up, x forward, metres, radians; poses are SMPL axis-angles; body
//! models keep SMPL's own rest frame (y up, facing +z). In-memory quaternions are
//! nalgebra's `UnitQuaternion`; files store quaternions `w, x, y, z`.

pub mod bench;
pub mod body;
pub mod builtin_body;
pub mod clip;
pub mod contact;
pub mod error;
mod face_bvh;
pub mod lbs;
pub mod library;
pub mod loaders;
pub mod npz;
pub mod rotation;
pub mod skeleton;
pub mod smpl;
pub mod tri_dist;

pub use body::{BodyModel, BodyPose, SmplModel};
pub use builtin_body::BuiltinBody;
pub use error::{HumanError, Result};
