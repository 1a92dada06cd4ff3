//! Dataset-level behaviour: statistics comparable to the original cube data, few discards for
//! every kind of object, and perturbed trajectories that follow their unperturbed run up to the kick.

mod common;

use stage_simulate::dataset::{generate, run_config, Counters};
use stage_simulate::impulse::Push;
use stage_simulate::params::OnUnstable;
use stage_simulate::run::{run, Kick, Outcome};
use stage_simulate::stage::prepare;
use stage_simulate::summary::Summary;
use stage_simulate::tables::dataset_tables;
use stage_simulate::{meshes, ShapeRecord, ShapeSet};

fn summary_of(objects: Vec<ShapeRecord>, params: serde_json::Value, seed: u64) -> Summary {
    let p = common::typed(params);
    let prepared = prepare(&ShapeSet { objects }, 0.5, OnUnstable::Fail).unwrap().objects;
    let records = generate(&prepared, &p, seed, &Counters::default(), &|_| {}).unwrap();
    let splits = stage_simulate::dataset::splits(&records, &prepared, &p, seed);
    let (traj, sims) = dataset_tables(&records, &splits, &prepared);
    Summary::from_tables(&traj, &sims, Some(p.friction)).unwrap()
}

#[test]
fn cube_dataset_statistics_are_comparable_to_the_original() {
    let s = summary_of(common::cube(), serde_json::json!({"simulations": 300}), 11);
    for line in s.lines() {
        println!("{line}");
    }
    // The original (4000 sims of the same cube): frames 14 / 20 / 35, displacement
    // 0.71 / 1.76 / 4.27 m, |total rotation| median 111°, |ω0| median 1.94 rad/s.
    assert!((16.0..=24.0).contains(&s.frames.median), "median frames {}", s.frames.median);
    assert!(s.final_displacement_m.min > 0.5 && s.final_displacement_m.max < 5.0, "{:?}", s.final_displacement_m);
    assert!((1.2..=2.4).contains(&s.final_displacement_m.median), "{:?}", s.final_displacement_m);
    assert!((60.0..=180.0).contains(&s.abs_total_rotation_deg.median), "{:?}", s.abs_total_rotation_deg);
    assert!(s.initial_speed_mps.min >= 1.0 && s.initial_speed_mps.max <= 2.0);
    assert!((1.0..=3.0).contains(&s.abs_initial_spin_radps.median), "{:?}", s.abs_initial_spin_radps);
    // Split by simulation for a single object: 20 % test, 10 % of the rest val.
    assert_eq!(s.splits.get("test"), Some(&60));
    assert_eq!(s.splits.get("val"), Some(&24));
    assert_eq!(s.splits.get("train"), Some(&216));
}

/// The original cube data (8 000 Bullet simulations of the 0.6 m cube): median and mean of
/// displacement (m), |rotation| (degrees) and frames per simulation.
const ORIGINAL: [(&str, f64, f64); 3] = [("displacement", 1.757, 1.824), ("|rotation|", 109.2, 144.2), ("frames", 20.0, 20.4)];

/// The original's rest tail (s): median and mean of the time from the first frame of the trailing
/// run of frames at rest (|v| < 0.05 m/s, |ω| < 0.1 rad/s) to the end.
const ORIGINAL_REST_TAIL: (f64, f64) = (0.58, 0.72);

/// Median and mean of displacement, |rotation| and frames (as [`ORIGINAL`]), then of the rest tail.
fn cube_medians_and_means(params: serde_json::Value) -> [(f64, f64); 4] {
    let s = summary_of(common::cube(), params, 2018);
    let d = &s.distributions;
    [d.displacement_m, d.abs_rotation_deg, d.frames, d.rest_tail_s].map(|q| (q.median, q.mean))
}

/// 4 000 simulations, as many as each split of the original: the standard errors of the median
/// and mean |rotation| are then about 2 % (the rotation's spread is about its mean), well inside
/// the 5 % band, while the full 10 000 would take the test several times as long.
#[test]
fn default_contact_spins_the_cube_as_the_original_did() {
    let ours = cube_medians_and_means(serde_json::json!({"simulations": 4000}));
    for ((name, median, mean), (m, a)) in ORIGINAL.iter().zip(ours) {
        println!("{name}: median {m:.3} (original {median}), mean {a:.3} (original {mean})");
        assert!((m / median - 1.0).abs() < 0.05, "{name}: median {m} against the original's {median}");
        assert!((a / mean - 1.0).abs() < 0.05, "{name}: mean {a} against the original's {mean}");
    }
    // The stopping rule is the original's sleeping rule, so the rest tail varies as its did
    // (a fixed count of slow steps would give every simulation the same tail).
    let (m, a) = ours[3];
    println!("rest tail: median {m:.3} s (original {}), mean {a:.3} s (original {})", ORIGINAL_REST_TAIL.0, ORIGINAL_REST_TAIL.1);
    assert!((m - ORIGINAL_REST_TAIL.0).abs() < 0.1, "rest tail median {m} s against the original's {}", ORIGINAL_REST_TAIL.0);
    assert!((a - ORIGINAL_REST_TAIL.1).abs() < 0.1, "rest tail mean {a} s against the original's {}", ORIGINAL_REST_TAIL.1);
    // Friction at the exact corners brakes the spin harder: the cube turns over 7 % less.
    let corners = cube_medians_and_means(serde_json::json!({"simulations": 4000, "friction_points": "corners"}));
    let (m, a) = corners[1];
    assert!(m < 0.93 * ORIGINAL[1].1 && a < 0.93 * ORIGINAL[1].2, "exact corners: median {m}, mean {a}");
}

#[test]
fn discards_stay_below_one_percent_for_every_kind_of_object() {
    for (name, objects) in
        [("cube", common::cube()), ("cylinders", common::cylinders()), ("cups", common::cups()), ("bins", common::bins())]
    {
        let s = summary_of(objects, serde_json::json!({"simulations": 150}), 5);
        println!("{name}: {}", s.lines()[0]);
        for line in &s.lines()[1..] {
            println!("{line}");
        }
        let discarded = s.fell_over.fraction + s.never_at_rest.fraction;
        assert!(discarded < 0.01, "{name}: {:.2} % discarded", 100.0 * discarded);
    }
}

#[test]
fn a_kicked_run_follows_the_plain_run_until_the_kick() {
    let p = common::typed(serde_json::json!({}));
    let cfg = run_config(&p);
    let prepared =
        prepare(&ShapeSet { objects: vec![meshes::cylinder("cylinders/000", 0.3, 0.6, 48)] }, 0.5, OnUnstable::Fail).unwrap().objects;
    let obj = prepared[0].scaled([1.1, 0.9, 0.8]);
    let push = Push { point: [-0.33, 0.0, 0.05], dir: [1.0, 0.0, 0.0], speed: 1.5 };
    let Outcome::Done(plain) = run(&obj, &push, None, &cfg).outcome else { panic!("plain run discarded") };
    let kick = Kick { frame: 5, dv: [0.0, 0.0, 0.15], domega: 0.1 };
    let Outcome::Done(kicked) = run(&obj, &push, Some(kick), &cfg).outcome else { panic!("kicked run discarded") };
    assert_eq!(plain.frames[..=5], kicked.frames[..=5]);
    // Right after the kick the sideways velocity jumps by about the kick.
    let dvz = kicked.frames[6].vz - plain.frames[6].vz;
    assert!((dvz - 0.15).abs() < 0.03, "Δvz {dvz}");
    assert!(kicked.frames[6].omega > plain.frames[6].omega);
}
