//! Prints the training benchmark: `cargo run --release -p stage-model --example model_bench -- [variant] [points] [threads]`.

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let variant = args.first().map(String::as_str).filter(|v| *v != "all");
    let points = args.get(1).and_then(|p| p.parse().ok());
    let threads = args.get(2).and_then(|t| t.parse().ok());
    print!("{}", stage_model::bench_train(variant, points, threads));
}
