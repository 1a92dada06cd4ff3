//! Every resting pose the shapes stage emits for an imported mesh is one the simulator accepts:
//! generated meshes (convex and not, closed and open, z-up and y-up) go through the shapes
//! stage's import, its tables on disk and the simulate stage's check of every object.

use proptest::prelude::*;
use stage_shapes::params::{Family, ShapesParams};
use stage_shapes::stage::import_mesh;
use stage_shapes::TriMesh;
use stage_simulate::params::OnUnstable;
use stage_simulate::shapes::ShapeSet;
use stage_simulate::stage::prepare;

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
        let poses = import_mesh(mesh, "m/x".into(), "m", "x.obj".into(), &params, seed, 0)
            .map_err(|e| TestCaseError::fail(format!("{what} (open {open}, z_up {z_up}): {e}")))?;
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
