//! The stages end to end: outputs, bit-identical reruns across thread counts, perturbed datasets,
//! combining, and rejected parameters.

mod common;

use stage_api::schema;
use stage_api::{Stage, StageContext, Table};
use stage_simulate::{meshes, CombineStage, SimulateStage};

fn bytes(dir: &std::path::Path, name: &str) -> Vec<u8> {
    std::fs::read(dir.join(name)).unwrap()
}

#[test]
fn outputs_are_complete_and_bit_identical_across_runs_and_thread_counts() {
    let tmp = tempfile::tempdir().unwrap();
    let shapes = tmp.path().join("shapes");
    let mut objects = common::cylinders();
    objects.extend(common::cups());
    common::write_shapes(&shapes, objects);
    let params = serde_json::json!({"simulations": 40});
    let a = common::run_simulate(tmp.path(), "a", &shapes, params.clone(), 1);
    let b = common::run_simulate(tmp.path(), "b", &shapes, params.clone(), 2);
    let c = common::run_simulate(tmp.path(), "c", &shapes, params, 2);
    for name in [schema::TRAJECTORIES, schema::SIMULATIONS, schema::SUMMARY] {
        assert_eq!(bytes(&a, name), bytes(&b, name), "{name} differs between 1 and 2 threads");
        assert_eq!(bytes(&b, name), bytes(&c, name), "{name} differs between two runs");
    }
    for name in schema::SHAPE_TABLES {
        assert_eq!(bytes(&a, name), bytes(&shapes, name), "{name} is copied through");
    }
    for name in ["trajectories.svg", "trajectories.png"] {
        assert!(std::fs::metadata(a.join(name)).unwrap().len() > 1000, "{name}");
    }

    let traj = Table::read_parquet(&a.join(schema::TRAJECTORIES)).unwrap();
    let sims = Table::read_parquet(&a.join(schema::SIMULATIONS)).unwrap();
    assert_eq!(sims.rows(), 40);
    let frames: i64 = sims.get_i64("frames").unwrap().iter().sum();
    assert_eq!(traj.rows() as i64, frames);
    // Frame 0 is at the origin, unrotated, right after the impulse; steps are multiples of 10
    // except the final frame.
    let (f, st, x, yaw) =
        (traj.get_i64("frame").unwrap(), traj.get_i64("step").unwrap(), traj.get_f64("x").unwrap(), traj.get_f64("yaw").unwrap());
    let ids = traj.get_i64("sim_id").unwrap();
    for r in 0..traj.rows() {
        let last = r + 1 == traj.rows() || ids[r + 1] != ids[r];
        if f[r] == 0 {
            assert!(x[r] == 0.0 && yaw[r] == 0.0 && st[r] == 0);
        } else if !last {
            assert_eq!(st[r], 10 * f[r]);
        } else {
            assert!(st[r] > 10 * (f[r] - 1) && st[r] <= 10 * f[r], "final frame step {} of frame {}", st[r], f[r]);
        }
    }
    // Splits follow the objects; the cup family's `train`/`test` objects keep theirs.
    let (obj, split) = (sims.get_str("object_id").unwrap(), sims.get_str("split").unwrap());
    for (o, s) in obj.iter().zip(split) {
        let want = match o.as_str() {
            "cylinders/002" | "mugs/001" => "test",
            _ => "train",
        };
        assert_eq!(s, want, "{o}");
    }
    let summary: serde_json::Value = serde_json::from_slice(&bytes(&a, schema::SUMMARY)).unwrap();
    assert_eq!(summary["simulations"], 40);
    assert!(summary["frames"]["median"].as_f64().unwrap() > 5.0);
}

#[test]
fn perturbed_dataset_with_twins() {
    let tmp = tempfile::tempdir().unwrap();
    let shapes = tmp.path().join("shapes");
    common::write_shapes(&shapes, common::bins());
    let out = common::run_simulate(
        tmp.path(),
        "p",
        &shapes,
        serde_json::json!({"simulations": 20, "perturb": true, "unperturbed_twins": true}),
        2,
    );
    let sims = Table::read_parquet(&out.join(schema::SIMULATIONS)).unwrap();
    assert_eq!(sims.rows(), 40);
    let (pf, frames) = (sims.get_i64("perturbed_frame").unwrap(), sims.get_i64("frames").unwrap());
    let (dvx, dvz, dw) =
        (sims.get_f64("perturb_dvx").unwrap(), sims.get_f64("perturb_dvz").unwrap(), sims.get_f64("perturb_domega").unwrap());
    for i in 0..40 {
        if i < 20 {
            assert!(pf[i] >= 1 && pf[i] < frames[i] - 1, "sim {i}: kicked at frame {} of {}", pf[i], frames[i]);
            assert!(dvx[i].hypot(dvz[i]) <= 0.2 && (0.0..0.2).contains(&dw[i]));
        } else {
            assert_eq!((pf[i], dvx[i], dvz[i], dw[i]), (-1, 0.0, 0.0, 0.0), "twin {i}");
        }
    }
}

