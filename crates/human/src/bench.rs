//! The contact benchmark behind `interplay bench contacts` and `benchmarks/trimesh_compare.py`:
//! per-frame mesh–mesh contact between two built-in bodies (≈7k vertices each) deforming
//! every frame, on a deep-contact scene (hug) and a light-touch scene (handshake).

use crate::body::BodyModel;
use crate::builtin_body::BuiltinBody;
use crate::contact::{ContactDetector, DEFAULT_EPS, MeshTopology};
use crate::error::Result;
use crate::library;
use crate::npz::NpzOut;
use nalgebra::Vector3;
use std::path::Path;
use std::time::Instant;

/// Scenes: (label, built-in clip, first frame).
pub const SCENES: [(&str, &str, usize); 2] = [
    ("hug (deep)", "hug_00", 70),
    ("handshake (light)", "handshake_00", 70),
];

/// Posed vertices of both bodies for consecutive frames of one scene.
pub struct SceneFrames {
    /// Scene label.
    pub label: String,
    /// Per frame: person 0's and person 1's vertices.
    pub frames: Vec<[Vec<Vector3<f64>>; 2]>,
}

/// Result of timing one scene.
#[derive(Debug, Clone)]
pub struct SceneTiming {
    /// Scene label.
    pub label: String,
    /// Frames timed.
    pub frames: usize,
    /// Median milliseconds per frame of the contact query (refit + candidates + exact
    /// triangle tests + penetration).
    pub median_ms: f64,
    /// Fastest frame (ms).
    pub min_ms: f64,
    /// Mean face pairs within ε per frame.
    pub mean_pairs: f64,
}

/// Skins `count` frames of each scene.
pub fn scenes(count: usize) -> Result<Vec<SceneFrames>> {
    let body = BuiltinBody::shared();
    SCENES
        .iter()
        .map(|(label, name, start)| {
            let clip = library::by_name(name)?;
            let shaped = [
                body.shaped(&clip.persons[0].betas),
                body.shaped(&clip.persons[1].betas),
            ];
            let end = (start + count).min(clip.num_frames());
            let frames = (*start..end)
                .map(|t| [0, 1].map(|i| body.pose(&shaped[i], &clip.persons[i].frames[t]).vertices))
                .collect();
            Ok(SceneFrames {
                label: label.to_string(),
                frames,
            })
        })
        .collect()
}

/// Times the contact query on each scene (on rayon's pool: `RAYON_NUM_THREADS=1` for one
/// thread; the BVHs are built on a warm-up frame).
pub fn time_scenes(scenes: &[SceneFrames], penetration: bool) -> Vec<SceneTiming> {
    let topo = MeshTopology::of_body(BuiltinBody::shared());
    scenes
        .iter()
        .map(|s| {
            let mut det = ContactDetector::new(topo.clone(), topo.clone(), DEFAULT_EPS);
            det.penetration = penetration;
            det.detect(&s.frames[0][0], &s.frames[0][1]);
            let mut ms = Vec::with_capacity(s.frames.len());
            let mut pairs = 0usize;
            for f in &s.frames {
                let t0 = Instant::now();
                let c = det.detect(&f[0], &f[1]);
                ms.push(t0.elapsed().as_secs_f64() * 1e3);
                pairs += c.pairs.len();
            }
            ms.sort_by(f64::total_cmp);
            SceneTiming {
                label: s.label.clone(),
                frames: ms.len(),
                median_ms: ms[ms.len() / 2],
                min_ms: ms[0],
                mean_pairs: pairs as f64 / ms.len().max(1) as f64,
            }
        })
        .collect()
}

/// Writes the scenes for an external tool: `faces` (F, 3) int64, and per scene `k`:
/// `scene{k}_a`, `scene{k}_b` (N, V, 3) float64 and `scene{k}_label` (UTF-8 bytes).
pub fn dump_scenes(scenes: &[SceneFrames], path: &Path) -> Result<()> {
    let body = BuiltinBody::shared();
    let mut out = NpzOut::new();
    let faces: Vec<i64> = body.faces().iter().flatten().map(|&i| i as i64).collect();
    out.i64("faces", &[body.faces().len(), 3], faces)?;
    let nv = body.lbs().num_vertices();
    for (k, s) in scenes.iter().enumerate() {
        for (i, tag) in ["a", "b"].iter().enumerate() {
            let data = s
                .frames
                .iter()
                .flat_map(|f| f[i].iter().flat_map(|v| [v.x, v.y, v.z]))
                .collect();
            out.f64(&format!("scene{k}_{tag}"), &[s.frames.len(), nv, 3], data)?;
        }
        out.utf8(&format!("scene{k}_label"), &s.label);
    }
    out.write(path)
}

/// Human-readable report lines.
pub fn report(timings: &[SceneTiming]) -> String {
    let body = BuiltinBody::shared();
    let mut s = format!(
        "contacts: two built-in bodies, {} vertices / {} faces each, eps {} mm, {} thread(s)\n",
        body.lbs().num_vertices(),
        body.faces().len(),
        DEFAULT_EPS * 1e3,
        rayon::current_num_threads()
    );
    for t in timings {
        s += &format!(
            "interplay {:<20} {:>8.3} ms/frame median ({:.3} min) over {} frames, {:.0} face pairs/frame\n",
            t.label, t.median_ms, t.min_ms, t.frames, t.mean_pairs
        );
    }
    s
}
