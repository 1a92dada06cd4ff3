//! Opening the files the program reads: regular files only, and within a size limit where a file
//! is read whole, so that a FIFO, a device or a link to one is an error naming it, never a read
//! that blocks forever or fills the memory.

use std::fs::{File, OpenOptions};
use std::io::{self, Read};
use std::os::unix::fs::{FileTypeExt, OpenOptionsExt};
use std::path::Path;

/// Largest manifest read (the real one is about 30 kB).
pub const MANIFEST_LIMIT: u64 = 16 << 20;
/// Largest JSON record read whole: an artifact's completion record, an index entry, a report
/// table, the provenance record, the list of submitted jobs.
pub const RECORD_LIMIT: u64 = 256 << 20;
/// Largest run journal read (a run of the real manifest adds about 10 kB).
pub const JOURNAL_LIMIT: u64 = 1 << 30;

/// What a file type is, in words, for one that is not a regular file.
fn describe(t: std::fs::FileType) -> &'static str {
    if t.is_dir() {
        "a folder"
    } else if t.is_fifo() {
        "a FIFO"
    } else if t.is_char_device() {
        "a character device"
    } else if t.is_block_device() {
        "a block device"
    } else if t.is_socket() {
        "a socket"
    } else if t.is_symlink() {
        "a symbolic link"
    } else {
        "a special file"
    }
}

fn not_regular(path: &Path, t: std::fs::FileType) -> io::Error {
    io::Error::new(io::ErrorKind::InvalidInput, format!("{} is {}, not a regular file", path.display(), describe(t)))
}

/// Opens `path` for reading, following links, if it is a regular file. Opened non-blocking and
/// checked on the open file, so that neither a FIFO without a writer nor a swap between check and
/// open can make it block.
pub fn open(path: &Path) -> io::Result<File> {
    checked(path, OpenOptions::new().read(true).custom_flags(libc::O_NONBLOCK))
}

/// Like [`open`], but a symbolic link is refused too: inside an artifact, where a link would let
/// a file outside the store stand in for an output.
pub fn open_no_follow(path: &Path) -> io::Result<File> {
    let meta = std::fs::symlink_metadata(path)?;
    if !meta.is_file() {
        return Err(not_regular(path, meta.file_type()));
    }
    checked(path, OpenOptions::new().read(true).custom_flags(libc::O_NONBLOCK | libc::O_NOFOLLOW))
}

/// Opens `path` for appending (created if missing), if it is a regular file.
pub fn open_append(path: &Path) -> io::Result<File> {
    checked(path, OpenOptions::new().create(true).append(true).custom_flags(libc::O_NONBLOCK))
}

fn checked(path: &Path, options: &OpenOptions) -> io::Result<File> {
    let file = options.open(path).map_err(|e| match std::fs::metadata(path) {
        // A FIFO without a reader refuses a non-blocking open for writing (ENXIO): say what it is.
        Ok(meta) if !meta.is_file() => not_regular(path, meta.file_type()),
        _ => e,
    })?;
    let meta = file.metadata()?;
    if !meta.is_file() {
        return Err(not_regular(path, meta.file_type()));
    }
    Ok(file)
}

/// Writes `bytes` to `path` through a temporary file renamed over it, so that whatever was
/// there (a FIFO a plain write would block on, a link it would write through) is replaced, and a
/// crash never leaves half a file.
pub fn write_replacing(path: &Path, bytes: impl AsRef<[u8]>) -> io::Result<()> {
    let name = path.file_name().map(|n| n.to_string_lossy().to_string()).unwrap_or_default();
    let tmp = path.with_file_name(format!(".{name}.tmp{}", std::process::id()));
    std::fs::write(&tmp, bytes)?;
    std::fs::rename(&tmp, path).inspect_err(|_| {
        std::fs::remove_file(&tmp).ok();
    })
}

