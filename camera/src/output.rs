//! Outputs written whole or not at all, and never over what vts did not write.
//!
//! Every file and folder vts produces goes through this module:
//!
//! - [`StagedDir`]: a folder output (a recording, a run). It is built in a hidden staging
//!   folder beside the target (`.NAME.vts-staging-PID-N`, holding the [`MARKER`] file from
//!   the start) and renamed onto the target by [`StagedDir::commit`]. Dropped uncommitted
//!   (an error, Ctrl-C), it removes itself.
//! - [`write_output_file`]: a single-file output (tracks, metrics, a point cloud). It is
//!   written to a hidden temporary name beside the target and renamed.
//! - [`write_whole`]: the temporary-name-then-rename step both use, for files inside a
//!   staging folder too.
//!
//! ## What may be replaced
//! An existing target is replaced only when vts wrote it ([`Replace::Ours`]): a folder that
//! holds the [`MARKER`] file, an empty folder, or a file its writer recognises as its own
//! (a `sniff` of its first bytes), or an empty file. [`Replace::Any`] (`--force`) replaces
//! other folders and files too. A folder output whose target is a file, or a file output
//! whose target is a folder, is always an error. The check runs before any work and again,
//! under the lock, just before the rename.
//!
//! ## Concurrency and killed runs
//! While an output is written, its lock file `.NAME.vts-lock` beside the target is held
//! with an exclusive advisory lock ([`std::fs::File::try_lock`]); a second process writing
//! the same target gets [`CameraError::Busy`] at once. The operating system releases the lock
//! when a process dies, so a run that finds the lock free knows that any staging folder
//! (with the marker) or temporary file of that target's name is left over from a killed run,
//! and removes it. Nothing else is ever removed.

use std::fs;
use std::io::{BufWriter, Read, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

use crate::CameraError;

/// The file that marks a folder as written by vts (inside every folder output).
pub const MARKER: &str = ".vts-output";

/// What an output may replace.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Replace {
    /// Only what vts wrote (and empty files and folders).
    #[default]
    Ours,
    /// Anything of the right kind (file for file, folder for folder): `--force`.
    Any,
}

impl Replace {
    /// `--force` given or not.
    pub fn forced(force: bool) -> Self {
        if force {
            Replace::Any
        } else {
            Replace::Ours
        }
    }
}

/// Recognises a file as a previous output of the same writer from its first bytes
/// (at most 4 KiB).
pub type Sniff = fn(&[u8]) -> bool;

static NEXT: AtomicU64 = AtomicU64::new(0);

fn io_err(path: &Path) -> impl FnOnce(std::io::Error) -> CameraError + '_ {
    move |source| CameraError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// The target's parent folder (`.` for a bare name) and its final name.
fn split(target: &Path) -> Result<(PathBuf, String), CameraError> {
    let name = target
        .file_name()
        .filter(|n| !n.is_empty() && *n != "." && *n != "..")
        .ok_or_else(|| CameraError::Invalid {
            what: "output path",
            message: format!("{}: expected a path ending in a name", target.display()),
        })?
        .to_string_lossy()
        .into_owned();
    let parent = match target.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    Ok((parent, name))
}

/// A name beside `target` unique to this process and call: `.NAME.vts-KIND-PID-N[.EXT]`.
fn sibling(parent: &Path, name: &str, kind: &str, ext: Option<&str>) -> PathBuf {
    let n = NEXT.fetch_add(1, Ordering::Relaxed);
    let mut s = format!(".{name}.vts-{kind}-{}-{n}", std::process::id());
    if let Some(ext) = ext {
        s.push('.');
        s.push_str(ext);
    }
    parent.join(s)
}

/// Writes `path` whole: `write` gets a temporary path beside it (same extension, so format
/// detection by extension works), and the file is renamed onto `path` only when `write`
/// succeeded; on failure the temporary file is removed.
pub fn write_whole<E: From<CameraError>>(
    path: &Path,
    write: impl FnOnce(&Path) -> Result<(), E>,
) -> Result<(), E> {
    let (parent, name) = split(path)?;
    let ext = path.extension().and_then(|e| e.to_str());
    let tmp = sibling(&parent, &name, "tmp", ext);
    if let Err(e) = write(&tmp) {
        let _ = fs::remove_file(&tmp);
        return Err(e);
    }
    if let Err(e) = fs::rename(&tmp, path) {
        let _ = fs::remove_file(&tmp);
        return Err(io_err(path)(e).into());
    }
    Ok(())
}

/// [`write_whole`] through a buffered writer, flushed before the rename.
pub fn write_whole_with(
    path: &Path,
    write: impl FnOnce(&mut BufWriter<fs::File>) -> std::io::Result<()>,
) -> Result<(), CameraError> {
    write_whole(path, |tmp| {
        let file = fs::File::create(tmp).map_err(io_err(tmp))?;
        let mut w = BufWriter::new(file);
        write(&mut w)
            .and_then(|()| w.flush())
            .and_then(|()| w.get_ref().sync_all())
            .map_err(io_err(path))
    })
}

