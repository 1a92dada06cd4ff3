//! `bench SHAPES_DIR [PARAMS_JSON] [THREADS]`: simulations/s and physics steps/s of the simulate
//! stage on a shapes artifact, on 1 thread and on THREADS (default 2).

fn main() {
    let mut args = std::env::args().skip(1);
    let dir = std::path::PathBuf::from(args.next().expect("usage: bench SHAPES_DIR [PARAMS_JSON] [THREADS]"));
    let params: serde_json::Value = serde_json::from_str(&args.next().unwrap_or_else(|| "{}".into())).expect("params JSON");
    let threads: usize = args.next().map(|s| s.parse().expect("threads")).unwrap_or(2);
    match stage_simulate::bench(&dir, params.as_object().expect("params must be an object"), threads) {
        Ok(r) => println!("{r}"),
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(1);
        }
    }
}
