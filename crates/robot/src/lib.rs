//! interplay-robot: URDF robot models, forward kinematics and Jacobians.
