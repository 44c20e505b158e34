//! `cargo bench -p interplay-human --bench contacts [-- --frames N] [-- --dump FILE.npz]`:
//! times per-frame mesh–mesh contact between two deforming built-in bodies, optionally
//! writing the posed frames for `benchmarks/trimesh_compare.py`.

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let value = |flag: &str| {
        args.iter()
            .position(|a| a == flag)
            .and_then(|i| args.get(i + 1))
            .cloned()
    };
    let frames = value("--frames")
        .map(|s| s.parse())
        .transpose()?
        .unwrap_or(30);
    let scenes = interplay_human::bench::scenes(frames)?;
    if let Some(path) = value("--dump") {
        interplay_human::bench::dump_scenes(&scenes, std::path::Path::new(&path))?;
    }
    let penetration = !args.iter().any(|a| a == "--no-penetration");
    print!(
        "{}",
        interplay_human::bench::report(&interplay_human::bench::time_scenes(&scenes, penetration))
    );
    Ok(())
}
