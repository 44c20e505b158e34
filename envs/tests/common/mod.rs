//! Helpers shared by the env's integration tests.

/// The width of `term` in an observation layout.
pub fn dim_of(layout: &[(&str, usize)], term: &str) -> usize {
    layout
        .iter()
        .find(|(n, _)| *n == term)
        .map(|(_, d)| *d)
        .unwrap_or_else(|| panic!("no term `{term}`"))
}

/// Where `term` starts in an observation row of this layout.
pub fn offset_of(layout: &[(&str, usize)], term: &str) -> usize {
    layout
        .iter()
        .take_while(|(n, _)| *n != term)
        .map(|(_, d)| d)
        .sum()
}
