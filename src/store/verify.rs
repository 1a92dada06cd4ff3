//! Verification on use: an artifact's files against the digests its completion record holds, so
//! that a truncated or overwritten output is rebuilt instead of being read (and its damage
//! published downstream under valid digests). blake3 reads the default profile's whole store
//! (515 MB) in well under a second, so every run verifies every artifact it uses.

use std::path::Path;

use super::digest::file_digest;
use super::{ArtifactManifest, MANIFEST_FILE};

/// Why the artifact in `dir` is not what its record says, if it is not.
pub fn verify(dir: &Path, manifest: &ArtifactManifest) -> Result<(), String> {
    for (rel, want) in manifest.files.iter().filter(|(f, _)| *f != MANIFEST_FILE) {
        match file_digest(&dir.join(rel)) {
            Ok(got) if got == *want => {}
            Ok(_) => return Err(format!("output `{rel}` does not match its recorded digest")),
            Err(e) => return Err(format!("output `{rel}` cannot be read ({e})")),
        }
    }
    Ok(())
}
