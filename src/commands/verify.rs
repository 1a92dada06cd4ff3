//! `pipeline verify`: every artifact in the store against the digests its completion record
//! holds, in parallel; exit 1 if any is damaged (a run would rebuild it before using it).

use std::path::Path;
use std::time::Instant;

use rayon::prelude::*;

use crate::error_chain::chain;
use crate::registry;
use crate::store::verify::{verify, Damage};
use crate::store::{tree_size, CompletionRecord, Store, COMPLETION_FILE};
use crate::CliError;

/// Why an artifact of the store is not intact.
#[derive(Debug, thiserror::Error)]
enum Unverified {
    #[error("its completion record cannot be read")]
    RecordUnreadable(#[source] std::io::Error),
    #[error("its completion record does not parse")]
    RecordInvalid(#[source] serde_json::Error),
    #[error(transparent)]
    Damaged(#[from] Damage),
}

/// The artifact in `dir` against its completion record.
fn check(dir: &Path) -> Result<(), Unverified> {
    let text = crate::regular_file::read_to_string_no_follow(&dir.join(COMPLETION_FILE), crate::regular_file::RECORD_LIMIT)
        .map_err(Unverified::RecordUnreadable)?;
    let manifest: CompletionRecord = serde_json::from_str(&text).map_err(Unverified::RecordInvalid)?;
    Ok(verify(dir, &manifest)?)
}

pub fn run(store: &Store) -> Result<(), CliError> {
    let start = Instant::now();
    let kinds = registry::kind_names();
    let all = store.artifacts(&kinds);
    let results: Vec<(String, String, Result<(), Unverified>, u64)> =
        all.par_iter().map(|(kind, fp, dir)| (kind.clone(), fp.clone(), check(dir), tree_size(dir))).collect();
    let mut damaged = 0;
    for (kind, fp, verdict, _) in &results {
        if let Err(why) = verdict {
            damaged += 1;
            println!("damaged  {kind}/{fp}: {}", chain(why));
        }
    }
    let bytes: u64 = results.iter().map(|r| r.3).sum();
    println!(
        "{} of {} artifact(s) intact ({:.1} MB read in {:.2} s)",
        results.len() - damaged,
        results.len(),
        bytes as f64 / 1e6,
        start.elapsed().as_secs_f64()
    );
    if damaged > 0 {
        Err(CliError::Failed(format!("{damaged} damaged artifact(s): a run rebuilds each before using it")))
    } else {
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_missing_or_broken_record_says_so_with_its_cause() {
        let dir = tempfile::tempdir().unwrap();
        let e = check(dir.path()).unwrap_err();
        assert!(matches!(e, Unverified::RecordUnreadable(ref io) if io.kind() == std::io::ErrorKind::NotFound), "{e:?}");
        assert!(chain(&e).starts_with("its completion record cannot be read: "), "{}", chain(&e));
        std::fs::write(dir.path().join(COMPLETION_FILE), "{").unwrap();
        let e = check(dir.path()).unwrap_err();
        assert!(matches!(e, Unverified::RecordInvalid(_)), "{e:?}");
        assert!(chain(&e).starts_with("its completion record does not parse: EOF"), "{}", chain(&e));
    }
}
