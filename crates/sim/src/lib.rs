//! interplay-sim: physics scenes of robots in rapier3d.
