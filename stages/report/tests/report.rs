//! The report stage on small hand-made evaluation artifacts written to a temporary folder.

use std::path::{Path, PathBuf};

use stage_api::schema::evaluation::{
    FinalState, FinalStateRow, HorizonErrorRow, PerStep, PerTrajectory, RolloutRow, Rollouts, StepErrorRow, Stopping, StoppingRow,
};
use stage_api::schema::MeshVertices;
use stage_api::{ReportTable, Stage, StageContext};
use stage_report::ReportStage;

/// Each metric column is `scale · horizon · sim · factor` with these factors, so that the mean
/// over sims 1 and 2 is `1.5 · scale · horizon · factor`, exact in binary.
const FACTORS: [(&str, f64); 7] = [
    ("single_pos_cm", 1.0 / 64.0),
    ("single_coord_pos_cm", 1.0 / 128.0),
    ("single_rot_deg", 1.0 / 8.0),
    ("multi_pos_cm", 1.0),
    ("multi_rot_deg", 2.0),
    ("multi_avg_pos_cm", 0.5),
    ("multi_avg_rot_deg", 1.0),
];

/// An `evaluate` artifact with rows in scrambled horizon order.
fn evaluation(dir: &Path, scale: f64, horizons: &[i64]) -> PathBuf {
    std::fs::create_dir_all(dir).unwrap();
    let rows: Vec<(i64, i64)> = horizons.iter().rev().flat_map(|&h| [(2, h), (1, h)]).collect();
    // Each error column is the horizon times the sim id times its factor.
    let mut t = PerTrajectory::default();
    for &(sim, h) in &rows {
        let e = |name: &str| scale * h as f64 * sim as f64 * FACTORS.iter().find(|f| f.0 == name).unwrap().1;
        t.push(HorizonErrorRow {
            sim_id: sim,
            object_id: "cylinders/007".into(),
            frames: 20,
            horizon: h,
            single_pos_cm: e("single_pos_cm"),
            single_coord_pos_cm: e("single_coord_pos_cm"),
            single_rot_deg: e("single_rot_deg"),
            multi_pos_cm: e("multi_pos_cm"),
            multi_rot_deg: e("multi_rot_deg"),
            multi_avg_pos_cm: e("multi_avg_pos_cm"),
            multi_avg_rot_deg: e("multi_avg_rot_deg"),
        });
    }
    t.write(dir).unwrap();
    let mut finals = FinalState::default();
    for (sim, pos, rot) in [(1, 2.0, 1.0), (2, 6.0, 2.0)] {
        let row = FinalStateRow {
            sim_id: sim,
            object_id: "cylinders/007".into(),
            frames: 20,
            steps: 30,
            final_pos_cm: pos * scale,
            final_rot_deg: rot * scale,
        };
        finals.push(row);
    }
    finals.write(dir).unwrap();
    let mut steps = PerStep::default();
    for (sim, k) in (0..=40).flat_map(|s| [(1, s), (2, s)]) {
        let pos_cm = scale * (k * sim) as f64;
        steps.push(StepErrorRow { sim_id: sim, step: k, t_s: k as f64 / 6.0, pos_cm, rot_deg: 2.0 * pos_cm });
    }
    steps.write(dir).unwrap();
    let mut stops = Stopping::default();
    for (sim, k) in [(1, 1.0), (2, 3.0)] {
        stops.push(StoppingRow { sim_id: sim, frames: 20, step: 40, speed_cm_s: k * scale, omega_rad_s: 0.1 * k * scale });
    }
    stops.write(dir).unwrap();
    rollouts(dir, scale);
    dir.to_path_buf()
}

