//! The store lock: an OS advisory lock (flock, through std's `File::lock`) on `<store>/.lock`, released by the kernel when the process
//! dies, so a crashed run never leaves a stale lock behind.

use std::fs::File;
use std::io::Write;
use std::path::Path;

pub struct StoreLock {
    _file: File,
}

/// The lock file at `path`, created if missing (its content, the holder's pid, is kept).
fn open(path: &Path) -> Result<File, String> {
    std::fs::OpenOptions::new()
        .read(true)
        .write(true)
        .create(true)
        .truncate(false)
        .open(path)
        .map_err(|e| format!("cannot open {}: {e}", path.display()))
}

/// Takes the exclusive lock; if another run holds it, says so (with its pid) and waits, unless
/// `wait` is false, in which case it returns an error sentence.
pub fn acquire(root: &Path, wait: bool) -> Result<StoreLock, String> {
    std::fs::create_dir_all(root).map_err(|e| format!("cannot create the store {}: {e}", root.display()))?;
    let path = root.join(".lock");
    let mut file = open(&path)?;
    let got = match file.try_lock() {
        Ok(()) => true,
        Err(std::fs::TryLockError::WouldBlock) => false,
        Err(std::fs::TryLockError::Error(e)) => return Err(format!("cannot lock {}: {e}", path.display())),
    };
    if !got {
        let holder = std::fs::read_to_string(&path).unwrap_or_default();
        let holder = holder.trim();
        let who = if holder.is_empty() { String::new() } else { format!(" (pid {holder})") };
        if !wait {
            return Err(format!("another pipeline run{who} is writing the store {}", root.display()));
        }
        eprintln!("waiting for another pipeline run{who} to release the store {} …", root.display());
        file.lock().map_err(|e| format!("cannot lock {}: {e}", path.display()))?;
    }
    file.set_len(0).ok();
    write!(file, "{}", std::process::id()).ok();
    file.flush().ok();
    Ok(StoreLock { _file: file })
}

/// Takes the store lock shared, waiting for an exclusive holder (a whole run) to finish: what a
/// one-stage run (`run --only`, a cluster job) holds, so that many of them write the store at
/// once while no whole run does.
pub fn shared(root: &Path) -> Result<StoreLock, String> {
    std::fs::create_dir_all(root).map_err(|e| format!("cannot create the store {}: {e}", root.display()))?;
    let path = root.join(".lock");
    let file = open(&path)?;
    if let Err(std::fs::TryLockError::WouldBlock) = file.try_lock_shared() {
        eprintln!("waiting for a whole pipeline run to release the store {} …", root.display());
        file.lock_shared().map_err(|e| format!("cannot lock {}: {e}", path.display()))?;
    }
    Ok(StoreLock { _file: file })
}

/// Takes the exclusive lock of one fingerprint (`<store>/.locks/<fingerprint>`), waiting for
/// another process building the same artifact: held from the freshness check to publication.
pub fn stage(root: &Path, fingerprint: &str) -> Result<StoreLock, String> {
    let dir = root.join(".locks");
    std::fs::create_dir_all(&dir).map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
    let path = dir.join(fingerprint);
    let file = open(&path)?;
    file.lock().map_err(|e| format!("cannot lock {}: {e}", path.display()))?;
    Ok(StoreLock { _file: file })
}
