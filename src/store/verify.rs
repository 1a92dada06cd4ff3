//! Verification on use: an artifact's files against the digests its completion record holds, so
//! that a truncated or overwritten output is rebuilt instead of being read (and its damage
//! published downstream under valid digests). blake3 reads the default profile's whole store
//! (515 MB) in well under a second, so every run verifies every artifact it uses.

use std::path::Path;

use super::digest::file_digest;
use super::{ArtifactManifest, MANIFEST_FILE};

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

/// Why the artifact in `dir` is not what its record says, if it is not.
pub fn verify(dir: &Path, manifest: &ArtifactManifest) -> Result<(), Damage> {
    for (rel, want) in manifest.files.iter().filter(|(f, _)| *f != MANIFEST_FILE) {
        match file_digest(&dir.join(rel)) {
            Ok(got) if got == *want => {}
            Ok(_) => return Err(Damage::Changed { file: rel.clone() }),
            Err(source) => return Err(Damage::Unreadable { file: rel.clone(), source }),
        }
    }
    Ok(())
}