/// Truth, mean and one sample of sims 1 and 2, sliding along x and turning.
fn rollouts(dir: &Path, scale: f64) {
    let mut rows: Vec<(i64, &str, i64, f64, f64, f64)> = Vec::new();
    for sim in [1, 2] {
        for (source, off) in [("truth", 0.0), ("mean", 0.05 * scale), ("sample", 0.1 * scale)] {
            for f in 0..12 {
                let k = f.min(9) as f64;
                rows.push((sim, source, f, 0.1 * k + off, 0.02 * k * sim as f64, 0.2 * k));
            }
        }
    }
    let mut t = Rollouts::default();
    for (sim_id, source, frame, x, z, yaw) in rows {
        let (object_id, source, t_s) = ("cylinders/007".to_string(), source.to_string(), frame as f64 / 6.0);
        t.push(RolloutRow {
            sim_id,
            object_id,
            source,
            frame,
            t_s,
            x,
            z,
            yaw,
            scale_x: 1.2,
            scale_y: 1.0,
            scale_z: 0.7,
            ..RolloutRow::default()
        });
    }
    t.write(dir).unwrap();
}

/// A dataset folder with the mesh of `cylinders/007`: a 12-sided prism.
fn dataset(dir: &Path) -> PathBuf {
    std::fs::create_dir_all(dir).unwrap();
    let prism: Vec<[f64; 3]> = (0..24)
        .map(|i| {
            let a = (i % 12) as f64 * std::f64::consts::TAU / 12.0;
            [0.1 * a.cos(), if i < 12 { -0.1 } else { 0.1 }, 0.1 * a.sin()]
        })
        .collect();
    let mut vertices = MeshVertices::default();
    vertices.push_mesh("cylinders/007", &prism);
    vertices.write(dir).unwrap();
    dir.to_path_buf()
}

fn run(out: &Path, params: serde_json::Value, evaluations: Vec<PathBuf>, data: Vec<PathBuf>) -> Result<(), String> {
    std::fs::create_dir_all(out).unwrap();
    let params = ReportStage.params(params.as_object().unwrap()).map_err(|e| e.to_string())?;
    let mut ctx = StageContext::for_test("report/t", params, out.to_path_buf());
    ctx.inputs.insert("evaluations".into(), evaluations);
    if !data.is_empty() {
        ctx.inputs.insert("data".into(), data);
    }
    ReportStage.run(&ctx).map_err(|e| e.to_string())
}

fn csv_lines(out: &Path, name: &str) -> Vec<String> {
    std::fs::read_to_string(out.join(format!("{name}.csv"))).unwrap().lines().map(String::from).collect()
}

#[test]
fn table1_means_sit_beside_the_paper_values() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let evals = vec![
        evaluation(&d.join("rnn"), 4.0, &[15, 25, 40]),
        evaluation(&d.join("gru"), 2.0, &[15]),
        evaluation(&d.join("lstm1"), 1.0, &[15, 25, 40]),
        evaluation(&d.join("lstm3"), 0.5, &[15, 25, 40]),
    ];
    let out = d.join("out");
    run(&out, serde_json::json!({"table": "table1", "rows": ["rnn", "gru", "lstm1", "lstm3"]}), evals, vec![]).unwrap();
    let lines = csv_lines(&out, "table1");
    assert_eq!(lines[0], "row,column,replicate,ours,sd,n,paper");
    assert_eq!(lines[1], "rnn,single_15_pos_cm,mean,1.40625,,1,0.1376"); // 1.5 · 4 · 15 / 64
    for want in [
        "lstm3,single_15_pos_cm,mean,0.17578125,,1,0.0773",
        "lstm3,single_25_rot_deg,mean,2.34375,,1,0.4478",
        "lstm3,multi_25_pos_cm,mean,18.75,,1,4.497",
        "lstm3,multi_25_rot_deg,mean,37.5,,1,43.64",
        "lstm3,multi_avg_25_pos_cm,mean,9.375,,1,",
        "lstm1,single_coord_15_pos_cm,mean,0.17578125,,1,",
        "gru,multi_15_pos_cm,mean,45,,1,10.58",
        // No horizon 25 in the gru evaluation: ours is missing, the paper's is still shown.
        "gru,multi_25_pos_cm,mean,,,0,15.87",
    ] {
        assert!(lines.iter().any(|l| l == want), "no line `{want}` in\n{}", lines.join("\n"));
    }
    // 4 rows × (8 report + 4 averaged + 2 per-coordinate + 2 stopping) columns.
    assert_eq!(lines.len(), 1 + 4 * 16);
    // The stopping cells are the means over the simulations at rest early: (1 + 3) / 2 · scale.
    let stop = |col: &str| {
        lines.iter().find(|l| l.starts_with(&format!("lstm3,{col},mean,"))).unwrap().split(',').nth(3).unwrap().parse::<f64>().unwrap()
    };
    assert!((stop("stop_speed_cm_s") - 10.0 * stop("stop_omega_rad_s")).abs() < 1e-9 && stop("stop_speed_cm_s") > 0.0);
    let json: ReportTable = serde_json::from_str(&std::fs::read_to_string(out.join("table1.json")).unwrap()).unwrap();
    assert_eq!(json.name, "table1");
    let c = json.cell("rnn", "multi_15_rot_deg").unwrap();
    assert_eq!((c.ours, c.paper), (Some(180.0), Some(57.83)));
    let md = std::fs::read_to_string(out.join("table1.md")).unwrap();
    assert!(md.contains("| lstm3 | 0.1758 (0.0773) |"), "{md}");
}

