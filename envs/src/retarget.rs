//! Conversion from `interplay-retarget`'s output into the env's [`ReferencePair`].

use interplay_retarget::PairResult;

use crate::error::{EnvsError, Result};
use crate::reference::{ReferenceMotion, ReferencePair};

impl ReferencePair {
    /// A pair from a retargeted result: its two robot motions (`dof` joints per frame, robot
    /// `q` order) at `fps`, with per-agent contact masks `[agent][frame][link]` (e.g. from
    /// `interplay_retarget::contact_map::contact_masks`).
    pub fn from_retarget(
        name: &str,
        category: &str,
        fps: f64,
        result: &PairResult,
        masks: [Vec<Vec<bool>>; 2],
        dof: usize,
    ) -> Result<Self> {
        let mut agents: [ReferenceMotion; 2] = Default::default();
        for (a, (motion, mask)) in result.motions.iter().zip(masks).enumerate() {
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
            agents[a] = ReferenceMotion {
                root_pos: motion.root_pos.clone(),
                root_rot: motion.root_rot.clone(),
                joint_pos: motion.q.chunks(dof).map(<[f64]>::to_vec).collect(),
                contact: mask,
            };
        }
        Ok(ReferencePair {
            name: name.into(),
            category: category.into(),
            fps,
            agents,
        })
    }
}
