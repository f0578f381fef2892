//! The output directory of a run, and atomic writes into it.
//!
//! - A directory that supertwist creates (or finds empty) gets a small marker file,
//!   [`MARKER`]. A later run may overwrite the outputs in a marked directory; a non-empty
//!   directory without the marker belongs to someone else and is refused unless forced.
//! - Every output is first written to a hidden temp file in the same directory (same file
//!   system) and then renamed over its final name, so that a failed or interrupted run leaves no
//!   half-written file under an output's name. A temp file that is dropped without
//!   [`AtomicFile::commit`] is removed.

use anyhow::{bail, Context, Result};
use std::fs::{self, File};
use std::path::{Path, PathBuf};

/// Name of the marker file supertwist puts in the directories it writes to.
pub const MARKER: &str = ".supertwist";

/// A prepared output directory.
#[derive(Clone, Debug)]
pub struct OutDir {
    path: PathBuf,
}

impl OutDir {
    /// Prepares `path` for a run's outputs.
    ///
    /// - Missing: created (with parents) and marked.
    /// - Existing and empty: marked.
    /// - Existing and marked: reused (outputs are overwritten).
    /// - Existing, non-empty and not marked: refused, unless `force` (then used as is, without
    ///   marking it, so a later run must be forced again).
    /// - Existing but not a directory: refused.
    pub fn prepare(path: &Path, force: bool) -> Result<OutDir> {
        if path.exists() {
            if !path.is_dir() {
                bail!(
                    "output path {} exists and is not a directory",
                    path.display()
                );
            }
            let marked = path.join(MARKER).is_file();
            let empty = fs::read_dir(path)
                .with_context(|| format!("cannot list output directory {}", path.display()))?
                .next()
                .is_none();
            if empty {
                write_marker(path)?;
            } else if !marked && !force {
                bail!(
                    "refusing to write into {}: the directory is not empty and was not created by \
                     supertwist (no {MARKER} marker file); pass --force to write into it anyway, \
                     or choose another --out",
                    path.display()
                );
            }
        } else {
            fs::create_dir_all(path)
                .with_context(|| format!("cannot create output directory {}", path.display()))?;
            write_marker(path)?;
        }
        Ok(OutDir {
            path: path.to_path_buf(),
        })
    }

    /// The directory.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The final path of output `name` in this directory.
    pub fn file(&self, name: &str) -> PathBuf {
        self.path.join(name)
    }

    /// Starts writing output `name` atomically (see [`AtomicFile`]).
    pub fn create(&self, name: &str) -> Result<AtomicFile> {
        AtomicFile::create(&self.path, name)
    }

    /// Writes `bytes` to output `name` atomically.
    pub fn write(&self, name: &str, bytes: &[u8]) -> Result<()> {
        use std::io::Write;
        let mut f = self.create(name)?;
        f.file()
            .write_all(bytes)
            .with_context(|| format!("cannot write {}", f.temp_path().display()))?;
        f.commit()
    }
}

fn write_marker(dir: &Path) -> Result<()> {
    let marker = dir.join(MARKER);
    fs::write(
        &marker,
        concat!(
            "This directory was created by supertwist ",
            env!("CARGO_PKG_VERSION"),
            "; its outputs may be overwritten by later runs.\n"
        ),
    )
    .with_context(|| format!("cannot write marker file {}", marker.display()))
}

/// An output being written: a hidden temp file beside its final name.
///
/// The temp name is `.tmp-<pid>-<name>`, so that it keeps the final extension (the PNG encoder
/// picks the format from it). [`AtomicFile::commit`] renames it over the final name; dropping it
/// uncommitted removes it.
#[derive(Debug)]
pub struct AtomicFile {
    temp: PathBuf,
    target: PathBuf,
    file: Option<File>,
}

impl AtomicFile {
    /// Creates the temp file for `dir/name`.
    pub fn create(dir: &Path, name: &str) -> Result<AtomicFile> {
        let temp = dir.join(format!(".tmp-{}-{}", std::process::id(), name));
        let target = dir.join(name);
        let file = File::create(&temp)
            .with_context(|| format!("cannot create temp file {}", temp.display()))?;
        Ok(AtomicFile {
            temp,
            target,
            file: Some(file),
        })
    }

