//! Resting poses against cases worked out by hand: boxes, an L-shaped prism, a cone on its tip.

use super::*;
use crate::generators::cuboid::cuboid;

fn centred(mut v: Vec<Vec3>, com: Vec3) -> Vec<Vec3> {
    for p in &mut v {
        *p = vec3::sub(*p, com);
    }
    v
}

fn turned(v: &[Vec3], r: &Rotation) -> Vec<Vec3> {
    v.iter().map(|p| vec3::mat_vec(r, *p)).collect()
}

/// A rotation by `angle` about the unit `axis` (Rodrigues), for building tilted test poses.
fn axis_angle(axis: Vec3, angle: f64) -> Rotation {
    let (s, c) = angle.sin_cos();
    let [x, y, z] = vec3::normalize(axis);
    [
        [c + x * x * (1.0 - c), x * y * (1.0 - c) - z * s, x * z * (1.0 - c) + y * s],
        [y * x * (1.0 - c) + z * s, c + y * y * (1.0 - c), y * z * (1.0 - c) - x * s],
        [z * x * (1.0 - c) - y * s, z * y * (1.0 - c) + x * s, c + z * z * (1.0 - c)],
    ]
}

fn assert_rotation(r: &Rotation) {
    let rrt = mat_mul(r, &[[r[0][0], r[1][0], r[2][0]], [r[0][1], r[1][1], r[2][1]], [r[0][2], r[1][2], r[2][2]]]);
    for i in 0..3 {
        for j in 0..3 {
            let want = if i == j { 1.0 } else { 0.0 };
            assert!((rrt[i][j] - want).abs() < 1e-12, "not orthonormal: {r:?}");
        }
    }
}

/// The final pose stands by the simulator's rule, and the centre of mass is lower than at the
/// start; returns the turned vertices.
fn settles(v: &[Vec3]) -> (RestPose, Vec<Vec3>) {
    let pose = rest_pose(v).unwrap();
    assert_rotation(&pose.rotation);
    let after = turned(v, &pose.rotation);
    let support = Support::of(&after).unwrap();
    assert!(support.ways_on().is_none(), "the final pose must stand");
    let height = |w: &[Vec3]| -w.iter().map(|p| p[1]).fold(f64::INFINITY, f64::min);
    assert!(height(&after) <= height(v) + 1e-12, "the centre of mass rose: {} → {}", height(v), height(&after));
    (pose, after)
}

fn box_vertices(size: Vec3) -> Vec<Vec3> {
    centred(cuboid(size).vertices, [0.0, size[1] / 2.0, 0.0])
}

#[test]
fn an_upright_box_stays_as_it_is() {
    let v = box_vertices([1.0, 0.6, 0.4]);
    let pose = rest_pose(&v).unwrap();
    assert_eq!(pose, RestPose { rotation: IDENTITY, tips: 0 });
}

#[test]
fn a_slightly_tilted_box_settles_back_onto_the_face_it_was_tilted_from() {
    let tilt = mat_mul(&axis_angle([0.0, 0.0, 1.0], 0.25), &axis_angle([1.0, 0.0, 0.0], 0.15));
    let v = turned(&box_vertices([1.0, 0.6, 0.4]), &tilt);
    let (pose, after) = settles(&v);
    assert!(pose.tips >= 1);
    // The face that was down before the tilt is down again: its outward normal (−y in the box's
    // own frame) points straight down.
    let down = vec3::mat_vec(&mat_mul(&pose.rotation, &tilt), [0.0, -1.0, 0.0]);
    assert!((down[1] + 1.0).abs() < 1e-9, "{down:?}");
    // Four corners on the plane, spanning the 1 m × 0.4 m face.
    let ground = after.iter().map(|p| p[1]).fold(f64::INFINITY, f64::min);
    assert_eq!(after.iter().filter(|p| p[1] - ground < 1e-9).count(), 4);
    assert!((polygon_area(&Support::of(&after).unwrap().outline) - 0.4).abs() < 1e-9);
}

#[test]
fn a_box_tilted_past_its_edge_falls_onto_the_next_face() {
    // A 1 m tall box on its 0.4 × 0.6 m end, leaning 60° toward −x: its centre of mass is far
    // past the lower edge, so it falls onto its −x side, the face that was already nearest down.
    let v = turned(&box_vertices([0.4, 1.0, 0.6]), &axis_angle([0.0, 0.0, 1.0], 1.05));
    let (pose, _) = settles(&v);
    let down = vec3::mat_vec(&mat_mul(&pose.rotation, &axis_angle([0.0, 0.0, 1.0], 1.05)), [-1.0, 0.0, 0.0]);
    assert!((down[1] + 1.0).abs() < 1e-9, "the box's −x face should be down: {down:?}");
}