/// The whole of the regular file `path`, if it holds at most `limit` bytes.
pub fn read(path: &Path, limit: u64) -> io::Result<Vec<u8>> {
    read_open(open(path)?, path, limit)
}

/// [`read`] of a file inside the store, which must not be a symbolic link.
pub fn read_no_follow(path: &Path, limit: u64) -> io::Result<Vec<u8>> {
    read_open(open_no_follow(path)?, path, limit)
}

fn read_open(file: File, path: &Path, limit: u64) -> io::Result<Vec<u8>> {
    let len = file.metadata()?.len();
    let too_large =
        || io::Error::new(io::ErrorKind::InvalidData, format!("{} is larger than {} bytes, the most read here", path.display(), limit));
    if len > limit {
        return Err(too_large());
    }
    let mut out = Vec::with_capacity(len as usize);
    // A file that grows while it is read stops at the limit too.
    file.take(limit + 1).read_to_end(&mut out)?;
    if out.len() as u64 > limit {
        return Err(too_large());
    }
    Ok(out)
}

/// [`read`] as UTF-8 text.
pub fn read_to_string(path: &Path, limit: u64) -> io::Result<String> {
    text(read(path, limit)?, path)
}

/// [`read_no_follow`] as UTF-8 text.
pub fn read_to_string_no_follow(path: &Path, limit: u64) -> io::Result<String> {
    text(read_no_follow(path, limit)?, path)
}

fn text(bytes: Vec<u8>, path: &Path) -> io::Result<String> {
    String::from_utf8(bytes).map_err(|e| {
        io::Error::new(io::ErrorKind::InvalidData, format!("{} is not UTF-8 text (byte {})", path.display(), e.utf8_error().valid_up_to()))
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fifo(path: &Path) {
        let c = std::ffi::CString::new(path.as_os_str().as_encoded_bytes()).unwrap();
        // SAFETY: a valid NUL-terminated path.
        assert_eq!(unsafe { libc::mkfifo(c.as_ptr(), 0o644) }, 0);
    }

    #[test]
    fn special_files_and_links_to_them_are_refused_without_blocking() {
        let dir = tempfile::tempdir().unwrap();
        let f = dir.path().join("f");
        fifo(&f);
        let e = read(&f, 100).unwrap_err().to_string();
        assert!(e.contains("is a FIFO, not a regular file") && e.contains(&f.display().to_string()), "{e}");
        assert!(open_append(&f).unwrap_err().to_string().contains("a FIFO"));
        assert!(read(Path::new("/dev/zero"), 100).unwrap_err().to_string().contains("/dev/zero is a character device"));
        let link = dir.path().join("l");
        std::os::unix::fs::symlink("/dev/urandom", &link).unwrap();
        assert!(read(&link, 100).unwrap_err().to_string().contains("a character device"));
        assert!(read(dir.path(), 100).unwrap_err().to_string().contains("a folder"));
    }

    #[test]
    fn size_limits_and_links_inside_artifacts() {
        let dir = tempfile::tempdir().unwrap();
        let f = dir.path().join("f");
        std::fs::write(&f, b"12345").unwrap();
        assert_eq!(read(&f, 5).unwrap(), b"12345");
        assert!(read(&f, 4).unwrap_err().to_string().contains("larger than 4 bytes"));
        let link = dir.path().join("l");
        std::os::unix::fs::symlink(&f, &link).unwrap();
        assert!(open(&link).is_ok());
        assert!(open_no_follow(&link).unwrap_err().to_string().contains("is a symbolic link, not a regular file"));
        let pipe = dir.path().join("p");
        fifo(&pipe);
        write_replacing(&pipe, b"text").unwrap();
        assert_eq!(read(&pipe, 10).unwrap(), b"text");
        write_replacing(&link, b"new").unwrap();
        assert_eq!(
            (read(&link, 10).unwrap(), read(&f, 10).unwrap()),
            (b"new".to_vec(), b"12345".to_vec()),
            "the link is replaced, not written through"
        );
    }
}
