//! File I/O rules shared by every crate: writes that never leave a half-written file
//! behind, names from users or files that cannot leave their folder, and reads with a size
//! limit.

use std::fs::File;
use std::io::{BufWriter, Read, Write};
use std::path::{Path, PathBuf};

/// Writes `bytes` to `path` atomically: a temporary file in the same directory is
/// written, flushed to disk and renamed over `path`. A crash leaves either the old
/// file or the new one, never a torn mix.
pub fn write_atomic(path: impl AsRef<Path>, bytes: impl AsRef<[u8]>) -> std::io::Result<()> {
    write_atomic_with(path, |w| w.write_all(bytes.as_ref()))
}

/// [`write_atomic`] for content produced by a writer (an encoder, a serializer).
pub fn write_atomic_with(
    path: impl AsRef<Path>,
    write: impl FnOnce(&mut BufWriter<File>) -> std::io::Result<()>,
) -> std::io::Result<()> {
    let file = AtomicFile::create(path)?;
    let mut w = BufWriter::new(file.writer()?);
    write(&mut w)?;
    w.flush()?;
    drop(w);
    file.commit()
}

/// A file being written atomically: everything goes to a hidden temporary sibling
/// (`tempfile`, created exclusively, so two writers never share one), and
/// [`AtomicFile::commit`] syncs it, renames it over the target and syncs the folder. Dropped
/// without a commit (an error, a panic), the temporary file is removed and the target is
/// untouched.
#[derive(Debug)]
pub struct AtomicFile {
    path: PathBuf,
    tmp: tempfile::NamedTempFile,
}

impl AtomicFile {
    /// Starts writing `path` (its directory must exist).
    pub fn create(path: impl AsRef<Path>) -> std::io::Result<Self> {
        let path = path.as_ref().to_path_buf();
        let name = path
            .file_name()
            .map_or_else(|| "file".into(), |n| n.to_string_lossy().into_owned());
        let prefix = format!(".{name}.");
        let mut builder = tempfile::Builder::new();
        builder.prefix(&prefix).suffix(".tmp");
        // tempfile creates 0600 files; ask for what `File::create` gives (0666 less the umask).
        #[cfg(unix)]
        builder.permissions(std::os::unix::fs::PermissionsExt::from_mode(0o666));
        let tmp = builder.tempfile_in(parent_dir(&path))?;
        Ok(Self { path, tmp })
    }

    /// A handle to the temporary file, for writers that must own theirs (encoders).
    pub fn writer(&self) -> std::io::Result<File> {
        self.tmp.as_file().try_clone()
    }

    /// The file this will become.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Flushes the data to disk and renames the temporary file over the target. Writers
    /// handed out by [`AtomicFile::writer`] must be flushed first.
    pub fn commit(self) -> std::io::Result<()> {
        self.tmp.as_file().sync_all()?;
        self.tmp.persist(&self.path).map_err(|e| e.error)?;
        // The rename is durable only once the folder's entry is on disk too.
        #[cfg(unix)]
        File::open(parent_dir(&self.path))?.sync_all()?;
        Ok(())
    }
}

/// The folder `path` is in (`.` for a bare file name).
fn parent_dir(path: &Path) -> &Path {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    }
}

/// The longest name [`check_name`] accepts.
pub const MAX_NAME_LEN: usize = 128;

/// Checks that `name` (a run id, a file stem given by a user) is one plain path component:
/// not empty, not `.` or `..`, no path separator, no NUL or control characters, at most
/// [`MAX_NAME_LEN`] bytes. Joined to a folder it therefore stays inside that folder.
pub fn check_name(name: &str) -> Result<(), BadName> {
    let reason = if name.is_empty() {
        "must not be empty"
    } else if name == "." || name == ".." {
        "must not be `.` or `..`"
    } else if name.contains(['/', '\\']) {
        "must not contain a path separator"
    } else if name.chars().any(char::is_control) {
        "must not contain control characters"
    } else if name.len() > MAX_NAME_LEN {
        "is too long (at most 128 bytes)"
    } else {
        return Ok(());
    };
    Err(BadName {
        name: name.to_owned(),
        reason,
    })
}

/// Why [`check_name`] refused a name.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("`{}` {reason}", name.escape_debug())]
pub struct BadName {
    /// The name as given.
    pub name: String,
    /// What is wrong with it.
    pub reason: &'static str,
}

/// `name` made into one safe file name, for names that come from data files (clip names):
/// every character other than ASCII letters, digits, `-`, `_` and `.` becomes `_`, leading
/// dots too (no hidden files, no `..`), and the result is at most [`MAX_NAME_LEN`] bytes.
/// Names that are already safe are unchanged.
pub fn safe_file_name(name: &str) -> String {
    let mut out: String = name
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '.') {
                c
            } else {
                '_'
            }
        })
        .take(MAX_NAME_LEN)
        .collect();
    let dots = out.len() - out.trim_start_matches('.').len();
    out.replace_range(..dots, &"_".repeat(dots));
    if out.is_empty() {
        out.push('_');
    }
    out
}

