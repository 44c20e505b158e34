//! Embeds the experiment YAMLs (`experiments/`) and the robot assets (`assets/robots/`) of the
//! repository in the native module, so an installed wheel carries them without a second copy
//! in the source tree: `interplay._core.bundled_files()` lists them and the Python package
//! writes them out once into a user cache directory (`interplay._bundle`).

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// The folders embedded, relative to the repository root, and the file endings kept.
const ROOTS: [(&str, &[&str]); 2] = [
    ("experiments", &["yaml", "yml"]),
    ("assets/robots", &["urdf", "yaml", "yml", "md", "py", "xml"]),
];

fn walk(dir: &Path, exts: &[&str], out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for entry in entries.flatten() {
        let path = entry.path();
        if path.is_dir() {
            walk(&path, exts, out);
        } else if path
            .extension()
            .and_then(|e| e.to_str())
            .is_some_and(|e| exts.contains(&e))
        {
            out.push(path);
        }
    }
}

/// FNV-1a (64 bit): a content hash of the bundle that needs no dependency.
fn fnv1a(hash: &mut u64, bytes: &[u8]) {
    for b in bytes {
        *hash ^= u64::from(*b);
        *hash = hash.wrapping_mul(0x0100_0000_01b3);
    }
}

fn main() {
    let manifest = PathBuf::from(std::env::var("CARGO_MANIFEST_DIR").expect("set by cargo"));
    let repo = manifest.join("../..");
    let mut files = Vec::new();
    for (root, exts) in ROOTS {
        let dir = repo.join(root);
        println!("cargo:rerun-if-changed={}", dir.display());
        walk(&dir, exts, &mut files);
    }
    files.sort();
    let mut hash = 0xcbf2_9ce4_8422_2325_u64;
    let mut table = String::from(
        "/// `(path relative to the repository root, content)` of every embedded file.\n",
    );
    table.push_str("pub static FILES: &[(&str, &str)] = &[\n");
    for path in &files {
        let rel = path
            .strip_prefix(&repo)
            .expect("walked under the repository")
            .to_string_lossy()
            .replace('\\', "/");
        let text = std::fs::read(path).expect("readable bundle file");
        fnv1a(&mut hash, rel.as_bytes());
        fnv1a(&mut hash, &text);
        let abs = path.canonicalize().expect("existing bundle file");
        writeln!(
            table,
            "    ({rel:?}, include_str!({:?})),",
            abs.display().to_string()
        )
        .expect("write to a String");
    }
    table.push_str("];\n");
    writeln!(
        table,
        "/// FNV-1a hash of the embedded paths and contents.\npub const HASH: &str = \"{hash:016x}\";"
    )
    .expect("write to a String");
    let out = PathBuf::from(std::env::var("OUT_DIR").expect("set by cargo")).join("bundle.rs");
    std::fs::write(&out, table).expect("writable OUT_DIR");
}