    /// The open temp file.
    pub fn file(&mut self) -> &mut File {
        self.file.as_mut().expect("file is open until commit")
    }

    /// Takes the open temp file out (to hand it to a writer that owns it, such as a CSV sink).
    /// The temp path is still renamed by [`AtomicFile::commit`].
    pub fn take_file(&mut self) -> File {
        self.file.take().expect("file taken once")
    }

    /// The temp file's path (for writers that open the path themselves, such as the PNG
    /// encoder).
    pub fn temp_path(&self) -> &Path {
        &self.temp
    }

    /// The final path.
    pub fn target(&self) -> &Path {
        &self.target
    }

    /// Closes the file and renames it over its final name.
    ///
    /// The file is not `fsync`ed first, as cargo's and the compilers' outputs are not. A failed
    /// or killed run leaves no half file behind (the rename is atomic), but a power cut in the
    /// seconds after a run may leave an output empty on a file system that does not order the
    /// rename after the data (ext4's default does, for a rename over an existing file). Every
    /// output is reproducible by running again, deterministically. The 13 `fsync`s of
    /// `supertwist run` took 25 ms of its 0.19 s on this project's VM disk.
    pub fn commit(mut self) -> Result<()> {
        drop(self.file.take());
        fs::rename(&self.temp, &self.target).with_context(|| {
            format!(
                "cannot rename {} to {}",
                self.temp.display(),
                self.target.display()
            )
        })?;
        // Committed: nothing left for Drop to remove.
        self.temp = PathBuf::new();
        Ok(())
    }
}

impl Drop for AtomicFile {
    fn drop(&mut self) {
        if !self.temp.as_os_str().is_empty() {
            let _ = fs::remove_file(&self.temp);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> PathBuf {
        let dir =
            std::env::temp_dir().join(format!("supertwist-output-{}-{}", std::process::id(), name));
        let _ = fs::remove_dir_all(&dir);
        dir
    }

    #[test]
    fn a_new_directory_is_created_and_marked_and_can_be_reused() {
        let dir = scratch("new");
        let out = OutDir::prepare(&dir, false).unwrap();
        assert!(dir.join(MARKER).is_file());
        out.write("a.txt", b"1").unwrap();
        // Non-empty but marked: accepted again.
        OutDir::prepare(&dir, false).unwrap();
        fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_foreign_non_empty_directory_is_refused_unless_forced() {
        let dir = scratch("foreign");
        fs::create_dir_all(&dir).unwrap();
        fs::write(dir.join("thesis.tex"), "mine").unwrap();
        let err = OutDir::prepare(&dir, false).unwrap_err().to_string();
        assert!(err.contains("refusing"), "{err}");
        assert!(err.contains("--force"), "{err}");
        OutDir::prepare(&dir, true).unwrap();
        assert!(
            !dir.join(MARKER).exists(),
            "a forced directory is not claimed"
        );
        fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn an_uncommitted_file_leaves_nothing_and_a_committed_one_replaces_the_old() {
        let dir = scratch("atomic");
        let out = OutDir::prepare(&dir, false).unwrap();
        out.write("x.csv", b"old").unwrap();
        {
            use std::io::Write;
            let mut f = out.create("x.csv").unwrap();
            f.file().write_all(b"half").unwrap();
            // dropped without commit
        }
        assert_eq!(fs::read(dir.join("x.csv")).unwrap(), b"old");
        let leftovers: Vec<_> = fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().into_string().unwrap())
            .filter(|n| n.starts_with(".tmp-"))
            .collect();
        assert!(leftovers.is_empty(), "{leftovers:?}");
        out.write("x.csv", b"new").unwrap();
        assert_eq!(fs::read(dir.join("x.csv")).unwrap(), b"new");
        fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_file_in_place_of_the_directory_is_refused() {
        let dir = scratch("file");
        fs::write(&dir, "x").unwrap();
        let err = OutDir::prepare(&dir, true).unwrap_err().to_string();
        assert!(err.contains("not a directory"), "{err}");
        fs::remove_file(&dir).unwrap();
    }
}
