//! Property tests: sampled points lie on the surface, and mass properties do not depend on
//! triangle order, index rotation within triangles, or a rigid motion of the input.

use proptest::prelude::*;
use rand::SeedableRng;

use crate::generators::mug::MugRanges;
use crate::generators::trashcan::TrashcanRanges;
use crate::generators::{cuboid::cuboid, cylinder::cylinder, mug::mug, trashcan::trashcan};
use crate::mass::solid_of;
use crate::mesh::TriMesh;
use crate::sample::{distance_to_mesh, sample_surface};

/// One of the procedural shapes, chosen and sized by the test case.
fn shape(kind: u8, a: f64, b: f64, seed: u64) -> TriMesh {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    match kind % 4 {
        0 => cuboid([a, b, 0.5 * (a + b)]),
        1 => cylinder(a, b, 32),
        2 => loop {
            if let Some(s) = MugRanges::default().draw(&mut rng) {
                break mug(&s, 32);
            }
        },
        _ => loop {
            if let Some(s) = TrashcanRanges::default().draw(&mut rng) {
                break trashcan(&s, 32);
            }
        },
    }
}

/// A rotation matrix from a (not necessarily unit) quaternion.
fn rotation(q: [f64; 4]) -> [[f64; 3]; 3] {
    let n = (q.iter().map(|x| x * x).sum::<f64>()).sqrt();
    let [w, x, y, z] = q.map(|c| c / n);
    [
        [1.0 - 2.0 * (y * y + z * z), 2.0 * (x * y - w * z), 2.0 * (x * z + w * y)],
        [2.0 * (x * y + w * z), 1.0 - 2.0 * (x * x + z * z), 2.0 * (y * z - w * x)],
        [2.0 * (x * z - w * y), 2.0 * (y * z + w * x), 1.0 - 2.0 * (x * x + y * y)],
    ]
}

fn close(a: f64, b: f64, scale: f64) -> bool {
    (a - b).abs() <= 1e-9 * scale
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 32, .. ProptestConfig::default() })]

    #[test]
    fn sampled_points_lie_on_the_surface(kind in 0u8..4, a in 0.05f64..0.5, b in 0.05f64..0.5, seed in 0u64..1000) {
        let m = shape(kind, a, b, seed);
        let size = m.aabb().diagonal();
        let pts = sample_surface(&m, 48, &mut rand_chacha::ChaCha8Rng::seed_from_u64(seed));
        for p in pts {
            let d = distance_to_mesh(&m, p);
            prop_assert!(d < 1e-5 * size, "point {:?} is {} m from the surface of a {} m shape", p, d, size);
        }
    }

    #[test]
    fn mass_properties_ignore_triangle_order(kind in 0u8..4, a in 0.05f64..0.5, b in 0.05f64..0.5, seed in 0u64..1000) {
        let m = shape(kind, a, b, seed);
        let s = solid_of(&m);
        let mut shuffled = m.clone();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed ^ 0x5eed);
        rand::seq::SliceRandom::shuffle(shuffled.triangles.as_mut_slice(), &mut rng);
        for (i, t) in shuffled.triangles.iter_mut().enumerate() {
            t.rotate_left(i % 3);
        }
        let t = solid_of(&shuffled);
        let size = m.aabb().diagonal();
        prop_assert!(close(s.volume, t.volume, size.powi(3)));
        for i in 0..3 {
            prop_assert!(close(s.centre_of_mass[i], t.centre_of_mass[i], size));
            for j in 0..3 {
                prop_assert!(close(s.second_moments[i][j], t.second_moments[i][j], size.powi(5)));
            }
        }
    }

    #[test]
    fn mass_properties_follow_a_rigid_motion(
        kind in 0u8..4, a in 0.05f64..0.5, b in 0.05f64..0.5, seed in 0u64..1000,
        q in prop::array::uniform4(-1.0f64..1.0), t in prop::array::uniform3(-3.0f64..3.0),
    ) {
        prop_assume!(q.iter().map(|x| x * x).sum::<f64>() > 0.01);
        let m = shape(kind, a, b, seed);
        let r = rotation(q);
        let mut moved = m.clone();
        moved.transform(&r, t);
        let (s, u) = (solid_of(&m), solid_of(&moved));
        let size = m.aabb().diagonal();
        prop_assert!(close(s.volume, u.volume, size.powi(3)));
        // c' = R c + t and S' = R S Rᵀ.
        let c = crate::vec3::add(crate::vec3::mat_vec(&r, s.centre_of_mass), t);
        for i in 0..3 {
            prop_assert!(close(c[i], u.centre_of_mass[i], size + 3.0));
            for j in 0..3 {
                let mut want = 0.0;
                for k in 0..3 {
                    for l in 0..3 {
                        want += r[i][k] * s.second_moments[k][l] * r[j][l];
                    }
                }
                prop_assert!(close(want, u.second_moments[i][j], size.powi(5)), "S[{}][{}]: {} vs {}", i, j, want, u.second_moments[i][j]);
            }
        }
    }
}
