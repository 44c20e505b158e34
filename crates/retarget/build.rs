//! Hashes this crate's sources, and those of the workspace crates its results depend on (core's
//! Adam, the human body model, the robot's kinematics), into `RETARGET_SOURCE_HASH`, so the
//! reference cache (keyed by every input of a retargeting) is invalidated by any code change,
//! not only by a version bump.

use std::path::Path;

use sha2::{Digest, Sha256};

fn main() {
    let mut files = Vec::new();
    for dir in ["src", "../core/src", "../human/src", "../robot/src"] {
        collect(Path::new(dir), &mut files);
    }
    files.sort();
    let mut h = Sha256::new();
    for f in &files {
        println!("cargo:rerun-if-changed={}", f.display());
        h.update(f.to_string_lossy().as_bytes());
        h.update(std::fs::read(f).unwrap_or_default());
    }
    let hex: String = h.finalize().iter().map(|b| format!("{b:02x}")).collect();
    println!("cargo:rustc-env=RETARGET_SOURCE_HASH={hex}");
}

fn collect(dir: &Path, out: &mut Vec<std::path::PathBuf>) {
    let Ok(read) = std::fs::read_dir(dir) else {
        return;
    };
    for entry in read.flatten() {
        let path = entry.path();
        if path.is_dir() {
            collect(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}
