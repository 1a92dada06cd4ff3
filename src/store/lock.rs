//! The store lock: an OS advisory lock (flock, through std's `File::lock`) on `<store>/.lock`, released by the kernel when the process
//! dies, so a crashed run never leaves a stale lock behind.

use std::fs::File;
use std::io::Write;
use std::path::{Path, PathBuf};

/// Why the store (or one of its fingerprints) could not be locked.
#[derive(Debug, thiserror::Error)]
pub enum LockError {
    #[error("cannot create {path}")]
    Create {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("cannot open {path}")]
    Open {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("cannot lock {path}")]
    Lock {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// `--no-wait` and another run holds the store.
    #[error("another pipeline run{} is writing the store {root}", pid_note(*holder))]
    Busy { root: PathBuf, holder: Option<u32> },
}

impl LockError {
    /// Whether the lock could not be made because the store cannot be written.
    pub fn is_read_only(&self) -> bool {
        use std::io::ErrorKind::{PermissionDenied, ReadOnlyFilesystem};
        match self {
            LockError::Create { source, .. } | LockError::Open { source, .. } => {
                matches!(source.kind(), PermissionDenied | ReadOnlyFilesystem)
            }
            _ => false,
        }
    }
}

/// ` (pid N)` when the holder's pid is known.
fn pid_note(holder: Option<u32>) -> String {
    holder.map(|p| format!(" (pid {p})")).unwrap_or_default()
}

fn create(dir: &Path) -> Result<(), LockError> {
    std::fs::create_dir_all(dir).map_err(|source| LockError::Create { path: dir.to_path_buf(), source })
}

fn locked(path: &Path) -> impl FnOnce(std::io::Error) -> LockError + '_ {
    move |source| LockError::Lock { path: path.to_path_buf(), source }
}

pub struct StoreLock {
    _file: File,
}

/// The lock file at `path`, created if missing (its content, the holder's pid, is kept); it must
/// be a regular file (the holder's pid is read back from it).
fn open(path: &Path) -> Result<File, LockError> {
    use std::os::unix::fs::OpenOptionsExt;
    let failed = |source| LockError::Open { path: path.to_path_buf(), source };
    let file = std::fs::OpenOptions::new()
        .read(true)
        .write(true)
        .create(true)
        .truncate(false)
        .custom_flags(libc::O_NONBLOCK)
        .open(path)
        .map_err(failed)?;
    if !file.metadata().map_err(failed)?.is_file() {
        return Err(failed(std::io::Error::new(std::io::ErrorKind::InvalidInput, "not a regular file")));
    }
    Ok(file)
}

/// Takes the exclusive lock; if another run holds it, says so (with its pid) and waits, unless
/// `wait` is false, in which case it is [`LockError::Busy`].
pub fn acquire(root: &Path, wait: bool) -> Result<StoreLock, LockError> {
    create(root)?;
    let path = root.join(".lock");
    let mut file = open(&path)?;
    let got = match file.try_lock() {
        Ok(()) => true,
        Err(std::fs::TryLockError::WouldBlock) => false,
        Err(std::fs::TryLockError::Error(e)) => return Err(locked(&path)(e)),
    };
    if !got {
        let holder: Option<u32> = crate::regular_file::read_to_string(&path, 64).ok().and_then(|h| h.trim().parse().ok());
        if !wait {
            return Err(LockError::Busy { root: root.to_path_buf(), holder });
        }
        eprintln!("waiting for another pipeline run{} to release the store {} …", pid_note(holder), root.display());
        file.lock().map_err(locked(&path))?;
    }
    file.set_len(0).ok();
    write!(file, "{}", std::process::id()).ok();
    file.flush().ok();
    Ok(StoreLock { _file: file })
}

/// Takes the store lock shared, waiting for an exclusive holder (a whole run) to finish: what a
/// one-stage run (`run --only`, a cluster job) holds, so that many of them write the store at
/// once while no whole run does.
pub fn shared(root: &Path) -> Result<StoreLock, LockError> {
    create(root)?;
    let path = root.join(".lock");
    let file = open(&path)?;
    if let Err(std::fs::TryLockError::WouldBlock) = file.try_lock_shared() {
        eprintln!("waiting for a whole pipeline run to release the store {} …", root.display());
        file.lock_shared().map_err(locked(&path))?;
    }
    Ok(StoreLock { _file: file })
}

/// Takes the exclusive lock of one fingerprint (`<store>/.locks/<fingerprint>`), waiting for
/// another process building the same artifact: held from the freshness check to publication.
pub fn stage(root: &Path, fingerprint: &str) -> Result<StoreLock, LockError> {
    let dir = root.join(".locks");
    create(&dir)?;
    let path = dir.join(fingerprint);
    let file = open(&path)?;
    file.lock().map_err(locked(&path))?;
    Ok(StoreLock { _file: file })
}