/// Writes a single-file output at `path` (see the module docs): refused when `path` holds
/// something `replace` does not allow, locked against other processes while `write` runs
/// (given the temporary path to write), renamed into place when it succeeds.
pub fn write_output_file<E: From<CameraError>>(
    path: &Path,
    replace: Replace,
    sniff: Sniff,
    write: impl FnOnce(&Path) -> Result<(), E>,
) -> Result<(), E> {
    check_file_target(path, replace, sniff)?;
    let lock = OutputLock::acquire(path)?;
    lock.clean_leftovers()?;
    write_whole(path, |tmp| {
        write(tmp)?;
        // Someone may have put a file there while we wrote.
        check_file_target(path, replace, sniff).map_err(E::from)
    })
}

/// Refuses a file target `replace` and `sniff` do not allow (see the module docs).
pub fn check_file_target(path: &Path, replace: Replace, sniff: Sniff) -> Result<(), CameraError> {
    let Ok(meta) = fs::symlink_metadata(path) else {
        return Ok(());
    };
    if meta.is_dir() {
        return Err(CameraError::OutputExists {
            path: path.to_path_buf(),
            reason: "is a folder; expected a file name".into(),
        });
    }
    if meta.file_type().is_symlink() {
        return Err(CameraError::OutputExists {
            path: path.to_path_buf(),
            reason: "is a symbolic link; vts does not replace links or write through them".into(),
        });
    }
    if replace == Replace::Any || meta.len() == 0 {
        return Ok(());
    }
    let mut head = Vec::with_capacity(4096);
    fs::File::open(path)
        .and_then(|f| f.take(4096).read_to_end(&mut head))
        .map_err(io_err(path))?;
    if meta.is_file() && sniff(&head) {
        return Ok(());
    }
    Err(CameraError::OutputExists {
        path: path.to_path_buf(),
        reason: "exists and is not an output vts wrote of this kind; choose another path, \
                 or pass --force to replace it"
            .into(),
    })
}

/// Refuses a folder target `replace` does not allow (see the module docs): callers check
/// before slow work (opening a camera); [`StagedDir`] checks again itself.
pub fn check_dir_target(path: &Path, replace: Replace) -> Result<(), CameraError> {
    let Ok(meta) = fs::symlink_metadata(path) else {
        return Ok(());
    };
    if meta.file_type().is_symlink() {
        return Err(CameraError::OutputExists {
            path: path.to_path_buf(),
            reason: "is a symbolic link; vts does not replace links or write through them \
                     (give the folder's own path)"
                .into(),
        });
    }
    if !meta.is_dir() {
        return Err(CameraError::OutputExists {
            path: path.to_path_buf(),
            reason: "is a file, not a folder; expected a folder path (nothing was written)".into(),
        });
    }
    if replace == Replace::Any || is_ours(path) {
        return Ok(());
    }
    let empty = fs::read_dir(path).map_err(io_err(path))?.next().is_none();
    if empty {
        return Ok(());
    }
    Err(CameraError::OutputExists {
        path: path.to_path_buf(),
        reason: format!(
            "is a folder vts did not write (no {MARKER} in it); choose another --out, or pass \
             --force to replace it"
        ),
    })
}

/// True when `dir` is a folder vts wrote (it holds the [`MARKER`] file).
pub fn is_ours(dir: &Path) -> bool {
    fs::symlink_metadata(dir.join(MARKER)).is_ok_and(|m| m.is_file())
}

/// The exclusive lock on one output target, held while it is written.
#[derive(Debug)]
struct OutputLock {
    path: PathBuf,
    parent: PathBuf,
    name: String,
    file: Option<fs::File>,
}

impl OutputLock {
    fn acquire(target: &Path) -> Result<Self, CameraError> {
        let (parent, name) = split(target)?;
        fs::create_dir_all(&parent).map_err(io_err(&parent))?;
        let path = parent.join(format!(".{name}.vts-lock"));
        // A lock file removed by its last holder between our open and our lock is stale:
        // retry on the new one (compare the locked file with what the path names now).
        for _ in 0..64 {
            let file = fs::OpenOptions::new()
                .create(true)
                .truncate(false)
                .write(true)
                .open(&path)
                .map_err(io_err(&path))?;
            match file.try_lock() {
                Ok(()) => {}
                Err(fs::TryLockError::WouldBlock) => {
                    return Err(CameraError::Busy {
                        path: target.to_path_buf(),
                        lock: path,
                    })
                }
                Err(fs::TryLockError::Error(e)) => return Err(io_err(&path)(e)),
            }
            if same_file(&file, &path) {
                return Ok(Self {
                    path,
                    parent,
                    name,
                    file: Some(file),
                });
            }
        }
        Err(CameraError::Busy {
            path: target.to_path_buf(),
            lock: path,
        })
    }

