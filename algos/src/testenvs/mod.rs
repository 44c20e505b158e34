//! Small reference tasks implementing [`interplay_core::env::VecMultiAgentEnv`], for validating
//! the learners: Gymnasium's Pendulum-v1 (1 agent), a 2-agent cooperative rendezvous, and its
//! variant for two agents of different spaces.

pub mod hetero;
pub mod pendulum;
pub mod rendezvous;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// The generator of env `e` under `seed` (stream `e` of ChaCha8 seeded with `seed`).
pub fn env_rng(seed: u64, e: usize) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(e as u64);
    rng
}
