//! Conversion from `interplay-retarget`'s output into the env's [`ReferencePair`].

use interplay_retarget::PairResult;

use crate::error::{EnvsError, Result};
use crate::reference::ReferencePair;

impl ReferencePair {
    /// A pair from a retargeted result: its robot motions (`dof` joints per frame, robot `q`
    /// order) at `fps`, with per-agent contact masks `[agent][frame][link]`, one per motion
    /// (e.g. from `interplay_retarget::contact_map::contact_masks`).
    pub fn from_retarget(
        name: &str,
        category: &str,
        fps: f64,
        result: &PairResult,
        masks: Vec<Vec<Vec<bool>>>,
        dof: usize,
    ) -> Result<Self> {
        let mut agents = result.motions.to_vec();
        if masks.len() != agents.len() {
            return Err(EnvsError::reference(
                name,
                format!(
                    "{} contact masks for {} robot motions",
                    masks.len(),
                    agents.len()
                ),
            ));
        }
        for (a, (motion, mask)) in agents.iter_mut().zip(masks).enumerate() {
            let t = motion.frames();
            if dof == 0 || motion.q.len() != t * dof {
                return Err(EnvsError::reference(
                    name,
                    format!(
                        "agent {a}: {} joint values for {t} frames of {dof} joints",
                        motion.q.len()
                    ),
                ));
            }
            motion.contact = mask;
        }
        Ok(ReferencePair {
            name: name.into(),
            category: category.into(),
            fps,
            agents,
        })
    }
}
