//! Reading and writing `.npz` archives (numpy's zip of `.npy` arrays).
//!
//! Readers accept any numeric dtype numpy commonly writes (f64, f32, signed and unsigned
//! integers, bool) and convert to `f64`; every error names the file and the key.
//! Writers go through a temporary file and a rename so a killed process never leaves a
//! truncated archive behind.

use crate::error::{HumanError, Result};
use ndarray::{ArrayD, IxDyn};
use ndarray_npy::{NpzReader, NpzWriter, ReadNpzError};
use std::fs::File;
use std::io::{BufWriter, Read};
use std::path::{Path, PathBuf};

/// An open npz archive for reading.
pub struct NpzIn {
    path: PathBuf,
    reader: NpzReader<File>,
    names: Vec<String>,
}

impl NpzIn {
    /// Opens `path` and lists its keys.
    pub fn open(path: &Path) -> Result<Self> {
        let file = File::open(path).map_err(|source| HumanError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        check_headers(path)?;
        let mut reader = NpzReader::new(file).map_err(|e| npz_err(path, &e))?;
        let names = reader.names().map_err(|e| npz_err(path, &e))?;
        Ok(Self {
            path: path.to_path_buf(),
            reader,
            names,
        })
    }

    /// The archive's path.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The keys in the archive (without the `.npy` suffix).
    pub fn keys(&self) -> &[String] {
        &self.names
    }

    /// Whether `key` is present.
    pub fn has(&self, key: &str) -> bool {
        self.names.iter().any(|n| n == key)
    }

    /// Reads `key` as `f64` (converting from any numeric dtype), checking all values are finite.
    pub fn f64(&mut self, key: &str) -> Result<ArrayD<f64>> {
        let array = self.raw_f64(key)?;
        if let Some((index, value)) = array.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(HumanError::NonFinite {
                path: self.path.clone(),
                key: key.to_string(),
                index,
                value: *value,
            });
        }
        Ok(array)
    }

    /// Reads `key` as `f64` and checks its shape: `None` entries are free dimensions.
    pub fn f64_shaped(&mut self, key: &str, shape: &[Option<usize>]) -> Result<ArrayD<f64>> {
        let array = self.f64(key)?;
        check_shape(&self.path, key, array.shape(), shape)?;
        Ok(array)
    }

    /// Reads `key` as a UTF-8 string stored as a `uint8` byte array.
    pub fn utf8(&mut self, key: &str) -> Result<String> {
        self.require(key)?;
        let bytes: ArrayD<u8> = self
            .reader
            .by_name(key)
            .map_err(|e| self.key_err(key, &e))?;
        String::from_utf8(bytes.iter().copied().collect()).map_err(|e| HumanError::BadArray {
            path: self.path.clone(),
            key: key.to_string(),
            message: format!("not valid UTF-8: {e}"),
        })
    }

    fn require(&self, key: &str) -> Result<()> {
        if self.has(key) {
            Ok(())
        } else {
            Err(HumanError::MissingKey {
                path: self.path.clone(),
                key: key.to_string(),
            })
        }
    }

    fn raw_f64(&mut self, key: &str) -> Result<ArrayD<f64>> {
        self.require(key)?;
        macro_rules! try_dtype {
            ($t:ty) => {
                if let Ok(a) = self.reader.by_name::<ndarray::OwnedRepr<$t>, IxDyn>(key) {
                    return Ok(a.mapv(|v| v as f64));
                }
            };
        }
        if let Ok(a) = self.reader.by_name::<ndarray::OwnedRepr<f64>, IxDyn>(key) {
            return Ok(a);
        }
        try_dtype!(f32);
        try_dtype!(i64);
        try_dtype!(i32);
        try_dtype!(u32);
        try_dtype!(u64);
        try_dtype!(i16);
        try_dtype!(u16);
        try_dtype!(i8);
        try_dtype!(u8);
        if let Ok(a) = self.reader.by_name::<ndarray::OwnedRepr<bool>, IxDyn>(key) {
            return Ok(a.mapv(|v| if v { 1.0 } else { 0.0 }));
        }
        let err = match self.reader.by_name::<ndarray::OwnedRepr<f64>, IxDyn>(key) {
            Err(e) => e.to_string(),
            Ok(_) => String::from("unknown error"),
        };
        Err(HumanError::BadArray {
            path: self.path.clone(),
            key: key.to_string(),
            message: format!("not a numeric array ({err})"),
        })
    }

    fn key_err(&self, key: &str, e: &ReadNpzError) -> HumanError {
        HumanError::BadArray {
            path: self.path.clone(),
            key: key.to_string(),
            message: e.to_string(),
        }
    }
}

/// Checks `found` against `expected` (`None` = any size), naming file and key on mismatch.
pub fn check_shape(
    path: &Path,
    key: &str,
    found: &[usize],
    expected: &[Option<usize>],
) -> Result<()> {
    let ok = found.len() == expected.len()
        && found
            .iter()
            .zip(expected)
            .all(|(f, e)| e.is_none_or(|e| e == *f));
    if ok {
        return Ok(());
    }
    let want: Vec<String> = expected
        .iter()
        .map(|e| e.map_or_else(|| "_".to_string(), |v| v.to_string()))
        .collect();
    Err(HumanError::BadArray {
        path: path.to_path_buf(),
        key: key.to_string(),
        message: format!("expected shape ({}), found {:?}", want.join(", "), found),
    })
}