#[test]
fn combine_renumbers_simulations_and_unites_objects() {
    let tmp = tempfile::tempdir().unwrap();
    let (s1, s2) = (tmp.path().join("s1"), tmp.path().join("s2"));
    common::write_shapes(&s1, common::cube());
    let mut two = common::cube();
    two.extend(common::cups());
    common::write_shapes(&s2, two);
    let a = common::run_simulate(tmp.path(), "a", &s1, serde_json::json!({"simulations": 6}), 1);
    let b = common::run_simulate(tmp.path(), "b", &s2, serde_json::json!({"simulations": 5}), 1);

    let out = tmp.path().join("combined");
    std::fs::create_dir_all(&out).unwrap();
    let stage = CombineStage;
    let mut ctx = StageContext::for_test("combine/all", stage.params(&serde_json::Map::new()).unwrap(), out.clone());
    ctx.inputs.insert("datasets".into(), vec![a.clone(), b.clone()]);
    stage.run(&ctx).unwrap();

    let sims = Table::read_parquet(&out.join(schema::SIMULATIONS)).unwrap();
    assert_eq!(sims.get_i64("sim_id").unwrap(), (0..11).collect::<Vec<i64>>().as_slice());
    let sb = Table::read_parquet(&b.join(schema::SIMULATIONS)).unwrap();
    assert_eq!(&sims.get_str("object_id").unwrap()[6..], sb.get_str("object_id").unwrap());
    assert_eq!(&sims.get_str("split").unwrap()[6..], sb.get_str("split").unwrap());
    let traj = Table::read_parquet(&out.join(schema::TRAJECTORIES)).unwrap();
    let tb = Table::read_parquet(&b.join(schema::TRAJECTORIES)).unwrap();
    let ta = Table::read_parquet(&a.join(schema::TRAJECTORIES)).unwrap();
    assert_eq!(traj.rows(), ta.rows() + tb.rows());
    let ids = traj.get_i64("sim_id").unwrap();
    assert_eq!(ids[ta.rows()], 6 + tb.get_i64("sim_id").unwrap()[0]);
    assert_eq!(&traj.get_f64("x").unwrap()[ta.rows()..], tb.get_f64("x").unwrap());
    // The cube is in both inputs but listed once.
    let objects = Table::read_parquet(&out.join(schema::OBJECTS)).unwrap();
    assert_eq!(objects.get_str("object_id").unwrap(), &["cuboids/000", "mugs/000", "mugs/001"]);
    let verts = Table::read_parquet(&out.join(schema::MESH_VERTICES)).unwrap();
    let v2 = Table::read_parquet(&s2.join(schema::MESH_VERTICES)).unwrap();
    assert_eq!(verts.rows(), v2.rows());
    assert!(out.join("trajectories.png").exists() && out.join(schema::SUMMARY).exists());
}

#[test]
fn bad_parameters_are_rejected_with_their_names() {
    let stage = SimulateStage;
    for (raw, key) in [
        (serde_json::json!({"friction": -0.1}), "friction"),
        (serde_json::json!({"friction": 0.0}), "friction"),
        (serde_json::json!({"speed": [2.0, 1.0]}), "speed"),
        (serde_json::json!({"speed": [0.0, 1.0]}), "speed"),
        (serde_json::json!({"scale": [0.0, 1.5]}), "scale"),
        (serde_json::json!({"scale": [-0.5, 1.5]}), "scale"),
        (serde_json::json!({"density": 0.0}), "density"),
        (serde_json::json!({"rest_steps": 0}), "rest_steps"),
        (serde_json::json!({"max_tilt_deg": 95.0}), "max_tilt_deg"),
        (serde_json::json!({"unperturbed_twins": true}), "unperturbed_twins"),
        (serde_json::json!({"frcition": 0.1}), "frcition"),
        (serde_json::json!({"friction_model": "magic"}), "friction_model"),
        (serde_json::json!({"friction_points": "edges"}), "friction_points"),
        (serde_json::json!({"friction_inset": 0.0}), "friction_inset"),
        (serde_json::json!({"friction_inset": 1.1}), "friction_inset"),
    ] {
        let e = stage.params(raw.as_object().unwrap()).unwrap_err();
        assert_eq!(e.key(), key, "{raw}: {e}");
        assert!(e.to_string().contains(key), "{e}");
    }
    assert!(CombineStage.params(serde_json::json!({"simulations": 3}).as_object().unwrap()).is_err());
}

#[test]
fn an_object_that_cannot_stand_is_named() {
    let tmp = tempfile::tempdir().unwrap();
    let shapes = tmp.path().join("shapes");
    // A cone standing on its tip: a cylinder profile collapsed to a point at the bottom.
    let mut cone = meshes::cylinder("cones/000", 0.3, 0.6, 24);
    let ymin = cone.vertices.iter().map(|v| v[1]).fold(f64::MAX, f64::min);
    for v in &mut cone.vertices {
        if v[1] == ymin {
            v[0] = 0.0;
            v[2] = 0.0;
        }
    }
    common::write_shapes(&shapes, vec![meshes::cuboid("cuboids/000", [0.6, 0.6, 0.6]), cone]);
    let stage = SimulateStage;
    let run = |on_unstable: &str, dir: &str| {
        let out = tmp.path().join(dir);
        std::fs::create_dir_all(&out).unwrap();
        let params = serde_json::json!({"simulations": 2, "on_unstable": on_unstable});
        let mut ctx = StageContext::for_test("simulate/x", stage.params(params.as_object().unwrap()).unwrap(), out.clone());
        ctx.inputs.insert("shapes".into(), vec![shapes.clone()]);
        (stage.run(&ctx), out)
    };
    // Skipped by default, by name, and the cube alone simulated ...
    let (ok, out) = run("skip", "skip");
    ok.unwrap();
    let summary = std::fs::read_to_string(out.join("summary.json")).unwrap();
    assert!(summary.contains("skipped_unstable") && summary.contains("cones/000"), "{summary}");
    // ... or, with `on_unstable: fail`, the stage fails naming it.
    let e = run("fail", "fail").0.unwrap_err().to_string();
    assert!(e.contains("cones/000") && e.contains("cannot stand"), "{e}");
}