#[test]
fn replicates_of_a_row_give_its_mean_and_spread() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    // lstm3 trained twice (errors scaled 0.5 and 1.5), the others once.
    let evals = vec![
        evaluation(&d.join("rnn"), 4.0, &[15, 25, 40]),
        evaluation(&d.join("gru"), 2.0, &[15, 25, 40]),
        evaluation(&d.join("lstm1"), 1.0, &[15, 25, 40]),
        evaluation(&d.join("lstm3"), 0.5, &[15, 25, 40]),
        evaluation(&d.join("lstm3-1"), 1.5, &[15, 25, 40]),
    ];
    let out = d.join("out");
    let params = serde_json::json!({"table": "table1", "rows": ["rnn", "gru", "lstm1", "lstm3"], "replicates": [1, 1, 1, 2]});
    run(&out, params, evals.clone(), vec![]).unwrap();
    let json: ReportTable = serde_json::from_str(&std::fs::read_to_string(out.join("table1.json")).unwrap()).unwrap();
    let c = json.cell("lstm3", "multi_25_pos_cm").unwrap();
    // 18.75 and 56.25 cm: mean 37.5, sample sd 26.52.
    assert_eq!(c.replicates, vec![18.75, 56.25]);
    assert_eq!(c.ours, Some(37.5));
    assert!((c.sd.unwrap() - 18.75 * 2f64.sqrt()).abs() < 1e-9);
    assert_eq!(json.cell("rnn", "multi_25_pos_cm").unwrap().n(), 1);
    let lines = csv_lines(&out, "table1");
    assert!(lines.contains(&"lstm3,multi_25_pos_cm,1,56.25,,1,4.497".to_string()), "{lines:?}");
    let md = std::fs::read_to_string(out.join("table1.md")).unwrap();
    assert!(md.contains("| lstm3 (n = 2) |") && md.contains("Seeds per row: rnn 1, gru 1, lstm1 1, lstm3 2."), "{md}");
    // Counts that do not add up to the inputs are refused.
    let bad = serde_json::json!({"table": "table1", "rows": ["rnn", "gru", "lstm1", "lstm3"], "replicates": [1, 1, 1, 1]});
    assert!(run(&d.join("bad"), bad, evals.clone(), vec![]).unwrap_err().contains("5 evaluations"));

    let fig = d.join("fig");
    run(&fig, serde_json::json!({"table": "figure5", "rows": ["lstm3"], "replicates": [2]}), evals[3..].to_vec(), vec![]).unwrap();
    let lines = csv_lines(&fig, "figure5");
    // Step 40: 30 and 90 cm.
    assert!(lines.contains(&"lstm3,step_40_pos_cm,mean,60,42.42640687119285,2,20.9".to_string()), "{lines:?}");
    let svg = std::fs::read_to_string(fig.join("figure5.svg")).unwrap();
    assert!(svg.contains("mean ± sd, 2 seeds") && svg.contains("<polygon"), "the band is drawn");
    // The curve's data: one line per step, the band's sd beside the mean.
    let curve = std::fs::read_to_string(fig.join("figure5_curve.csv")).unwrap();
    let lines: Vec<&str> = curve.lines().collect();
    assert_eq!(lines[0], "row,step,t_s,pos_cm,pos_cm_sd,rot_deg,rot_deg_sd,seeds");
    assert_eq!(lines.len(), 1 + 41, "{curve}");
    let last: Vec<&str> = lines[41].split(',').collect();
    assert_eq!((last[0], last[1], last[3], last[4], last[7]), ("lstm3", "40", "60", "42.42640687119285", "2"), "{curve}");
}

