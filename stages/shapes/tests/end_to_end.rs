//! The `shapes` stage run as the runner runs it: procedural families, a folder of meshes in
//! every supported format (including one that is not closed), and unusable files.

use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

use stage_api::schema::{MESH_TRIANGLES, MESH_VERTICES, OBJECTS, POINTS};
use stage_api::{Stage, StageContext, StageError, Table};
use stage_shapes::{cuboid, cylinder, ShapesStage, TriMesh};

const OBJECT_COLUMNS: [&str; 19] = [
    "object_id",
    "family",
    "split",
    "volume",
    "sxx",
    "syy",
    "szz",
    "sxy",
    "sxz",
    "syz",
    "min_x",
    "min_y",
    "min_z",
    "max_x",
    "max_y",
    "max_z",
    "method",
    "triangles",
    "source",
];

/// Runs the stage with `params` into `out`, returning its log lines.
fn run(params: serde_json::Value, out: &Path) -> Result<Vec<String>, StageError> {
    let stage = ShapesStage;
    let normalised = stage.params(params.as_object().unwrap()).map_err(StageError::from)?;
    std::fs::create_dir_all(out).unwrap();
    let mut ctx = StageContext::for_test("shapes/test", normalised, out.to_path_buf());
    let lines = Arc::new(Mutex::new(Vec::new()));
    let sink = lines.clone();
    ctx.log_sink = Arc::new(move |l: &str| sink.lock().unwrap().push(l.to_string()));
    stage.run(&ctx)?;
    let lines = lines.lock().unwrap().clone();
    Ok(lines)
}

fn read(dir: &Path, name: &str) -> Table {
    Table::read_parquet(&dir.join(name)).unwrap()
}

fn count(values: &[String], want: &str) -> usize {
    values.iter().filter(|v| *v == want).count()
}

#[test]
fn families_have_the_reported_counts_and_are_byte_for_byte_reproducible() {
    let tmp = tempfile::tempdir().unwrap();
    for (family, n, splits) in
        [("cuboid", 1, [0, 0, 0, 1]), ("cylinders", 200, [144, 16, 40, 0]), ("mugs", 37, [27, 3, 7, 0]), ("trashcans", 47, [34, 4, 9, 0])]
    {
        let (a, b) = (tmp.path().join(format!("{family}-a")), tmp.path().join(format!("{family}-b")));
        let log = run(serde_json::json!({ "family": family }), &a).unwrap();
        run(serde_json::json!({ "family": family }), &b).unwrap();

        let objects = read(&a, OBJECTS);
        let names: Vec<&str> = objects.columns.iter().map(|c| c.name.as_str()).collect();
        assert_eq!(names, OBJECT_COLUMNS);
        assert_eq!(objects.rows(), n, "{family}");
        let ids = objects.get_str("object_id").unwrap();
        assert_eq!(ids[0], format!("{family}/000"));
        let split = objects.get_str("split").unwrap();
        let got = ["train", "val", "test", "any"].map(|s| count(split, s));
        assert_eq!(got, splits, "{family} split");
        // Every generated surface is closed, so every object gets exact mass properties.
        assert_eq!(count(objects.get_str("method").unwrap(), "exact"), n, "{family}");
        assert!(objects.get_f64("volume").unwrap().iter().all(|&v| v > 0.0));
        // Centre-of-mass frame: the box straddles the origin, base below it.
        let (min_y, max_y) = (objects.get_f64("min_y").unwrap(), objects.get_f64("max_y").unwrap());
        assert!(min_y.iter().zip(max_y).all(|(lo, hi)| *lo < 0.0 && *hi > 0.0));
        // ShapeNet's scale: every bounding box but the cube's has a unit diagonal.
        let diagonal = |i: usize| {
            let e = |a: &str| objects.get_f64(&format!("max_{a}")).unwrap()[i] - objects.get_f64(&format!("min_{a}")).unwrap()[i];
            (e("x").powi(2) + e("y").powi(2) + e("z").powi(2)).sqrt()
        };
        let want = if family == "cuboid" { 0.6 * 3f64.sqrt() } else { 1.0 };
        assert!((0..n).all(|i| (diagonal(i) - want).abs() < 1e-9), "{family}: diagonal {}", diagonal(0));

        let points = read(&a, POINTS);
        assert_eq!(points.rows(), 1024 * n);
        for id in ids {
            assert_eq!(count(points.get_str("object_id").unwrap(), id), 1024);
        }
        let vertices = read(&a, MESH_VERTICES);
        let triangles = read(&a, MESH_TRIANGLES);
        let total: i64 = objects.get_i64("triangles").unwrap().iter().sum();
        assert_eq!(triangles.rows() as i64, total);
        assert!(vertices.rows() > 0);

        for file in [OBJECTS, POINTS, MESH_VERTICES, MESH_TRIANGLES, "preview.svg", "preview.png"] {
            let (x, y) = (std::fs::read(a.join(file)).unwrap(), std::fs::read(b.join(file)).unwrap());
            assert!(!x.is_empty());
            assert!(x == y, "{family}: {file} differs between two runs");
        }
        let noun = if n == 1 { "object" } else { "objects" };
        assert!(log.iter().any(|l| l.starts_with(&format!("{family}: {n} {noun} ("))), "{log:?}");
        eprintln!("{}", log.last().unwrap());
    }
}

