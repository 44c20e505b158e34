//! interplay-algos: PPO and MAPPO learners.
