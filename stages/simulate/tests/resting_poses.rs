//! Every resting pose the shapes stage emits for an imported mesh is one the simulator accepts:
//! generated meshes (convex and not, closed and open, z-up and y-up) go through the shapes
//! stage's import, its tables on disk and the simulate stage's check of every object. A mesh the
//! stage refuses must be one that has no such pose: no face of its convex hull holds it up by the
//! simulator's rule, found here by brute force over every plane through three of its vertices.

use proptest::prelude::*;
use stage_shapes::params::{Family, ShapesParams};
use stage_shapes::stage::import_mesh;
use stage_shapes::TriMesh;
use stage_shapes::{MeshProblem, ShapeObject};
use stage_simulate::params::OnUnstable;
use stage_simulate::shapes::ShapeSet;
use stage_simulate::stage::prepare;

use stage_shapes::vec3::{cross, dot, sub, Vec3 as V3};

/// The outward unit normals of the convex hull's faces: every plane through three vertices with
/// all the others on one side, each once.
fn hull_face_normals(v: &[V3]) -> Vec<V3> {
    let scale = v.iter().map(|p| dot(*p, *p).sqrt()).fold(0.0, f64::max);
    let tol = 1e-9 * scale;
    let mut normals: Vec<V3> = Vec::new();
    for i in 0..v.len() {
        for j in i + 1..v.len() {
            for k in j + 1..v.len() {
                let n = cross(sub(v[j], v[i]), sub(v[k], v[i]));
                let len = dot(n, n).sqrt();
                if len <= tol * scale {
                    continue;
                }
                let n = n.map(|c| c / len);
                let side = v.iter().map(|p| dot(sub(*p, v[i]), n));
                let (lo, hi) = side.fold((0.0f64, 0.0f64), |(lo, hi), d| (lo.min(d), hi.max(d)));
                if lo < -tol && hi > tol {
                    continue;
                }
                let outward = if hi > tol { n.map(|c| -c) } else { n };
                if !normals.iter().any(|m| dot(*m, outward) > 1.0 - 1e-9) {
                    normals.push(outward);
                }
            }
        }
    }
    normals
}

/// The rotation that turns the unit vector `n` onto −y (the shortest turn; a half turn about x
/// for +y).
fn turn_down(n: V3) -> [V3; 3] {
    let c = -n[1];
    if c < -1.0 + 1e-12 {
        return [[1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, -1.0]];
    }
    let w = cross(n, [0.0, -1.0, 0.0]);
    let wx = [[0.0, -w[2], w[1]], [w[2], 0.0, -w[0]], [-w[1], w[0], 0.0]];
    std::array::from_fn(|a| {
        std::array::from_fn(|b| {
            let square: f64 = (0..3).map(|m| wx[a][m] * wx[m][b]).sum();
            f64::from(u8::from(a == b)) + wx[a][b] + square / (1.0 + c)
        })
    })
}

/// The faces of the object's convex hull it stands on by the simulator's rule
/// (`stage_api::standing`), as their outward normals in the object's frame.
fn standing_faces(object: &ShapeObject) -> Vec<V3> {
    let v = &object.mesh.vertices;
    hull_face_normals(v)
        .into_iter()
        .filter(|n| {
            let r = turn_down(*n);
            let turned: Vec<V3> = v.iter().map(|p| [dot(r[0], *p), dot(r[1], *p), dot(r[2], *p)]).collect();
            stage_api::standing::footing(&turned).is_ok()
        })
        .collect()
}

/// A latitude-longitude sphere of `rings` × `segments` with the radius of each vertex given by
/// `radius(ring, segment)` (poles first), stretched by `axes`; closed, outward windings. With a
/// constant radius it is convex; with varying radii it is star-shaped and in general not.
fn sphere(rings: usize, segments: usize, axes: [f64; 3], radius: impl Fn(usize, usize) -> f64) -> TriMesh {
    let mut v = vec![[0.0, axes[1] * radius(0, 0), 0.0], [0.0, -axes[1] * radius(rings, 0), 0.0]];
    for i in 1..rings {
        let theta = std::f64::consts::PI * i as f64 / rings as f64;
        for j in 0..segments {
            let phi = 2.0 * std::f64::consts::PI * j as f64 / segments as f64;
            let r = radius(i, j);
            v.push([axes[0] * r * theta.sin() * phi.cos(), axes[1] * r * theta.cos(), axes[2] * r * theta.sin() * phi.sin()]);
        }
    }
    let at = |i: usize, j: usize| (2 + (i - 1) * segments + j % segments) as u32;
    let mut t = Vec::new();
    for j in 0..segments {
        t.push([0, at(1, j + 1), at(1, j)]);
        t.push([1, at(rings - 1, j), at(rings - 1, j + 1)]);
    }
    for i in 1..rings - 1 {
        for j in 0..segments {
            t.push([at(i, j), at(i, j + 1), at(i + 1, j + 1)]);
            t.push([at(i, j), at(i + 1, j + 1), at(i + 1, j)]);
        }
    }
    TriMesh::new(v, t)
}