#[test]
fn the_cube_is_the_originals() {
    let tmp = tempfile::tempdir().unwrap();
    run(serde_json::json!({ "family": "cuboid" }), tmp.path()).unwrap();
    let o = read(tmp.path(), OBJECTS);
    assert!((o.get_f64("volume").unwrap()[0] - 0.216).abs() < 1e-12);
    // ∫x² dV of a 0.6 m cube = V a²/12.
    assert!((o.get_f64("sxx").unwrap()[0] - 0.216 * 0.36 / 12.0).abs() < 1e-12);
    assert!((o.get_f64("min_y").unwrap()[0] + 0.3).abs() < 1e-12);
    assert_eq!(o.get_str("split").unwrap()[0], "any");
}

// ---- writing meshes in the three formats ----

fn write_obj(path: &Path, m: &TriMesh) {
    let mut s = String::from("# test mesh\n");
    for v in &m.vertices {
        s += &format!("v {} {} {}\n", v[0], v[1], v[2]);
    }
    for t in &m.triangles {
        s += &format!("f {} {} {}\n", t[0] + 1, t[1] + 1, t[2] + 1);
    }
    std::fs::write(path, s).unwrap();
}

fn write_ply(path: &Path, m: &TriMesh) {
    let mut s = format!(
        "ply\nformat ascii 1.0\nelement vertex {}\nproperty float x\nproperty float y\nproperty float z\nelement face {}\nproperty list uchar int vertex_indices\nend_header\n",
        m.vertices.len(),
        m.triangles.len()
    );
    for v in &m.vertices {
        s += &format!("{} {} {}\n", v[0], v[1], v[2]);
    }
    for t in &m.triangles {
        s += &format!("3 {} {} {}\n", t[0], t[1], t[2]);
    }
    std::fs::write(path, s).unwrap();
}

fn write_stl(path: &Path, m: &TriMesh) {
    let tris: Vec<stl_io::Triangle> = m
        .triangles
        .iter()
        .map(|&t| stl_io::Triangle {
            normal: stl_io::Normal::new([0.0, 0.0, 0.0]),
            vertices: m.corners(t).map(|p| stl_io::Vertex::new([p[0] as f32, p[1] as f32, p[2] as f32])),
        })
        .collect();
    let mut f = std::fs::File::create(path).unwrap();
    stl_io::write_stl(&mut f, tris.iter()).unwrap();
}

fn by_id(t: &Table, column: &str, id: &str) -> f64 {
    let i = t.get_str("object_id").unwrap().iter().position(|x| x == id).unwrap_or_else(|| panic!("no {id}"));
    t.get_f64(column).unwrap()[i]
}

fn str_by_id(t: &Table, column: &str, id: &str) -> String {
    let i = t.get_str("object_id").unwrap().iter().position(|x| x == id).unwrap();
    t.get_str(column).unwrap()[i].clone()
}

