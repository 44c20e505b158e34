//! interplay-human: body models, skinning, two-person motion clips, contact detection.
