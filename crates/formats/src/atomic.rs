//! Atomic file output: write to a temporary name in the destination folder,
//! then rename over the destination.
//!
//! A rename within one folder is atomic on POSIX file systems, so a reader
//! (or a benchmark script) never sees a half-written result, and a writer
//! that fails part-way leaves no file behind. Every writer of [this crate](crate)
//! goes through [`AtomicFile`] or [`write_atomic`].

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

use crate::error::{FormatsError, Result};

static COUNTER: AtomicU64 = AtomicU64::new(0);

/// A file being written under a temporary name beside its destination.
///
/// [`AtomicFile::commit`] flushes and renames it into place; dropping it
/// without committing deletes the temporary file, so a failed write leaves
/// nothing behind.
///
/// # Example
/// ```
/// use std::io::Write;
/// let dir = tempfile::tempdir().unwrap();
/// let path = dir.path().join("out.txt");
/// let mut f = formats::AtomicFile::create(&path).unwrap();
/// f.writer().write_all(b"hello").unwrap();
/// assert!(!path.exists()); // not visible until committed
/// f.commit().unwrap();
/// assert_eq!(std::fs::read(&path).unwrap(), b"hello");
/// ```
#[derive(Debug)]
pub struct AtomicFile {
    dest: PathBuf,
    temp: PathBuf,
    writer: Option<BufWriter<File>>,
}

impl AtomicFile {
    /// Starts writing `dest`: creates a hidden temporary file
    /// `.<name>.tmp-<pid>-<n>` in the same folder.
    ///
    /// # Errors
    /// [`FormatsError::Io`] if the folder is missing or not writable, or
    /// [`FormatsError::InvalidParameter`] if `dest` has no file name.
    pub fn create(dest: impl AsRef<Path>) -> Result<Self> {
        let dest = dest.as_ref().to_path_buf();
        let name = dest.file_name().ok_or_else(|| {
            FormatsError::param("path", format!("{} names no file", dest.display()))
        })?;
        let n = COUNTER.fetch_add(1, Ordering::Relaxed);
        let temp_name = format!(
            ".{}.tmp-{}-{}",
            name.to_string_lossy(),
            std::process::id(),
            n
        );
        let temp = dest.with_file_name(temp_name);
        let file = File::create(&temp).map_err(|e| FormatsError::io(&dest, e))?;
        Ok(AtomicFile {
            dest,
            temp,
            writer: Some(BufWriter::with_capacity(1 << 16, file)),
        })
    }

    /// The buffered writer of the temporary file.
    pub fn writer(&mut self) -> &mut BufWriter<File> {
        // Only `commit` takes the writer, and it consumes `self`.
        self.writer.as_mut().expect("writer present until commit")
    }

    /// The destination path.
    pub fn path(&self) -> &Path {
        &self.dest
    }

    /// Flushes the data and renames the temporary file to the destination
    /// (replacing any existing file).
    ///
    /// # Errors
    /// [`FormatsError::Io`] if flushing or renaming fails; the temporary file
    /// is removed in that case.
    pub fn commit(mut self) -> Result<()> {
        let writer = self.writer.take().expect("writer present until commit");
        let file = writer
            .into_inner()
            .map_err(|e| FormatsError::io(&self.dest, e.into_error()))?;
        drop(file);
        std::fs::rename(&self.temp, &self.dest).map_err(|e| FormatsError::io(&self.dest, e))?;
        self.temp = PathBuf::new();
        Ok(())
    }

    /// Wraps an I/O error of writing this file.
    pub fn io_error(&self, e: std::io::Error) -> FormatsError {
        FormatsError::io(&self.dest, e)
    }
}

/// Writes go to the buffered temporary file, so an `AtomicFile` can be handed
/// to an encoder that owns its writer (and given back by it to commit).
impl Write for AtomicFile {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        self.writer().write(buf)
    }
    fn write_all(&mut self, buf: &[u8]) -> std::io::Result<()> {
        self.writer().write_all(buf)
    }
    fn flush(&mut self) -> std::io::Result<()> {
        self.writer().flush()
    }
}

impl Drop for AtomicFile {
    fn drop(&mut self) {
        if !self.temp.as_os_str().is_empty() {
            drop(self.writer.take());
            let _ = std::fs::remove_file(&self.temp);
        }
    }
}

/// Writes `dest` atomically: `fill` writes the content into a temporary file,
/// which is renamed to `dest` only if `fill` succeeds.
///
/// # Errors
/// Whatever `fill` returns (the temporary file is then deleted and `dest`
/// is untouched), or [`FormatsError::Io`] from creating or renaming.
pub fn write_atomic(
    dest: impl AsRef<Path>,
    fill: impl FnOnce(&mut BufWriter<File>) -> Result<()>,
) -> Result<()> {
    let mut f = AtomicFile::create(dest)?;
    fill(f.writer())?;
    f.commit()
}

/// [`write_atomic`] for a closure that only does plain I/O (`std::io::Result`);
/// its errors are reported against `dest`.
///
/// # Errors
/// [`FormatsError::Io`].
pub fn write_atomic_io(
    dest: impl AsRef<Path>,
    fill: impl FnOnce(&mut BufWriter<File>) -> std::io::Result<()>,
) -> Result<()> {
    let dest = dest.as_ref();
    write_atomic(dest, |w| fill(w).map_err(|e| FormatsError::io(dest, e)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn failing_writer_leaves_no_file() {
        let dir = tempfile::tempdir().unwrap();
        let dest = dir.path().join("x.bin");
        let r = write_atomic(&dest, |w| {
            w.write_all(b"partial").unwrap();
            Err(FormatsError::param("test", "fail on purpose"))
        });
        assert!(matches!(
            r,
            Err(FormatsError::InvalidParameter { name: "test", .. })
        ));
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
    }

    /// Used as a `Write` by an owner that hands it back: nothing is visible
    /// until the commit; dropped uncommitted, nothing is left.
    #[test]
    fn write_impl_goes_to_the_temporary_file() {
        let dir = tempfile::tempdir().unwrap();
        let dest = dir.path().join("x.gif");
        let mut w = std::io::BufWriter::new(AtomicFile::create(&dest).unwrap());
        w.write_all(b"GIF89a").unwrap();
        let f = w.into_inner().unwrap();
        assert!(!dest.exists());
        f.commit().unwrap();
        assert_eq!(std::fs::read(&dest).unwrap(), b"GIF89a");
        let mut f = AtomicFile::create(dir.path().join("y.gif")).unwrap();
        f.write_all(b"partial").unwrap();
        drop(f);
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
    }

    #[test]
    fn replaces_existing_file() {
        let dir = tempfile::tempdir().unwrap();
        let dest = dir.path().join("x.txt");
        std::fs::write(&dest, b"old").unwrap();
        write_atomic_io(&dest, |w| w.write_all(b"new")).unwrap();
        assert_eq!(std::fs::read(&dest).unwrap(), b"new");
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
    }
}
