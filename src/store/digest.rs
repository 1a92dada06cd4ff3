//! Content digests of files and folders (blake3), independent of where they are and when they were
//! written.

use std::collections::BTreeMap;
use std::io::Read;
use std::path::{Path, PathBuf};

/// blake3 of a regular file's bytes (following links), streamed.
pub fn file_digest(path: &Path) -> std::io::Result<String> {
    stream_digest(crate::regular_file::open(path)?)
}

/// blake3 of an open file's bytes, streamed.
pub fn stream_digest(mut f: std::fs::File) -> std::io::Result<String> {
    let mut h = blake3::Hasher::new();
    let mut buf = vec![0u8; 1 << 16];
    loop {
        let n = f.read(&mut buf)?;
        if n == 0 {
            break;
        }
        h.update(&buf[..n]);
    }
    Ok(h.finalize().to_hex().to_string())
}

/// Relative path (with `/`) → digest, for every file under `root` except those `skip` rejects.
pub fn tree_digests(root: &Path, skip: &dyn Fn(&str) -> bool) -> std::io::Result<BTreeMap<String, String>> {
    let mut files = Vec::new();
    walk(root, &mut files)?;
    let mut out = BTreeMap::new();
    for f in files {
        let rel = f.strip_prefix(root).unwrap().to_string_lossy().replace('\\', "/");
        if !skip(&rel) {
            out.insert(rel, file_digest(&f)?);
        }
    }
    Ok(out)
}

/// One digest over (path, digest) pairs.
pub fn combined(digests: &BTreeMap<String, String>) -> String {
    let mut h = blake3::Hasher::new();
    for (k, v) in digests {
        h.update(k.as_bytes());
        h.update(&[0]);
        h.update(v.as_bytes());
        h.update(&[0]);
    }
    h.finalize().to_hex()[..32].to_string()
}

/// Digest of a file or a whole folder tree (for inputs read from outside the store).
pub fn path_digest(path: &Path) -> std::io::Result<String> {
    if path.is_dir() {
        Ok(combined(&tree_digests(path, &|_| false)?))
    } else {
        regular(path)?;
        file_digest(path)
    }
}

/// Refuses what is not a regular file (following links): reading a FIFO or a device such as
/// `/dev/zero` would never end.
fn regular(path: &Path) -> std::io::Result<()> {
    if std::fs::metadata(path)?.is_file() {
        Ok(())
    } else {
        Err(std::io::Error::new(std::io::ErrorKind::InvalidInput, format!("{} is not a regular file or a folder", path.display())))
    }
}

fn walk(dir: &Path, out: &mut Vec<PathBuf>) -> std::io::Result<()> {
    let mut entries: Vec<_> = std::fs::read_dir(dir)?.collect::<Result<_, _>>()?;
    entries.sort_by_key(|e| e.file_name());
    for e in entries {
        let p = e.path();
        if e.file_type()?.is_dir() {
            walk(&p, out)?;
        } else {
            regular(&p)?;
            out.push(p);
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn devices_and_links_to_them_are_refused_not_read_forever() {
        assert!(path_digest(Path::new("/dev/zero")).unwrap_err().to_string().contains("not a regular file"));
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join("a.obj"), "v 0 0 0\n").unwrap();
        let good = path_digest(dir.path()).unwrap();
        std::os::unix::fs::symlink("/dev/urandom", dir.path().join("b.obj")).unwrap();
        let e = path_digest(dir.path()).unwrap_err().to_string();
        assert!(e.contains("b.obj") && e.contains("not a regular file"), "{e}");
        std::fs::remove_file(dir.path().join("b.obj")).unwrap();
        assert_eq!(path_digest(dir.path()).unwrap(), good);
    }
}