#[test]
fn an_l_shape_on_its_short_foot_tips_once_by_45_degrees_onto_its_arm() {
    // The L's outline in (x, y): a 1 × 4 upright with a 3 × 1 arm at its top, 1 m deep in z.
    // Centre of mass: (4·(0.5, 2) + 3·(2.5, 3.5)) / 7 = (9.5/7, 18.5/7), past the foot's edge at
    // x = 1. It tips about that edge until the arm's lower corner (4, 3) lands: s = 3, h = 3.
    let outline = [[0.0, 0.0], [1.0, 0.0], [1.0, 3.0], [4.0, 3.0], [4.0, 4.0], [0.0, 4.0]];
    let v: Vec<Vec3> = outline.iter().flat_map(|p: &[f64; 2]| [[p[0], p[1], -0.5], [p[0], p[1], 0.5]]).collect();
    let v = centred(v, [9.5 / 7.0, 18.5 / 7.0, 0.0]);
    let (pose, after) = settles(&v);
    assert_eq!(pose.tips, 1);
    let h = std::f64::consts::FRAC_1_SQRT_2;
    let want = turn_toward([1.0, 0.0], h, h);
    for i in 0..3 {
        for j in 0..3 {
            assert!((pose.rotation[i][j] - want[i][j]).abs() < 1e-12, "{:?}", pose.rotation);
        }
    }
    // It rests on the foot's edge and the arm's corner edge: four vertices on the plane.
    let ground = after.iter().map(|p| p[1]).fold(f64::INFINITY, f64::min);
    assert_eq!(after.iter().filter(|p| p[1] - ground < 1e-9).count(), 4);
}

#[test]
fn a_cone_on_its_tip_falls_onto_its_side() {
    // A 32-sided cone, radius 0.3 m, height 1 m, apex down; a solid cone's centre of mass is
    // 3/4 of the way from the apex to the base.
    let n = 32;
    let mut v = vec![[0.0, 0.0, 0.0], [0.0, 1.0, 0.0]];
    for k in 0..n {
        let phi = 2.0 * std::f64::consts::PI * k as f64 / n as f64;
        v.push([0.3 * phi.cos(), 1.0, 0.3 * phi.sin()]);
    }
    let v = centred(v, [0.0, 0.75, 0.0]);
    let (pose, after) = settles(&v);
    assert!(pose.tips >= 2, "balanced on its tip, then on a line: {} tips", pose.tips);
    // The apex is on the plane: it lies on its side, not on its base.
    let ground = after.iter().map(|p| p[1]).fold(f64::INFINITY, f64::min);
    assert!(after[0][1] - ground < 1e-9, "the apex is off the plane");
    // Lying on a side facet, the centre of mass is at the cone's inscribed distance from the
    // facet's plane: below the 0.75 m it stood at, and near the smooth cone's
    // 0.75 · sin(atan(0.3)) = 0.2155 m.
    let com_height = -ground;
    assert!(com_height < 0.25 && com_height > 0.2, "{com_height}");
}

#[test]
fn a_flat_mesh_has_no_resting_pose() {
    let v = vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]];
    assert!(matches!(rest_pose(&v), Err(MeshProblem::NoRestingPose { .. })));
}

#[test]
fn turned_second_moments_are_those_of_the_turned_solid() {
    // A box's second moments are diagonal in its own axes; turned a quarter about z, x and y swap.
    let s = [[1.0, 0.0, 0.0], [0.0, 2.0, 0.0], [0.0, 0.0, 3.0]];
    let r = turn_toward([1.0, 0.0], 0.0, 1.0);
    let m = rotate_moments(&r, &s);
    let want = [[2.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 3.0]];
    for i in 0..3 {
        for j in 0..3 {
            assert!((m[i][j] - want[i][j]).abs() < 1e-15, "{m:?}");
        }
    }
}

