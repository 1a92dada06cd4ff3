//! Meshes from a folder: every .obj, .stl and .ply file under it, read in path order.

mod obj;
mod ply;
mod stl;

use std::path::{Path, PathBuf};

use crate::error::{MeshProblem, ShapeError};
use crate::mesh::TriMesh;

/// The mesh formats the importer reads, by (lower-case) extension.
pub const EXTENSIONS: [&str; 3] = ["obj", "stl", "ply"];

/// Mesh files larger than this are refused before they are read (1 GiB: far beyond any object
/// a simulation can use, and well within memory).
pub const MAX_MESH_BYTES: u64 = 1 << 30;

/// All mesh files under `dir` (recursively), sorted by path so the object order never depends
/// on the file system. A mesh name that is not a regular file (a FIFO, a device, or a link to
/// one) is an error, not something to read from forever.
pub fn mesh_files(dir: &Path) -> Result<Vec<PathBuf>, ShapeError> {
    let mut out = Vec::new();
    let mut pending = vec![dir.to_path_buf()];
    while let Some(d) = pending.pop() {
        let entries = std::fs::read_dir(&d).map_err(|source| ShapeError::Io { path: d.clone(), source })?;
        for e in entries {
            let e = e.map_err(|source| ShapeError::Io { path: d.clone(), source })?;
            let path = e.path();
            let kind = e.file_type().map_err(|source| ShapeError::Io { path: path.clone(), source })?;
            if kind.is_dir() {
                pending.push(path);
            } else if extension(&path).is_some_and(|x| EXTENSIONS.contains(&x.as_str())) {
                let meta = std::fs::metadata(&path).map_err(|source| ShapeError::Io { path: path.clone(), source })?;
                if !meta.is_file() {
                    return Err(ShapeError::NotAFile { path });
                }
                out.push(path);
            }
        }
    }
    out.sort();
    Ok(out)
}

fn extension(path: &Path) -> Option<String> {
    path.extension().and_then(|x| x.to_str()).map(str::to_ascii_lowercase)
}

/// Reads one mesh file. A file that cannot be read at all is an I/O error; one whose contents
/// are not a usable mesh is a [`MeshProblem`].
pub fn read_mesh(path: &Path) -> Result<Result<TriMesh, MeshProblem>, ShapeError> {
    let size = std::fs::metadata(path).map_err(|source| ShapeError::Io { path: path.into(), source })?.len();
    if size > MAX_MESH_BYTES {
        return Ok(Err(MeshProblem::TooLarge { bytes: size, limit: MAX_MESH_BYTES }));
    }
    let bytes = std::fs::read(path).map_err(|source| ShapeError::Io { path: path.into(), source })?;
    let parsed = match extension(path).as_deref() {
        Some("obj") => obj::parse(&bytes),
        Some("stl") => stl::parse(&bytes),
        Some("ply") => ply::parse(&bytes),
        _ => Err(MeshProblem::Parse("not an .obj, .stl or .ply file".into())),
    };
    Ok(parsed.and_then(|m| {
        // Index and coordinate checks come first: welding would trip over a bad index.
        m.check()?;
        let mut m = m;
        m.weld();
        Ok(m)
    }))
}

/// Mesh files ready to become objects: the id stem (path relative to the folder, without
/// extension; with extension where two files would share a stem) for each file.
pub fn id_stems(dir: &Path, files: &[PathBuf]) -> Vec<String> {
    let rel = |p: &PathBuf| p.strip_prefix(dir).unwrap_or(p).to_string_lossy().replace('\\', "/");
    let stem = |p: &PathBuf| {
        let r = rel(p);
        match r.rfind('.') {
            Some(i) => r[..i].to_string(),
            None => r,
        }
    };
    let stems: Vec<String> = files.iter().map(stem).collect();
    stems
        .iter()
        .zip(files)
        .map(|(s, p)| if stems.iter().filter(|o| *o == s).count() > 1 { rel(p).replace('.', "-") } else { s.clone() })
        .collect()
}

/// The folder's own name (for object ids), if it has one.
pub fn folder_name(dir: &Path) -> Option<String> {
    dir.canonicalize().ok()?.file_name().map(|n| n.to_string_lossy().into_owned())
}

#[cfg(test)]
mod tests {
    #[test]
    fn a_mesh_name_that_is_not_a_regular_file_is_refused_not_read() {
        let dir = tempfile::tempdir().unwrap();
        std::os::unix::fs::symlink("/dev/zero", dir.path().join("endless.obj")).unwrap();
        match mesh_files(dir.path()) {
            Err(ShapeError::NotAFile { path }) => assert!(path.ends_with("endless.obj")),
            other => panic!("{other:?}"),
        }
    }

    use super::*;

    #[test]
    fn stems_are_unique() {
        let dir = Path::new("/m");
        let files = [PathBuf::from("/m/a.obj"), PathBuf::from("/m/a.stl"), PathBuf::from("/m/sub/b.ply")];
        assert_eq!(id_stems(dir, &files), vec!["a-obj", "a-stl", "sub/b"]);
    }
}
