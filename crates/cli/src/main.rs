//! The `interplay` command-line tool.

fn main() {}