/// A prism over a star-shaped polygon (radii per corner), `height` tall, its top shifted by
/// `lean`: closed, convex only when the radii are equal and the polygon is.
fn prism(radii: &[f64], height: f64, lean: [f64; 2]) -> TriMesh {
    let n = radii.len();
    let mut v = vec![[0.0, 0.0, 0.0], [lean[0], height, lean[1]]];
    for (y, d) in [(0.0, [0.0, 0.0]), (height, lean)] {
        for (k, r) in radii.iter().enumerate() {
            let phi = 2.0 * std::f64::consts::PI * k as f64 / n as f64;
            v.push([r * phi.cos() + d[0], y, r * phi.sin() + d[1]]);
        }
    }
    let (lo, hi) = (|k: usize| (2 + k % n) as u32, |k: usize| (2 + n + k % n) as u32);
    let mut t = Vec::new();
    for k in 0..n {
        t.push([0, lo(k), lo(k + 1)]);
        t.push([1, hi(k + 1), hi(k)]);
        t.push([lo(k), hi(k), hi(k + 1)]);
        t.push([lo(k), hi(k + 1), lo(k + 1)]);
    }
    TriMesh::new(v, t)
}

/// A generated mesh and what it is, for the failure message.
fn meshes() -> impl Strategy<Value = (String, TriMesh)> {
    let axes = prop::array::uniform3(0.2f64..1.0);
    let convex_sphere = (3usize..8, 4usize..10, axes.clone()).prop_map(|(rings, segments, axes)| {
        (format!("convex ellipsoid {rings}×{segments} {axes:?}"), sphere(rings, segments, axes, |_, _| 1.0))
    });
    let blob = (3usize..8, 4usize..10, axes, prop::collection::vec(0.4f64..1.0, 100)).prop_map(|(rings, segments, axes, r)| {
        let radius = move |i: usize, j: usize| r[(i * 13 + j * 7) % r.len()];
        (format!("blob {rings}×{segments} {axes:?}"), sphere(rings, segments, axes, radius))
    });
    let convex_prism = (3usize..12, 0.05f64..1.5, prop::array::uniform2(-0.6f64..0.6))
        .prop_map(|(n, h, lean)| (format!("leaning prism n={n} h={h} lean={lean:?}"), prism(&vec![0.3; n], h, lean)));
    let star_prism = (prop::collection::vec(0.1f64..0.6, 4..14), 0.05f64..1.5, prop::array::uniform2(-0.6f64..0.6))
        .prop_map(|(r, h, lean)| (format!("star prism {r:?} h={h} lean={lean:?}"), prism(&r, h, lean)));
    prop_oneof![convex_sphere, blob, convex_prism, star_prism]
}

/// Drops every `stride`-th triangle, opening the surface (none when `stride` is 0).
fn opened(mut mesh: TriMesh, stride: usize) -> TriMesh {
    if stride > 0 {
        let kept = mesh.triangles.iter().enumerate().filter(|(k, _)| (k + 1) % stride != 0).map(|(_, t)| *t).collect();
        mesh.triangles = kept;
    }
    mesh
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 96, ..ProptestConfig::default() })]

    #[test]
    fn every_pose_the_shapes_stage_emits_stands_in_the_simulator(
        (what, mesh) in meshes(),
        // Open surfaces go to the voxel solid; one in four cases.
        open in prop_oneof![3 => Just(0usize), 1 => 5usize..12],
        z_up in any::<bool>(),
        seed in any::<u64>(),
    ) {
        let mesh = opened(mesh, open);
        let params = ShapesParams {
            family: Family::MeshDir,
            z_up,
            points_per_object: 16,
            // Coarse, to keep the open cases quick; the objects have a unit diagonal.
            voxel_size: 0.05,
            ..ShapesParams::default()
        };
        let poses = match import_mesh(mesh.clone(), "m/x".into(), "m", "x.obj".into(), &params, seed, 0) {
            Ok(poses) => poses,
            Err(e @ MeshProblem::NoRestingPose { .. }) => {
                // Refused for want of a pose: right only if no face of its hull holds it up.
                let as_given = ShapesParams { rest_poses: 0, ..params };
                let object = import_mesh(mesh, "m/x".into(), "m", "x.obj".into(), &as_given, seed, 0).unwrap().remove(0);
                let faces = standing_faces(&object);
                prop_assert!(faces.is_empty(), "{what} (open {open}, z_up {z_up}): {e}, but it stands on the hull faces {faces:?}");
                return Ok(());
            }
            Err(e) => return Err(TestCaseError::fail(format!("{what} (open {open}, z_up {z_up}): {e}"))),
        };
        prop_assert!(!poses.is_empty());
        let dir = tempfile::tempdir().unwrap();
        let splits = vec!["train"; poses.len()];
        stage_shapes::tables::write_all(dir.path(), &poses, &splits).unwrap();
        let set = ShapeSet::read(dir.path()).unwrap();
        prop_assert_eq!(set.objects.len(), poses.len());
        let prepared = prepare(&set, 0.5, OnUnstable::Fail);
        prop_assert!(prepared.is_ok(), "{what} (open {open}, z_up {z_up}): {}", prepared.err().unwrap());
    }
}

