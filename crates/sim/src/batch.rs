//! Batches of independent scenes stepped in parallel with rayon.
//!
//! Each scene is simulated by exactly one thread per step and scenes share nothing, so the
//! results do not depend on the number of threads or on scheduling.

use rayon::prelude::*;

use crate::backend::{Backend, SceneSpec};
use crate::error::SimError;
use crate::health::Health;

/// M independent scenes of the same backend.
pub struct SceneBatch<B: Backend> {
    scenes: Vec<B>,
}

impl<B: Backend> SceneBatch<B> {
    /// Builds one scene per spec.
    pub fn new(specs: &[SceneSpec]) -> Result<Self, SimError> {
        let scenes = specs.iter().map(B::new).collect::<Result<Vec<_>, _>>()?;
        Ok(SceneBatch { scenes })
    }

    /// Wraps already-built scenes.
    pub fn from_scenes(scenes: Vec<B>) -> Self {
        SceneBatch { scenes }
    }

    /// Number of scenes.
    pub fn len(&self) -> usize {
        self.scenes.len()
    }

    /// True when the batch holds no scene.
    pub fn is_empty(&self) -> bool {
        self.scenes.is_empty()
    }

    /// The scenes.
    pub fn scenes(&self) -> &[B] {
        &self.scenes
    }

    /// The scenes, mutably (to set actions or states).
    pub fn scenes_mut(&mut self) -> &mut [B] {
        &mut self.scenes
    }

    /// Advances every healthy scene by one control step in parallel (on the current rayon
    /// pool) and returns each scene's health. Unhealthy scenes are left untouched.
    pub fn step(&mut self) -> Vec<Health> {
        self.scenes
            .par_iter_mut()
            .map(|s| {
                if s.health().is_healthy() {
                    // The outcome is recorded in the scene's health.
                    let _ = s.step();
                }
                s.health().clone()
            })
            .collect()
    }

    /// Resets every unhealthy scene; returns how many were reset.
    pub fn reset_unhealthy(&mut self) -> usize {
        let mut n = 0;
        for s in self.scenes.iter_mut().filter(|s| !s.health().is_healthy()) {
            s.reset();
            n += 1;
        }
        n
    }
}
