//! `pipeline bench`: speed benchmarks that print a table.

use std::path::Path;

use crate::cli::BenchCommand;
use crate::console::Console;
use crate::manifest;
use crate::registry::{self, tools};
use crate::scheduler::{self, RunOptions};
use crate::store::{lock, Store};
use crate::CliError;

pub fn bench(manifest_file: &Path, store: &Store, cmd: BenchCommand) -> Result<(), CliError> {
    match cmd {
        BenchCommand::Simulate { dataset, threads, simulations, profile } => {
            let plan = manifest::load(manifest_file, &profile.profile)?;
            let name = if dataset.contains('/') { dataset.clone() } else { format!("simulate/{dataset}") };
            let i = super::path::stage_index(&plan, &name)?;
            let stage = &plan.stages[i];
            let Some(slot) = registry::offers(stage.kind.kind()).simulates_from else {
                let kinds = registry::kinds_offering(|c| c.simulates_from.is_some()).join(", ");
                return Err(CliError::Usage(format!("`{name}` is not a stage that simulates (kinds: {kinds})")));
            };
            // The shapes the dataset is made of are built (or found in the store) first.
            let shapes = stage.inputs[slot][0];
            let selection = plan.select(&[plan.stages[shapes].name.clone()])?;
            let summary = {
                let _lock = lock::acquire(&store.root, true)?;
                scheduler::run(
                    &plan,
                    store,
                    &selection,
                    &RunOptions {
                        jobs: 2,
                        force: Default::default(),
                        device: "cpu".into(),
                        prebuilt: Default::default(),
                        stage_locks: false,
                    },
                    &Console::new(),
                )
            };
            let built = summary.built.get(&shapes).ok_or_else(|| CliError::Failed("the shapes stage failed".into()))?;
            let dir = store.artifact_dir(plan.stages[shapes].kind.kind(), &built.fingerprint);
            let mut params = stage.params.as_object().cloned().unwrap_or_default();
            params.insert("simulations".into(), serde_json::json!(simulations));
            let threads = threads.unwrap_or(2);
            let report = bench_error(tools::bench_simulate(&dir, &params, threads))?;
            println!("{name} ({simulations} simulations, profile `{}`, {})", plan.profile, crate::store::record::cpu_model());
            println!("{report}");
            Ok(())
        }
        BenchCommand::Train { variant, points, threads, device } => {
            let report = bench_error(tools::bench_train(variant.as_deref(), points, threads, &device))?;
            println!("{}", crate::store::record::cpu_model());
            print!("{report}");
            Ok(())
        }
    }
}

/// A variant it does not know, or a device this build lacks, is the caller's mistake (exit 2).
fn bench_error(r: Result<String, tools::BenchError>) -> Result<String, CliError> {
    r.map_err(|e| match e {
        tools::BenchError::Usage(m) => CliError::Usage(m),
        tools::BenchError::Failed(e) => CliError::Bench(e),
    })
}