#[test]
fn table2_and_table3_rows_follow_the_labels() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let evals: Vec<PathBuf> = [("a", 1.0), ("b", 2.0), ("c", 4.0)].iter().map(|(n, s)| evaluation(&d.join(n), *s, &[15, 25])).collect();
    let out2 = d.join("out2");
    run(&out2, serde_json::json!({"table": "table2", "rows": ["mugs", "trashcans", "combined"]}), evals.clone(), vec![]).unwrap();
    let lines = csv_lines(&out2, "table2");
    assert_eq!(lines[1], "mugs,multi_15_pos_cm,mean,22.5,,1,3.36");
    assert!(lines.contains(&"trashcans,multi_15_rot_deg,mean,90,,1,11.18".to_string()), "{lines:?}");
    assert!(lines.contains(&"combined,multi_avg_25_pos_cm,mean,75,,1,".to_string()), "{lines:?}");
    assert!(!lines.iter().any(|l| l.contains("single")));

    // Step models are measured at 25 steps as the paper did, beside their roll-out to rest; a
    // model without per-horizon rows (the no-RNN baseline) by its predicted rest pose.
    let out3 = d.join("out3");
    let direct = evaluation(&d.join("direct"), 1.0, &[]);
    let table3_inputs = vec![direct, evals[1].clone(), evals[2].clone()];
    run(&out3, serde_json::json!({"table": "table3", "rows": ["no_rnn", "mlp", "lstm3"]}), table3_inputs, vec![]).unwrap();
    assert_eq!(
        csv_lines(&out3, "table3"),
        vec![
            "row,column,replicate,ours,sd,n,paper",
            "no_rnn,final_pos_cm,mean,4,,1,12.95",
            "no_rnn,final_rot_deg,mean,1.5,,1,38.76",
            "no_rnn,rest_pos_cm,mean,4,,1,",
            "no_rnn,rest_rot_deg,mean,1.5,,1,",
            "mlp,final_pos_cm,mean,75,,1,8.338",
            "mlp,final_rot_deg,mean,150,,1,39.45",
            "mlp,rest_pos_cm,mean,8,,1,",
            "mlp,rest_rot_deg,mean,3,,1,",
            "lstm3,final_pos_cm,mean,150,,1,4.78",
            "lstm3,final_rot_deg,mean,300,,1,30.25",
            "lstm3,rest_pos_cm,mean,16,,1,",
            "lstm3,rest_rot_deg,mean,6,,1,",
        ]
    );
}

