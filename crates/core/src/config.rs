//! Layered YAML configuration (filled in by the configuration work).