#[test]
fn a_folder_of_obj_stl_and_ply_imports_end_to_end_including_an_open_mesh() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("bins");
    std::fs::create_dir_all(dir.join("nested")).unwrap();
    let closed = cylinder(0.2, 0.4, 48);
    write_obj(&dir.join("closed.obj"), &closed);
    // The same cylinder without its top cap (the fan around the last vertex, the top pole).
    let pole = (closed.vertices.len() - 1) as u32;
    let mut open = closed.clone();
    open.triangles.retain(|t| !t.contains(&pole));
    write_obj(&dir.join("open.obj"), &open);
    // Duplicated and flipped faces, as a PLY in a subfolder.
    let mut damaged = closed.clone();
    damaged.triangles.extend_from_slice(&closed.triangles[..6]);
    for t in &mut damaged.triangles[60..64] {
        t.swap(1, 2);
    }
    write_ply(&dir.join("nested/damaged.ply"), &damaged);
    // A box, z-up in the file: 0.3 (x) × 0.2 (y) × 0.5 (z) m; an extra zero-area triangle.
    let mut b = cuboid([0.3, 0.5, 0.2]);
    b.vertices = b.vertices.iter().map(|v| [v[0], -v[2], v[1]]).collect();
    b.triangles.push([0, 0, 1]);
    write_stl(&dir.join("box.stl"), &b);

    let out = tmp.path().join("out");
    let log = run(
        // One orientation: each mesh in the pose the file's own settles in (several are tested
        // in the CLI tests).
        serde_json::json!({ "family": "mesh_dir", "mesh_dir": dir.to_str().unwrap(), "z_up": true, "voxel_size": 0.01, "size": "real_world", "rest_poses": 1 }),
        &out,
    )
    .unwrap();
    let o = read(&out, OBJECTS);
    let ids = o.get_str("object_id").unwrap();
    assert_eq!(ids, &["bins/box", "bins/closed", "bins/nested/damaged", "bins/open"]);
    assert_eq!(read(&out, POINTS).rows(), 4 * 1024);

    // z-up → y-up: the file's z extent (0.5 m) is now the height, recentred on the COM.
    assert!((by_id(&o, "max_y", "bins/box") - by_id(&o, "min_y", "bins/box") - 0.5).abs() < 1e-6);
    assert!((by_id(&o, "volume", "bins/box") - 0.03).abs() < 1e-7);
    assert_eq!(str_by_id(&o, "method", "bins/box"), "exact");
    assert!(log.iter().any(|l| l.contains("dropped 1 degenerate triangles in 1 meshes: bins/box")), "{log:?}");

    // The rotation turned the cylinder's axis from y to −z; its volume does not care.
    let exact = by_id(&o, "volume", "bins/closed");
    assert_eq!(str_by_id(&o, "method", "bins/closed"), "exact");
    for id in ["bins/open", "bins/nested/damaged"] {
        assert_eq!(str_by_id(&o, "method", id), "voxel", "{id}");
        let v = by_id(&o, "volume", id);
        let err = (v - exact).abs() / exact;
        eprintln!("{id}: voxel volume {v:.5} vs closed {exact:.5}: {:.2} %", 100.0 * err);
        assert!(err < 0.03, "{id}: {v} vs {exact}");
        let syy = by_id(&o, "syy", id);
        let want = by_id(&o, "syy", "bins/closed");
        assert!((syy - want).abs() / want < 0.06, "{id}: syy {syy} vs {want}");
    }
    assert_eq!(
        ShapesStage.external_inputs(
            &ShapesStage.params(serde_json::json!({"family": "mesh_dir", "mesh_dir": "meshes"}).as_object().unwrap()).unwrap()
        ),
        vec![PathBuf::from("meshes")]
    );
}

fn bad_folder(tmp: &Path, name: &str, contents: &[u8]) -> PathBuf {
    let dir = tmp.join(format!("bad-{name}"));
    std::fs::create_dir_all(&dir).unwrap();
    write_obj(&dir.join("a_good.obj"), &cuboid([0.2, 0.2, 0.2]));
    std::fs::write(dir.join(name), contents).unwrap();
    dir
}

#[test]
fn unusable_files_fail_naming_the_file_or_are_skipped_and_counted() {
    let tmp = tempfile::tempdir().unwrap();
    let cases: [(&str, &[u8], &str); 4] = [
        ("garbage.ply", b"this is not a mesh\n", "cannot be parsed"),
        ("garbage.stl", b"solid x\nfacet normal 0 0\nendsolid\n", "cannot be parsed"),
        ("vertices_only.obj", b"v 0 0 0\nv 1 0 0\nv 0 1 0\n", "has no triangles"),
        ("nan.obj", b"v 0 0 0\nv 1 0 0\nv 0 nan 1\nv 0 1 0\nf 1 2 3\nf 1 3 4\nf 1 4 2\nf 2 4 3\n", "non-finite"),
    ];
    for (name, contents, problem) in cases {
        let dir = bad_folder(tmp.path(), name, contents);
        let e =
            run(serde_json::json!({ "family": "mesh_dir", "mesh_dir": dir.to_str().unwrap() }), &tmp.path().join(format!("out-{name}")))
                .unwrap_err()
                .to_string();
        assert!(e.contains(name) && e.contains(problem), "{name}: {e}");
    }

    let dir = tmp.path().join("mixed");
    std::fs::create_dir_all(&dir).unwrap();
    write_obj(&dir.join("good.obj"), &cuboid([0.2, 0.3, 0.2]));
    for (name, contents, _) in cases {
        std::fs::write(dir.join(name), contents).unwrap();
    }
    let params = serde_json::json!({ "family": "mesh_dir", "mesh_dir": dir.to_str().unwrap(), "on_bad_mesh": "skip", "label": "mixed", "rest_poses": 1 });
    let out = tmp.path().join("out-mixed");
    let log = run(params, &out).unwrap();
    assert!(log.iter().any(|l| l == "mixed: skipped 4 of 5 mesh files as unusable"), "{log:?}");
    assert_eq!(log.iter().filter(|l| l.starts_with("skipping ")).count(), 4);
    let o = read(&out, OBJECTS);
    assert_eq!(o.get_str("object_id").unwrap(), &["mixed/good"]);
    assert_eq!(o.get_str("split").unwrap(), &["any"]);

    // Nothing usable at all is an error even when skipping.
    let only_bad = tmp.path().join("only-bad");
    std::fs::create_dir_all(&only_bad).unwrap();
    std::fs::write(only_bad.join("x.ply"), b"nope").unwrap();
    let e = run(
        serde_json::json!({ "family": "mesh_dir", "mesh_dir": only_bad.to_str().unwrap(), "on_bad_mesh": "skip" }),
        &tmp.path().join("o2"),
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("only-bad") && e.contains("none of the 1"), "{e}");
}