#[test]
fn table4_shows_the_confusion_matrix_and_auc() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("anomaly");
    std::fs::create_dir_all(&dir).unwrap();
    let json = serde_json::json!({
        "window_frames": 26, "threshold": -12.5, "threshold_rule": "…", "val_balanced_accuracy": 0.9,
        "test_balanced_accuracy": 0.875, "auc": 0.93,
        "confusion_pct": {"real_classified_real_pct": 91.5, "real_classified_fake_pct": 8.5,
                          "fake_classified_real_pct": 16.5, "fake_classified_fake_pct": 83.5},
        "confusion": {"real_as_real": 183, "real_as_fake": 17, "fake_as_real": 33, "fake_as_fake": 167},
        "mean_log_likelihood_real": 1.0, "mean_log_likelihood_fake": -30.0,
        "val_confusion_pct": {"real_classified_real_pct": 90.0, "real_classified_fake_pct": 10.0,
                              "fake_classified_real_pct": 12.0, "fake_classified_fake_pct": 88.0},
        "log_likelihood_quantiles": {"quantiles": [0.1, 0.25, 0.5, 0.75, 0.9],
            "val_real": [-20.0, -10.0, 0.0, 5.0, 8.0], "val_fake": [-90.0, -60.0, -30.0, -15.0, -5.0],
            "test_real": [-25.0, -14.0, -2.0, 4.0, 7.0], "test_fake": [-95.0, -62.0, -31.0, -16.0, -6.0]},
        "val": {"real": 50, "fake": 50, "fake_perturbed_in_window": 45},
        "test": {"real": 200, "fake": 200, "fake_perturbed_in_window": 190}
    });
    std::fs::write(dir.join("anomaly.json"), json.to_string()).unwrap();
    let out = tmp.path().join("out");
    run(&out, serde_json::json!({"table": "table4", "rows": ["trashcans"]}), vec![dir.clone()], vec![]).unwrap();
    assert_eq!(
        csv_lines(&out, "table4"),
        vec![
            "row,column,replicate,ours,sd,n,paper",
            "real,classified_real_pct,mean,91.5,,1,90.84",
            "real,classified_fake_pct,mean,8.5,,1,9.16",
            "fake,classified_real_pct,mean,16.5,,1,13.63",
            "fake,classified_fake_pct,mean,83.5,,1,86.37",
            "all,balanced_accuracy_pct,mean,87.5,,1,",
            "all,auc,mean,0.93,,1,",
            "real,val_classified_real_pct,mean,90,,1,",
            "fake,val_classified_real_pct,mean,12,,1,",
            "real,val_ll_q25,mean,-10,,1,",
            "real,test_ll_q25,mean,-14,,1,",
            "real,val_ll_median,mean,0,,1,",
            "real,test_ll_median,mean,-2,,1,",
            "real,val_ll_q75,mean,5,,1,",
            "real,test_ll_q75,mean,4,,1,",
            "fake,val_ll_q25,mean,-60,,1,",
            "fake,test_ll_q25,mean,-62,,1,",
            "fake,val_ll_median,mean,-30,,1,",
            "fake,test_ll_median,mean,-31,,1,",
            "fake,val_ll_q75,mean,-15,,1,",
            "fake,test_ll_q75,mean,-16,,1,",
        ]
    );
    let md = std::fs::read_to_string(out.join("table4.md")).unwrap();
    assert!(md.contains("200 real and 200 perturbed"), "{md}");

    // A second row (the physics baseline): its cells prefixed with its label, no paper values.
    let two = tmp.path().join("two");
    run(&two, serde_json::json!({"table": "table4", "rows": ["trashcans", "physics"]}), vec![dir.clone(), dir.clone()], vec![]).unwrap();
    let lines = csv_lines(&two, "table4");
    assert!(lines.contains(&"real,classified_real_pct,mean,91.5,,1,90.84".to_string()), "{lines:?}");
    assert!(lines.contains(&"physics_all,auc,mean,0.93,,1,".to_string()), "{lines:?}");
    assert_eq!(lines.len(), 1 + 2 * 20);
}

fn assert_images(out: &Path, name: &str) {
    let svg = std::fs::read_to_string(out.join(format!("{name}.svg"))).unwrap();
    assert!(svg.contains("<svg") && svg.len() > 2000, "{name}.svg is {} bytes", svg.len());
    let png = std::fs::read(out.join(format!("{name}.png"))).unwrap();
    assert!(png.starts_with(b"\x89PNG") && png.len() > 2000, "{name}.png is {} bytes", png.len());
}