/// A slab 5 cm thick whose top is shifted by nearly its width: its two large faces and the two
/// nearly level side faces beside them each leave the centre of mass within the simulator's margin
/// of an edge, so it stands on no face, and the stage says so rather than emitting a pose the
/// simulator would refuse.
#[test]
fn a_sheared_slab_that_stands_on_no_face_is_refused() {
    let mesh = prism(&[0.3; 9], 0.05, [-0.5202732025734672, -0.23507090033280612]);
    let params = ShapesParams { family: Family::MeshDir, points_per_object: 16, ..ShapesParams::default() };
    let refused = import_mesh(mesh.clone(), "m/x".into(), "m", "x.obj".into(), &params, 0, 0);
    assert!(matches!(refused, Err(MeshProblem::NoRestingPose { .. })), "{refused:?}");
    let as_given = ShapesParams { rest_poses: 0, ..params };
    let object = import_mesh(mesh, "m/x".into(), "m", "x.obj".into(), &as_given, 0, 0).unwrap().remove(0);
    assert_eq!(hull_face_normals(&object.mesh.vertices).len(), 11, "a prism over a 9-gon has 11 faces");
    assert!(standing_faces(&object).is_empty());
}

/// The oracle itself: a box stands on each of its six faces; a parallelepiped leaning so far that
/// its centre of mass is beyond its base stands on neither base, but on some side.
#[test]
fn the_hull_oracle_finds_every_face_a_box_stands_on() {
    let params = ShapesParams { family: Family::MeshDir, points_per_object: 16, rest_poses: 0, ..ShapesParams::default() };
    let import = |mesh| import_mesh(mesh, "m/x".into(), "m", "x.obj".into(), &params, 0, 0).unwrap().remove(0);
    let cube = import(prism(&[0.3; 4], 0.4, [0.0, 0.0]));
    assert_eq!(hull_face_normals(&cube.mesh.vertices).len(), 6);
    assert_eq!(standing_faces(&cube).len(), 6);
    let leaning = import(prism(&[0.3; 4], 0.4, [0.9, 0.0]));
    let standing = standing_faces(&leaning);
    assert!(!standing.is_empty() && standing.iter().all(|n| n[1].abs() < 1.0 - 1e-9), "{standing:?}");
}

/// A leaning prism whose every way down by gravity and by the smallest pushes ends on faces the
/// rule refuses (each leaves the centre of mass within the margin of an edge), while side faces
/// it can be turned onto stand: the stage sets it down on one of those, and the simulator
/// accepts it.
#[test]
fn a_prism_that_falls_only_onto_refused_faces_is_set_down_on_one_that_stands() {
    let mesh = prism(&[0.3; 10], 0.14315398044532507, [-0.5220632292894551, -0.38488745545992253]);
    let params = ShapesParams { family: Family::MeshDir, points_per_object: 16, ..ShapesParams::default() };
    let as_given = ShapesParams { rest_poses: 0, ..params.clone() };
    let object = import_mesh(mesh.clone(), "m/x".into(), "m", "x.obj".into(), &as_given, 0, 0).unwrap().remove(0);
    let standing = standing_faces(&object);
    assert!(!standing.is_empty() && standing.iter().all(|n| n[1].abs() < 0.1), "only side faces stand: {standing:?}");
    let poses = import_mesh(mesh, "m/x".into(), "m", "x.obj".into(), &params, 0, 0).unwrap();
    let dir = tempfile::tempdir().unwrap();
    stage_shapes::tables::write_all(dir.path(), &poses, &vec!["train"; poses.len()]).unwrap();
    let set = ShapeSet::read(dir.path()).unwrap();
    prepare(&set, 0.5, OnUnstable::Fail).unwrap();
}