    /// Removes staging folders (with the marker), old copies (with the marker) and
    /// temporary files of this target left by a killed run: nobody else holds the lock.
    fn clean_leftovers(&self) -> Result<(), CameraError> {
        let prefix = format!(".{}.vts-", self.name);
        let entries = fs::read_dir(&self.parent).map_err(io_err(&self.parent))?;
        for entry in entries.flatten() {
            let file_name = entry.file_name();
            let Some(rest) = file_name.to_str().and_then(|n| n.strip_prefix(&prefix)) else {
                continue;
            };
            let p = entry.path();
            let Ok(meta) = fs::symlink_metadata(&p) else {
                continue;
            };
            if (rest.starts_with("staging-") || rest.starts_with("old-"))
                && meta.is_dir()
                && is_ours(&p)
            {
                fs::remove_dir_all(&p).map_err(io_err(&p))?;
            } else if rest.starts_with("tmp-") && meta.is_file() {
                fs::remove_file(&p).map_err(io_err(&p))?;
            }
        }
        Ok(())
    }
}

impl Drop for OutputLock {
    fn drop(&mut self) {
        // Removed while still held, so the next process locks a fresh file.
        let _ = fs::remove_file(&self.path);
        drop(self.file.take());
    }
}

#[cfg(unix)]
fn same_file(file: &fs::File, path: &Path) -> bool {
    use std::os::unix::fs::MetadataExt;
    match (file.metadata(), fs::metadata(path)) {
        (Ok(a), Ok(b)) => a.dev() == b.dev() && a.ino() == b.ino(),
        _ => false,
    }
}

#[cfg(not(unix))]
fn same_file(_file: &fs::File, path: &Path) -> bool {
    path.exists()
}

/// A folder output being built (see the module docs).
#[derive(Debug)]
pub struct StagedDir {
    target: PathBuf,
    staging: PathBuf,
    replace: Replace,
    lock: Option<OutputLock>,
    committed: bool,
}

impl StagedDir {
    /// Starts a folder output that appears at `target` on [`StagedDir::commit`]. Refused at
    /// once when `target` holds something `replace` does not allow, or another process is
    /// writing it.
    pub fn create(target: &Path, replace: Replace) -> Result<Self, CameraError> {
        check_dir_target(target, replace)?;
        let lock = OutputLock::acquire(target)?;
        lock.clean_leftovers()?;
        let staging = sibling(&lock.parent, &lock.name, "staging", None);
        fs::create_dir(&staging).map_err(io_err(&staging))?;
        let dir = Self {
            target: target.to_path_buf(),
            staging,
            replace,
            lock: Some(lock),
            committed: false,
        };
        let marker = dir.staging.join(MARKER);
        let text = format!(
            "{{\"written_by\": \"vts\", \"version\": \"{}\"}}\n",
            env!("CARGO_PKG_VERSION")
        );
        fs::write(&marker, text).map_err(io_err(&marker))?;
        Ok(dir)
    }

    /// The folder being written; what is put here appears at the target on commit.
    pub fn path(&self) -> &Path {
        &self.staging
    }

    /// The folder the output will have when committed.
    pub fn target(&self) -> &Path {
        &self.target
    }

    /// Moves the staging folder onto the target, replacing a previous output (checked once
    /// more) only now that the new one is whole. Returns the target.
    pub fn commit(mut self) -> Result<PathBuf, CameraError> {
        check_dir_target(&self.target, self.replace)?;
        let lock = self.lock.as_ref().ok_or_else(|| CameraError::Invalid {
            what: "output",
            message: "committed twice".into(),
        })?;
        if fs::symlink_metadata(&self.target).is_ok() {
            let old = sibling(&lock.parent, &lock.name, "old", None);
            fs::rename(&self.target, &old).map_err(io_err(&self.target))?;
            if let Err(e) = fs::rename(&self.staging, &self.target) {
                // Put the previous output back: nothing is lost.
                let _ = fs::rename(&old, &self.target);
                return Err(io_err(&self.target)(e));
            }
            fs::remove_dir_all(&old).map_err(io_err(&old))?;
        } else {
            fs::rename(&self.staging, &self.target).map_err(io_err(&self.target))?;
        }
        self.committed = true;
        self.lock = None;
        Ok(self.target.clone())
    }
}

impl Drop for StagedDir {
    fn drop(&mut self) {
        if !self.committed {
            let _ = fs::remove_dir_all(&self.staging);
        }
    }
}

#[cfg(test)]
mod tests;