/// The largest deflate expansion (deflate's maximum ratio is about 1032:1).
const MAX_DEFLATE_RATIO: u64 = 1100;

/// The longest `.npy` header read (numpy writes a few hundred bytes).
const MAX_NPY_HEADER: usize = 1 << 16;

/// Checks every `.npy` member's header against the member's size before any array is read:
/// the reader allocates what the header's shape claims, so a header claiming
/// (999999999999, 3) would abort the process instead of failing. A member's stated size is
/// itself bounded by its compressed size.
fn check_headers(path: &Path) -> Result<()> {
    let file = File::open(path).map_err(|source| HumanError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let npz = |message: String| HumanError::Npz {
        path: path.to_path_buf(),
        message,
    };
    let mut archive = zip::ZipArchive::new(file).map_err(|e| npz(e.to_string()))?;
    for i in 0..archive.len() {
        let mut member = archive.by_index(i).map_err(|e| npz(e.to_string()))?;
        let name = member.name().map_err(|e| npz(e.to_string()))?;
        let Some(key) = name.strip_suffix(".npy").map(str::to_owned) else {
            continue; // not an array; the reader never allocates for it
        };
        let bad = |message: String| HumanError::BadArray {
            path: path.to_path_buf(),
            key: key.clone(),
            message,
        };
        let size = member.size();
        let packed = member.compressed_size();
        if size
            > packed
                .saturating_mul(MAX_DEFLATE_RATIO)
                .saturating_add(4096)
        {
            return Err(bad(format!(
                "claims {size} bytes from {packed} compressed bytes"
            )));
        }
        let mut head = Vec::new();
        std::io::Read::by_ref(&mut member)
            .take(MAX_NPY_HEADER as u64 + 12)
            .read_to_end(&mut head)
            .map_err(|e| bad(e.to_string()))?;
        let (header_len, need) = npy_data_bytes(&head).map_err(|e| bad(e.to_string()))?;
        let have = size.saturating_sub(header_len);
        if need > have {
            return Err(bad(format!(
                "the header's shape needs {need} bytes of data, the file holds {have}"
            )));
        }
    }
    Ok(())
}

/// Why an `.npy` header was refused ([`npy_data_bytes`]).
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum NpyHeaderError {
    /// The file does not start with `\x93NUMPY`.
    #[error("not an .npy array (no \\x93NUMPY magic)")]
    NoMagic,
    /// The header ends before its declared length.
    #[error("truncated header")]
    Truncated,
    /// A format version other than 1, 2 or 3.
    #[error("unknown .npy version {0}")]
    UnknownVersion(u8),
    /// A declared header length above the limit.
    #[error("header of {0} bytes is too long")]
    TooLong(usize),
    /// The header is not UTF-8.
    #[error("header is not text")]
    NotText,
    /// The header dict has no `shape`.
    #[error("header has no shape")]
    NoShape,
    /// `shape` is not a tuple literal.
    #[error("header's shape is not a tuple")]
    ShapeNotTuple,
    /// A dimension that is not a non-negative integer.
    #[error("header's shape has a bad dimension `{0}`")]
    BadDimension(String),
    /// The element or byte count overflows 64 bits.
    #[error("header's shape overflows")]
    ShapeOverflows,
}

/// From the start of an `.npy` file: the header's total length and the bytes of data its
/// shape and dtype need (a lower bound for dtypes without a size suffix).
pub fn npy_data_bytes(head: &[u8]) -> std::result::Result<(u64, u64), NpyHeaderError> {
    use NpyHeaderError as E;
    let rest = head.strip_prefix(b"\x93NUMPY").ok_or(E::NoMagic)?;
    let (&major, rest) = rest.split_first().ok_or(E::Truncated)?;
    let rest = rest.get(1..).ok_or(E::Truncated)?;
    let (len, start) = match major {
        1 => (
            usize::from(u16::from_le_bytes([
                *rest.first().ok_or(E::Truncated)?,
                *rest.get(1).ok_or(E::Truncated)?,
            ])),
            10,
        ),
        2 | 3 => {
            let b: [u8; 4] = rest
                .get(..4)
                .and_then(|b| b.try_into().ok())
                .ok_or(E::Truncated)?;
            (u32::from_le_bytes(b) as usize, 12)
        }
        v => return Err(E::UnknownVersion(v)),
    };
    if len > MAX_NPY_HEADER {
        return Err(E::TooLong(len));
    }
    let text = head.get(start..start + len).ok_or(E::Truncated)?;
    let text = std::str::from_utf8(text).map_err(|_| E::NotText)?;
    let shape = dict_value(text, "shape").ok_or(E::NoShape)?;
    let shape = shape
        .strip_prefix('(')
        .and_then(|s| s.split_once(')'))
        .map(|(inner, _)| inner)
        .ok_or(E::ShapeNotTuple)?;
    let mut count: u64 = 1;
    for dim in shape.split(',').map(str::trim).filter(|d| !d.is_empty()) {
        let dim: u64 = dim.parse().map_err(|_| E::BadDimension(dim.to_owned()))?;
        count = count.checked_mul(dim).ok_or(E::ShapeOverflows)?;
    }
    // `'<f8'` → 8 bytes per item; a dtype without a size suffix counts 1 (a lower bound).
    let descr = dict_value(text, "descr")
        .and_then(|v| {
            let quote = v.chars().next().filter(|q| matches!(q, '\'' | '"'))?;
            v[1..].split(quote).next()
        })
        .unwrap_or_default();
    let digits = &descr[descr.trim_end_matches(|c: char| c.is_ascii_digit()).len()..];
    let item: u64 = digits.parse().unwrap_or(1).max(1);
    let need = count.checked_mul(item).ok_or(E::ShapeOverflows)?;
    Ok(((start + len) as u64, need))
}

/// The text after `'key':` in a Python dict literal, leading spaces trimmed.
fn dict_value<'a>(text: &'a str, key: &str) -> Option<&'a str> {
    let at = text
        .find(&format!("'{key}'"))
        .or_else(|| text.find(&format!("\"{key}\"")))?;
    let rest = &text[at + key.len() + 2..];
    Some(rest.trim_start().strip_prefix(':')?.trim_start())
}

