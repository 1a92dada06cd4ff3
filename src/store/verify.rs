//! Verification on use: an artifact's files against the digests its completion record holds, so
//! that a truncated or overwritten output is rebuilt instead of being read (and its damage
//! published downstream under valid digests). blake3 reads the default profile's whole store
//! (515 MB) in well under a second, so every run verifies every artifact it uses.

use std::path::Path;

use rayon::prelude::*;

use super::digest::stream_digest;
use super::{CompletionRecord, COMPLETION_FILE};

/// How an artifact differs from its completion record.
#[derive(Debug, thiserror::Error)]
pub enum Damage {
    #[error("output `{file}` does not match its recorded digest")]
    Changed { file: String },
    #[error("output `{file}` cannot be read")]
    Unreadable {
        file: String,
        #[source]
        source: std::io::Error,
    },
}

/// Why the artifact in `dir` is not what its record says, if it is not: the first damaged file
/// in the record's order (files are digested in parallel).
pub fn verify(dir: &Path, manifest: &CompletionRecord) -> Result<(), Damage> {
    let files: Vec<(&String, &String)> = manifest.files.iter().filter(|(f, _)| *f != COMPLETION_FILE).collect();
    let damage = files.par_iter().find_map_first(|(rel, want)| match output_digest(dir, rel) {
        Ok(got) if got == **want => None,
        Ok(_) => Some(Damage::Changed { file: (*rel).clone() }),
        Err(source) => Some(Damage::Unreadable { file: (*rel).clone(), source }),
    });
    damage.map_or(Ok(()), Err)
}

/// The digest of output `rel` of the artifact in `dir`. Neither the file nor a folder on its way
/// may be a symbolic link: a link to an identical file outside the store is not the artifact's
/// own output (it can change or vanish without the store knowing).
fn output_digest(dir: &Path, rel: &str) -> std::io::Result<String> {
    let mut at = dir.to_path_buf();
    let parts: Vec<&str> = rel.split('/').collect();
    for part in &parts[..parts.len() - 1] {
        at.push(part);
        let meta = std::fs::symlink_metadata(&at)?;
        if !meta.is_dir() {
            return Err(std::io::Error::new(std::io::ErrorKind::InvalidInput, format!("{} is not a folder of the artifact", at.display())));
        }
    }
    stream_digest(crate::regular_file::open_no_follow(&dir.join(rel))?)
}
