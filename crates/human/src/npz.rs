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
use std::io::BufWriter;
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

    /// Writes the archive to `path` atomically (temporary file in the same folder + rename).
    pub fn write(&self, path: &Path) -> Result<()> {
        let tmp = tmp_path(path);
        let io = |source| HumanError::Io {
            path: path.to_path_buf(),
            source,
        };
        let file = File::create(&tmp).map_err(io)?;
        let mut w = NpzWriter::new_compressed(BufWriter::new(file));
        let werr = |e: ndarray_npy::WriteNpzError| HumanError::Npz {
            path: path.to_path_buf(),
            message: e.to_string(),
        };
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
        let inner = w.finish().map_err(werr)?;
        drop(inner);
        std::fs::rename(&tmp, path).map_err(io)
    }
}

fn tmp_path(path: &Path) -> PathBuf {
    let mut name = path
        .file_name()
        .map(|n| n.to_os_string())
        .unwrap_or_default();
    name.push(format!(".tmp{}", std::process::id()));
    path.with_file_name(name)
}

fn shape_err(key: &str, e: &ndarray::ShapeError) -> HumanError {
    HumanError::invalid(format!("npz key `{key}`"), e.to_string())
}