fn npz_err(path: &Path, e: &ReadNpzError) -> HumanError {
    HumanError::Npz {
        path: path.to_path_buf(),
        message: e.to_string(),
    }
}

/// Arrays collected for writing one npz archive.
#[derive(Default)]
pub struct NpzOut {
    f64s: Vec<(String, ArrayD<f64>)>,
    f32s: Vec<(String, ArrayD<f32>)>,
    i64s: Vec<(String, ArrayD<i64>)>,
    u8s: Vec<(String, ArrayD<u8>)>,
}

impl NpzOut {
    /// An empty archive.
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds an `f64` array of the given shape (row-major data).
    pub fn f64(&mut self, key: &str, shape: &[usize], data: Vec<f64>) -> Result<()> {
        let a = ArrayD::from_shape_vec(IxDyn(shape), data).map_err(|e| shape_err(key, &e))?;
        self.f64s.push((key.to_string(), a));
        Ok(())
    }

    /// Adds an `f32` array of the given shape (row-major data, converted from `f64`).
    pub fn f32(&mut self, key: &str, shape: &[usize], data: &[f64]) -> Result<()> {
        let v: Vec<f32> = data.iter().map(|&x| x as f32).collect();
        let a = ArrayD::from_shape_vec(IxDyn(shape), v).map_err(|e| shape_err(key, &e))?;
        self.f32s.push((key.to_string(), a));
        Ok(())
    }

    /// Adds an `int64` array of the given shape.
    pub fn i64(&mut self, key: &str, shape: &[usize], data: Vec<i64>) -> Result<()> {
        let a = ArrayD::from_shape_vec(IxDyn(shape), data).map_err(|e| shape_err(key, &e))?;
        self.i64s.push((key.to_string(), a));
        Ok(())
    }

    /// Adds a UTF-8 string as a 1-D `uint8` array.
    pub fn utf8(&mut self, key: &str, text: &str) {
        let bytes = text.as_bytes().to_vec();
        let a = ArrayD::from_shape_vec(IxDyn(&[bytes.len()]), bytes)
            .unwrap_or_else(|_| ArrayD::zeros(IxDyn(&[0])));
        self.u8s.push((key.to_string(), a));
    }

    /// Writes the archive to `path` atomically ([`interplay_core::io::AtomicFile`]).
    pub fn write(&self, path: &Path) -> Result<()> {
        let io = |source| HumanError::Io {
            path: path.to_path_buf(),
            source,
        };
        let werr = |e: ndarray_npy::WriteNpzError| HumanError::Npz {
            path: path.to_path_buf(),
            message: e.to_string(),
        };
        let file = interplay_core::io::AtomicFile::create(path).map_err(io)?;
        let mut w = NpzWriter::new_compressed(BufWriter::new(file.writer().map_err(io)?));
        for (k, a) in &self.f64s {
            w.add_array(k.as_str(), a).map_err(werr)?;
        }
        for (k, a) in &self.f32s {
            w.add_array(k.as_str(), a).map_err(werr)?;
        }
        for (k, a) in &self.i64s {
            w.add_array(k.as_str(), a).map_err(werr)?;
        }
        for (k, a) in &self.u8s {
            w.add_array(k.as_str(), a).map_err(werr)?;
        }
        let mut inner = w.finish().map_err(werr)?;
        std::io::Write::flush(&mut inner).map_err(io)?;
        drop(inner);
        file.commit().map_err(io)
    }
}

fn shape_err(key: &str, e: &ndarray::ShapeError) -> HumanError {
    HumanError::invalid(format!("npz key `{key}`"), e.to_string())
}
