//! `run_stage SHAPES_DIR OUT_DIR [PARAMS_JSON] [THREADS]`: runs the simulate stage outside the
//! pipeline (seed 7), for looking at a dataset by hand.

use stage_api::{Stage, StageContext};
use stage_simulate::SimulateStage;

fn main() {
    let mut args = std::env::args().skip(1);
    let usage = "usage: run_stage SHAPES_DIR OUT_DIR [PARAMS_JSON] [THREADS]";
    let shapes = std::path::PathBuf::from(args.next().expect(usage));
    let out = std::path::PathBuf::from(args.next().expect(usage));
    let raw: serde_json::Value = serde_json::from_str(&args.next().unwrap_or_else(|| "{}".into())).expect("params JSON");
    let threads: usize = args.next().map(|s| s.parse().expect("threads")).unwrap_or(2);
    std::fs::create_dir_all(&out).unwrap();
    let stage = SimulateStage;
    let params = stage.params(raw.as_object().expect("params must be an object")).unwrap_or_else(|e| panic!("{e}"));
    let mut ctx = StageContext::for_test("simulate/manual", params, out);
    ctx.inputs.insert("shapes".into(), vec![shapes]);
    ctx.threads = threads;
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
    if let Err(e) = pool.install(|| stage.run(&ctx)) {
        eprintln!("error: {e}");
        std::process::exit(1);
    }
}