/// Reads a regular file of at most `max_bytes` as UTF-8. Devices, FIFOs and folders are
/// refused before reading (`/dev/zero` would never end), and so is a larger file.
pub fn read_to_string_limited(path: &Path, max_bytes: u64) -> std::io::Result<String> {
    let meta = std::fs::metadata(path)?;
    if !meta.is_file() {
        return Err(std::io::Error::new(
            std::io::ErrorKind::InvalidInput,
            "not a regular file",
        ));
    }
    let too_big = || {
        std::io::Error::new(
            std::io::ErrorKind::InvalidData,
            format!("larger than the limit of {max_bytes} bytes"),
        )
    };
    if meta.len() > max_bytes {
        return Err(too_big());
    }
    // The file may grow between the check and the read: read one byte past the limit.
    let mut text = String::new();
    File::open(path)?
        .take(max_bytes + 1)
        .read_to_string(&mut text)?;
    if text.len() as u64 > max_bytes {
        return Err(too_big());
    }
    Ok(text)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn names(dir: &Path) -> Vec<std::ffi::OsString> {
        std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect()
    }

    #[test]
    fn replaces_content_and_leaves_no_temp_file() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("status.json");
        write_atomic(&path, b"old").unwrap();
        write_atomic(&path, b"new").unwrap();
        assert_eq!(std::fs::read(&path).unwrap(), b"new");
        assert_eq!(names(dir.path()).len(), 1);
    }

    #[test]
    fn missing_directory_is_an_error_and_leaves_nothing() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("absent/status.json");
        assert!(write_atomic(&path, b"x").is_err());
        assert!(!dir.path().join("absent").exists());
    }

    #[test]
    fn a_failed_write_leaves_the_old_file_and_no_temp_file() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("a.bin");
        write_atomic(&path, b"old").unwrap();
        let err = write_atomic_with(&path, |w| {
            w.write_all(b"partial")?;
            Err(std::io::Error::other("encoder failed"))
        });
        assert!(err.is_err());
        assert_eq!(std::fs::read(&path).unwrap(), b"old");
        assert_eq!(names(dir.path()).len(), 1);
        // An uncommitted AtomicFile is removed on drop.
        drop(AtomicFile::create(dir.path().join("b.bin")).unwrap());
        assert_eq!(names(dir.path()).len(), 1);
    }

    #[cfg(unix)]
    #[test]
    fn written_files_get_the_permissions_of_a_plain_create() {
        use std::os::unix::fs::PermissionsExt;
        let dir = tempfile::tempdir().unwrap();
        let mode = |p: &Path| std::fs::metadata(p).unwrap().permissions().mode() & 0o777;
        let plain = dir.path().join("plain");
        File::create(&plain).unwrap();
        let atomic = dir.path().join("atomic");
        write_atomic(&atomic, b"x").unwrap();
        assert_eq!(mode(&atomic), mode(&plain));
    }

    #[test]
    fn a_bare_file_name_is_written_in_the_working_directory_folder() {
        assert_eq!(parent_dir(Path::new("a.json")), Path::new("."));
        assert_eq!(parent_dir(Path::new("runs/a.json")), Path::new("runs"));
    }

    #[test]
    fn names_stay_one_component() {
        for bad in ["", ".", "..", "../x", "a/b", "a\\b", "/abs", "a\nb", "a\0b"] {
            assert!(check_name(bad).is_err(), "{bad:?}");
        }
        assert!(check_name(&"x".repeat(129)).is_err());
        for good in ["seed0", "lr_3e-4", "run.2"] {
            assert!(check_name(good).is_ok(), "{good}");
        }
        assert_eq!(safe_file_name("handshake_00"), "handshake_00");
        assert_eq!(safe_file_name("../../../x"), "___.._.._x");
        assert_eq!(safe_file_name("/etc/passwd"), "_etc_passwd");
        assert_eq!(safe_file_name(""), "_");
        assert_eq!(safe_file_name(".."), "__");
        for s in ["../../../x", "/etc/passwd", "..", "a/../../b"] {
            assert!(check_name(&safe_file_name(s)).is_ok(), "{s}");
        }
    }

    #[test]
    fn limited_reads_refuse_devices_and_large_files() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("a.yaml");
        std::fs::write(&path, "x: 1\n").unwrap();
        assert_eq!(read_to_string_limited(&path, 100).unwrap(), "x: 1\n");
        assert!(read_to_string_limited(&path, 3).is_err());
        assert!(read_to_string_limited(dir.path(), 100).is_err());
        #[cfg(unix)]
        assert!(read_to_string_limited(Path::new("/dev/zero"), 100).is_err());
    }
}