#[test]
fn figure5_draws_both_panels_and_compares_the_last_step() {
    let tmp = tempfile::tempdir().unwrap();
    let e = evaluation(&tmp.path().join("e"), 0.5, &[15]);
    let out = tmp.path().join("out");
    run(&out, serde_json::json!({"table": "figure5", "rows": ["lstm3"]}), vec![e], vec![]).unwrap();
    assert_images(&out, "figure5");
    let svg = std::fs::read_to_string(out.join("figure5.svg")).unwrap();
    assert!(svg.contains("Position error (cm)") && svg.contains("Rotation error (deg)") && svg.contains("Time (s)"));
    let lines = csv_lines(&out, "figure5");
    // Step 40: 0.5 · 40 · 1.5 = 30 cm and twice that in degrees; mean over steps 0..40: 15 cm;
    // the error grows linearly, so step 40 over step 30 is 4/3.
    assert_eq!(
        lines[1..],
        [
            "lstm3,step_40_pos_cm,mean,30,,1,20.9",
            "lstm3,step_40_rot_deg,mean,60,,1,55.2",
            "lstm3,step_40_over_30_pos,mean,1.3333333333333333,,1,",
            "lstm3,step_40_over_30_rot,mean,1.3333333333333333,,1,",
            "lstm3,mean_pos_cm,mean,15,,1,",
            "lstm3,mean_rot_deg,mean,30,,1,"
        ]
    );
    // One seed: the curve without a band.
    let curve = std::fs::read_to_string(out.join("figure5_curve.csv")).unwrap();
    assert!(curve.lines().any(|l| l == "lstm3,40,6.666666666666666,30,,60,,1"), "{curve}");
}

#[test]
fn figures_3_and_4_draw_footprints_from_the_meshes() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let data = dataset(&d.join("data"));
    let evals: Vec<PathBuf> = ["rnn", "gru", "lstm1", "lstm3"].iter().map(|n| evaluation(&d.join(n), 1.0, &[15])).collect();
    let out3 = d.join("out3");
    run(
        &out3,
        serde_json::json!({"table": "figure3", "rows": ["rnn", "gru", "lstm1", "lstm3"], "examples": 2}),
        evals.clone(),
        vec![data.clone()],
    )
    .unwrap();
    assert_images(&out3, "figure3");
    let svg = std::fs::read_to_string(out3.join("figure3.svg")).unwrap();
    // One filled footprint per state, three states, eight panels.
    assert!(svg.matches("<polygon").count() >= 24, "{} polygons", svg.matches("<polygon").count());
    assert!(std::fs::read_to_string(out3.join("figure3.md")).unwrap().contains("cylinders/007"));

    let out4 = d.join("out4");
    run(&out4, serde_json::json!({"table": "figure4", "rows": ["mug", "trashcan"], "examples": 1}), evals[..2].to_vec(), vec![data])
        .unwrap();
    assert_images(&out4, "figure4");
    let svg = std::fs::read_to_string(out4.join("figure4.svg")).unwrap();
    assert!(svg.matches("<polygon").count() >= 2 * 5 * 3);
    // The truth rests from frame 9 on: the last column shows t = 9/6 s.
    assert!(svg.contains("t = 1.50 s"), "no panel at the rest frame");
}

#[test]
fn mismatched_inputs_are_named() {
    let tmp = tempfile::tempdir().unwrap();
    let e = evaluation(&tmp.path().join("e"), 1.0, &[15]);
    let out = tmp.path().join("out");
    let err = run(&out, serde_json::json!({"table": "table1", "rows": ["a", "b"]}), vec![e.clone()], vec![]).unwrap_err();
    assert!(err.contains("1 evaluations for 2 row labels"), "{err}");
    let err = run(&out, serde_json::json!({"table": "figure3", "rows": ["a"]}), vec![e.clone()], vec![]).unwrap_err();
    assert!(err.contains("data"), "{err}");
    let err = run(&out, serde_json::json!({"table": "table4", "rows": ["a"]}), vec![e], vec![]).unwrap_err();
    assert!(err.contains("anomaly.json is missing"), "{err}");
}
