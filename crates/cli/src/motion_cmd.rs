//! `interplay motion list|info|export`, `interplay contacts` and `interplay bench contacts`:
//! thin wrappers over `interplay-human`.

use anyhow::Context;
use interplay_human::BuiltinBody;
use interplay_human::body::BodyModel;
use interplay_human::clip::TwoPersonClip;
use interplay_human::contact::{ContactDetector, DEFAULT_EPS, MeshTopology};
use interplay_human::library;
use interplay_human::loaders::{clip_npz, load_any};
use interplay_human::skeleton::part_of;
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::Path;

/// Lists the built-in library and, if given, the clips in `dir` (our clip npz files and
/// Inter-X sequence folders holding `P1.npz` and `P2.npz`).
pub fn list(dir: Option<&Path>) -> anyhow::Result<String> {
    let mut out = String::new();
    let names = library::clip_names(library::DEFAULT_VARIANTS);
    writeln!(
        out,
        "built-in library (seed {}, {} clips, {} fps):",
        library::DEFAULT_SEED,
        names.len(),
        library::FPS
    )?;
    for cat in library::CATEGORIES {
        let of_cat: Vec<&str> = names
            .iter()
            .filter(|n| n.rsplit_once('_').is_some_and(|(c, _)| c == cat))
            .map(String::as_str)
            .collect();
        writeln!(out, "  {cat:<22} {}", of_cat.join(" "))?;
    }
    if let Some(dir) = dir {
        writeln!(out, "{}:", dir.display())?;
        let mut entries: Vec<_> = std::fs::read_dir(dir)
            .with_context(|| format!("reading {}", dir.display()))?
            .filter_map(Result::ok)
            .map(|e| e.path())
            .collect();
        entries.sort();
        for p in entries {
            if p.is_dir() && p.join("P1.npz").exists() && p.join("P2.npz").exists() {
                let name = p
                    .file_name()
                    .map(|n| n.to_string_lossy().into_owned())
                    .unwrap_or_default();
                let cat = interplay_human::loaders::interx::category_of(&name).unwrap_or("?");
                writeln!(out, "  {:<40} Inter-X, {cat}", p.display())?;
            } else if p.extension().is_some_and(|e| e == "npz") {
                match clip_npz::load_clip(&p) {
                    Ok(c) => writeln!(
                        out,
                        "  {:<40} {} ({}, {} frames)",
                        p.display(),
                        c.name,
                        c.category,
                        c.num_frames()
                    )?,
                    Err(e) => writeln!(out, "  {:<40} not a clip: {e}", p.display())?,
                }
            }
        }
    }
    Ok(out)
}

/// Summary of one clip (built-in name, clip npz file or Inter-X folder).
pub fn info(clip: &str) -> anyhow::Result<String> {
    let c = load_any(clip)?;
    let mut out = String::new();
    writeln!(out, "name      {}", c.name)?;
    writeln!(out, "category  {}", c.category)?;
    writeln!(out, "source    {}", c.source)?;
    writeln!(out, "fps       {}", c.fps)?;
    writeln!(out, "frames    {} ({:.2} s)", c.num_frames(), c.duration())?;
    let j0 = |i: usize| BuiltinBody::shared().rest_joints(&c.persons[i].betas)[0];
    for (i, p) in c.persons.iter().enumerate() {
        let pelvis: Vec<_> = p.frames.iter().map(|f| f.trans + j0(i)).collect();
        let travel = pelvis
            .first()
            .zip(pelvis.last())
            .map_or(0.0, |(a, b)| (b - a).norm());
        let betas: Vec<String> = p.betas.iter().map(|b| format!("{b:.2}")).collect();
        writeln!(
            out,
            "person {i}  betas [{}], pelvis travel {travel:.2} m",
            betas.join(", ")
        )?;
    }
    Ok(out)
}

/// Writes a clip to our clip npz format.
pub fn export(clip: &str, out: &Path) -> anyhow::Result<()> {
    let c = load_any(clip)?;
    clip_npz::save_clip(&c, out).with_context(|| format!("exporting `{clip}`"))?;
    Ok(())
}

/// Per-frame contact summary between the two people, on the built-in body.
pub fn contacts(clip: &str) -> anyhow::Result<String> {
    let c = load_any(clip)?;
    let lines = contact_lines(&c)?;
    Ok(lines.join("\n") + "\n")
}

fn contact_lines(c: &TwoPersonClip) -> anyhow::Result<Vec<String>> {
    let body = BuiltinBody::shared();
    let topo = MeshTopology::of_body(body);
    let mut det = ContactDetector::new(topo.clone(), topo, DEFAULT_EPS);
    let shaped = [
        body.shaped(&c.persons[0].betas),
        body.shaped(&c.persons[1].betas),
    ];
    let mut lines = vec![format!(
        "{}: {} frames, eps {} mm; parts person0<->person1 (face pairs)",
        c.name,
        c.num_frames(),
        DEFAULT_EPS * 1e3
    )];
    for t in 0..c.num_frames() {
        let a = body.pose(&shaped[0], &c.persons[0].frames[t]);
        let b = body.pose(&shaped[1], &c.persons[1].frames[t]);
        let f = det
            .try_detect(&a.vertices, &b.vertices)
            .map_err(|e| anyhow::anyhow!("{}: frame {t}: {e}", c.name))?;
        let mut parts: BTreeMap<(&str, &str), usize> = BTreeMap::new();
        for p in &f.parts {
            *parts
                .entry((part_of(p.joint_a), part_of(p.joint_b)))
                .or_default() += p.face_pairs;
        }
        let desc: Vec<String> = parts
            .iter()
            .map(|((a, b), n)| format!("{a}<->{b} ({n})"))
            .collect();
        lines.push(format!(
            "frame {t:4} t={:6.3}s pairs {:5} penetration {:5.1} mm  {}",
            t as f64 / c.fps,
            f.pairs.len(),
            f.penetration * 1e3,
            if desc.is_empty() {
                "-".to_string()
            } else {
                desc.join(", ")
            }
        ));
    }
    Ok(lines)
}

/// Times the per-frame contact query on two deforming built-in bodies (see
/// `benchmarks/trimesh_compare.py` for the side-by-side with trimesh + python-fcl).
pub fn bench_contacts() -> anyhow::Result<String> {
    let scenes = interplay_human::bench::scenes(30)?;
    let timings = interplay_human::bench::time_scenes(&scenes, true);
    Ok(interplay_human::bench::report(&timings))
}
