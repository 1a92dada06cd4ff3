//! `pipeline verify`: every artifact in the store against the digests its completion record
//! holds, in parallel; exit 1 if any is damaged (a run would rebuild it before using it).

use std::time::Instant;

use rayon::prelude::*;

use crate::error_chain::chain;
use crate::registry;
use crate::store::verify::verify;
use crate::store::{tree_size, Store, MANIFEST_FILE};
use crate::CliError;

pub fn run(store: &Store) -> Result<(), CliError> {
    let start = Instant::now();
    let kinds = registry::kind_names();
    let all = store.artifacts(&kinds);
    let results: Vec<(String, String, Result<(), String>, u64)> = all
        .par_iter()
        .map(|(kind, fp, dir)| {
            let size = tree_size(dir);
            let manifest = std::fs::read_to_string(dir.join(MANIFEST_FILE))
                .map_err(|e| format!("its completion record cannot be read ({e})"))
                .and_then(|t| serde_json::from_str(&t).map_err(|e| format!("its completion record does not parse ({e})")));
            let verdict = manifest.and_then(|m| verify(dir, &m).map_err(|d| chain(&d)));
            (kind.clone(), fp.clone(), verdict, size)
        })
        .collect();
    let mut damaged = 0;
    for (kind, fp, verdict, _) in &results {
        if let Err(why) = verdict {
            damaged += 1;
            println!("damaged  {kind}/{fp}: {why}");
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
