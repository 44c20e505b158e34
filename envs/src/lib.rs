//! interplay-envs: the interaction-tracking environment of the Harmanoid reproduction (two
//! humanoids in the paper's task, any number in general).
//!
//! - [`InteractionEnv`]: `n_envs` physics scenes implementing
//!   [`interplay_core::env::VecMultiAgentEnv`], one robot per agent of the clips (agents
//!   `humanoid_0`, `humanoid_1`, ...), task `interaction_tracking`: every robot tracks its
//!   motion of a [`ReferencePair`] from a reference state sampled uniformly or adaptively
//!   ([`sampling`]).
//! - [`obs`]: the observation-term registry (`policy` / `critic` groups and the global state).
//! - [`rewards`]: the reward-module trait, registry and built-in terms (HOVER, BeyondMimic,
//!   regularizers, the paper's interaction reward and contact reward/penalty).
//! - [`curriculum`], [`terminations`], [`metrics`] (success rate, E_g-MPJPE, E_MPJPE, E_acc,
//!   E_vel, Contact F1, per category), [`config`] (the `env:` section of an experiment).
//! - [`scripted`]: FK-built reference pairs (tests, benchmarks, built-in default).
//!
//! # Step order
//! For every env, in one rayon task (scenes share nothing, so results are bit-identical for
//! any thread count; shared state such as adaptive-sampling bins is updated serially after
//! the parallel section, in env order):
//! 1. **action**: PD targets = default + action_scale × action, every robot;
//! 2. **physics**: `decimation` × physics steps (one control step);
//! 3. **terminations** against the current reference frame k;
//! 4. **rewards** against frame k (weights × curriculum scales; per-term episode sums);
//! 5. **reset** if the episode ended (termination, time limit or clip end): final observations
//!    are written first, then the reference state is set from a sampled frame k0;
//! 6. **advance the reference** (k ← k + 1; after a reset k ← k0 + 1);
//! 7. **observations** of the new state with the targets of frame k.
//!
//! So the observation shows the target the next step is rewarded against, as in mjlab.
//!
//! Conventions: world z-up, SI units; in-memory rotations are nalgebra `UnitQuaternion`
//! (i, j, k, w storage); files store quaternions w, x, y, z.

pub mod bench;
pub mod bodies;
pub mod config;
pub mod context;
pub mod curriculum;
pub mod env;
pub mod error;
pub mod math;
pub mod metrics;
pub mod obs;
pub mod reference;
#[cfg(feature = "retarget")]
pub mod retarget;
pub mod rewards;
pub mod sampling;
pub mod scripted;
pub mod terminations;

pub use config::{ClipSelection, EnvConfig};
pub use env::InteractionEnv;
pub use error::{EnvsError, Result};
pub use interplay_robot::RobotMotion;
pub use metrics::{AgentOutcome, EpisodeOutcome, EpisodeRecord, EvalReport, EvalSummary};
pub use reference::{BodyFrame, ReferencePair, ReferenceTrack};