#[test]
fn a_box_lowered_in_many_orientations_rests_on_each_of_its_six_faces_once() {
    let v = box_vertices([1.0, 0.6, 0.4]);
    let mut rng = stage_api::rng::stream(7, "rest_pose", 0);
    let mut starts = vec![IDENTITY];
    starts.extend((0..63).map(|_| random_rotation(&mut rng)));
    let poses = distinct_rest_poses(&v, &starts).unwrap();
    assert_eq!(poses.len(), 6, "{poses:?}");
    // The file's pose comes first and is kept as it is; every pose stands on a whole face.
    assert_eq!(poses[0], RestPose { rotation: IDENTITY, tips: 0 });
    // Each rests on a face: the body's downward direction is one of ±x, ±y, ±z, each once.
    let mut downs: Vec<Vec3> = poses
        .iter()
        .map(|p| {
            assert_rotation(&p.rotation);
            let d = down_in_body(&p.rotation);
            let axis = d.map(|c| c.round());
            assert!(vec3::norm(vec3::sub(d, axis)) < 1e-6, "{d:?}");
            axis
        })
        .collect();
    downs.sort_by(|a, b| a.partial_cmp(b).unwrap());
    downs.dedup();
    assert_eq!(downs.len(), 6, "{downs:?}");
    // Seeded: the same stream gives the same poses, bit for bit.
    let mut again = stage_api::rng::stream(7, "rest_pose", 0);
    let mut starts2 = vec![IDENTITY];
    starts2.extend((0..63).map(|_| random_rotation(&mut again)));
    assert_eq!(distinct_rest_poses(&v, &starts2).unwrap(), poses);
}

#[test]
fn random_rotations_are_rotations_spread_over_every_direction() {
    let mut rng = stage_api::rng::stream(1, "rest_pose", 0);
    let mut mean_up = [0.0; 3];
    for _ in 0..2000 {
        let r = random_rotation(&mut rng);
        assert_rotation(&r);
        let det = r[0][0] * (r[1][1] * r[2][2] - r[1][2] * r[2][1]) - r[0][1] * (r[1][0] * r[2][2] - r[1][2] * r[2][0])
            + r[0][2] * (r[1][0] * r[2][1] - r[1][1] * r[2][0]);
        assert!((det - 1.0).abs() < 1e-12);
        mean_up = vec3::add(mean_up, vec3::scale(vec3::mat_vec(&r, [0.0, 1.0, 0.0]), 1.0 / 2000.0));
    }
    // Uniform directions average to zero (sd of each component's mean: sqrt(1/3 / 2000) = 0.013).
    assert!(vec3::norm(mean_up) < 0.06, "{mean_up:?}");
}

/// A parallelepiped whose centre of mass is over its base, but 5 mm from an edge of it: it would
/// stay put physically, yet the simulator's rule wants 2 % of √(base area) = 2 cm, so it is
/// refused there and nudged over that edge onto its slanted side, where it stands.
#[test]
fn a_pose_within_the_rules_margin_of_an_edge_is_nudged_over_it() {
    // In (x, y): the base from (0, 0) to (1, 0), the top from (0.99, 1) to (1.99, 1); 1 m deep in z.
    // Centre of mass (0.995, 0.5): 0.005 m inside the base's edge at x = 1.
    let outline = [[0.0, 0.0], [1.0, 0.0], [1.99, 1.0], [0.99, 1.0]];
    let v: Vec<Vec3> = outline.iter().flat_map(|p: &[f64; 2]| [[p[0], p[1], -0.5], [p[0], p[1], 0.5]]).collect();
    let v = centred(v, [0.995, 0.5, 0.0]);
    assert_eq!(standing::footing(&v), Err(standing::CannotStand::NotAboveFootprint));
    let (pose, after) = settles(&v);
    assert_eq!(pose.tips, 1);
    assert!(standing::footing(&after).is_ok());
    // It lies on the side from (1, 0) to (1.99, 1), whose outward normal is (1, −0.99)/|…|.
    let n = (1.0f64 + 0.99 * 0.99).sqrt();
    let down = down_in_body(&pose.rotation);
    assert!(vec3::norm(vec3::sub(down, [1.0 / n, -0.99 / n, 0.0])) < 1e-9, "{down:?}");
    // Its centre of mass is then the distance to that side above the plane: 0.5 / |…| = 0.355 m.
    let ground = after.iter().map(|p| p[1]).fold(f64::INFINITY, f64::min);
    assert!((-ground - 0.5 / n).abs() < 1e-9, "{ground}");
    // Lowered in many orientations, every pose found stands by the rule on the vertices the stage
    // writes, and the base is never among them.
    let mut rng = stage_api::rng::stream(2, "rest_pose", 0);
    let mut starts = vec![IDENTITY];
    starts.extend((0..31).map(|_| random_rotation(&mut rng)));
    for p in distinct_rest_poses(&v, &starts).unwrap() {
        assert!(standing::footing(&posed(&v, &p.rotation)).is_ok(), "{p:?}");
        assert!(vec3::norm(vec3::sub(down_in_body(&p.rotation), [0.0, -1.0, 0.0])) > 0.1, "rests on its base: {p:?}");
    }
}
