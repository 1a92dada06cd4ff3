//! Throughput of the simulator on the test objects (box, cylinders, cups, bins), on 1 and 2
//! threads: `cargo run --release -p stage-simulate --example bench_datasets [simulations]`.

use stage_simulate::meshes;
use stage_simulate::params::OnUnstable;
use stage_simulate::stage::prepare;
use stage_simulate::{bench_objects, ShapeSet, SimulateParams};

fn main() {
    let n: u64 = std::env::args().nth(1).map(|s| s.parse().unwrap()).unwrap_or(1000);
    let sets = vec![
        ("cuboids", vec![meshes::cuboid("cuboids/000", [0.6, 0.6, 0.6])]),
        ("cylinders", vec![meshes::cylinder("cylinders/000", 0.3, 0.6, 48), meshes::cylinder("cylinders/001", 0.2, 0.8, 48)]),
        ("mugs", vec![meshes::cup("mugs/000", 0.3, 0.7, 0.03, 0.05, 48), meshes::mug("mugs/001", 0.25, 0.5, 0.02, 0.04, 48)]),
        ("trashcans", vec![meshes::bin_on_foot("trashcans/000", meshes::Bin::TALL, 48)]),
    ];
    for (name, objects) in sets {
        let prepared = prepare(&ShapeSet { objects }, 0.5, OnUnstable::Fail).unwrap().objects;
        let p = SimulateParams { simulations: n, ..SimulateParams::default() };
        let r = bench_objects(&prepared, &p, 2, 1).unwrap();
        println!("{name}: {r}");
    }
}
