//! The simulator against the analytic results of planar dry friction (pure slide, pure spin,
//! coupled slide and spin) and against tipping.

use stage_simulate::footprint::FootShape;
use stage_simulate::meshes;
use stage_simulate::object::{Prepared, ScaledObject};
use stage_simulate::scene::{PhysicsConfig, Scene, DT, GRAVITY};
use stage_simulate::ShapeRecord;

const MU: f64 = 0.07;
const DENSITY: f64 = 25.0;

fn objects() -> Vec<ShapeRecord> {
    vec![
        meshes::cuboid("cuboids/000", [0.6, 0.6, 0.6]),
        meshes::cylinder("cylinders/000", 0.3, 0.6, 48),
        meshes::cup("mugs/000", 0.3, 0.7, 0.03, 0.05, 48),
        meshes::mug("mugs/001", 0.3, 0.7, 0.03, 0.05, 48),
        meshes::bin_on_foot("trashcans/000", meshes::Bin::TALL, 48),
    ]
}

const SCALES: [[f64; 3]; 3] = [[1.0, 1.0, 1.0], [1.4, 0.8, 0.6], [0.6, 1.3, 1.2]];

/// The corner and rim laws below hold for friction at the footprint's exact corners / rim points.
fn scene(obj: &ScaledObject) -> Scene {
    Scene::new(obj, DENSITY, &PhysicsConfig::exact_corners(MU))
}

/// Steps until the speed and the spin first drop below the thresholds, and the final state.
struct Stops {
    t_v: f64,
    t_w: f64,
    x: f64,
    z: f64,
    yaw_rate0: f64,
    max_tilt: f64,
}

fn run_until_rest(sc: &mut Scene, v_eps: f64, w_eps: f64) -> Stops {
    let yaw_rate0 = sc.state().angvel[1];
    let (mut t_v, mut t_w, mut max_tilt) = (f64::NAN, f64::NAN, 0.0f64);
    for _ in 0..3000 {
        sc.step();
        let s = sc.state();
        let t = sc.steps as f64 * DT;
        max_tilt = max_tilt.max(s.tilt());
        if t_v.is_nan() && s.speed() < v_eps {
            t_v = t;
        }
        if t_w.is_nan() && s.spin() < w_eps {
            t_w = t;
        }
        if !t_v.is_nan() && !t_w.is_nan() {
            return Stops { t_v, t_w, x: s.pos[0], z: s.pos[2], yaw_rate0, max_tilt };
        }
    }
    panic!("never came to rest");
}

#[test]
fn pushed_box_stops_at_the_coulomb_distance_and_time() {
    let prep = Prepared::new(meshes::cuboid("cuboids/000", [0.6, 0.6, 0.6]), 0.5).unwrap();
    for s in SCALES {
        let obj = prep.scaled(s);
        for (v0, angle) in [(1.0f64, 0.0f64), (2.0, 0.0), (1.5, 0.6), (2.0, 2.3)] {
            let mut sc = scene(&obj);
            sc.add_velocity([v0 * angle.cos(), 0.0, v0 * angle.sin()], [0.0; 3]);
            let st = run_until_rest(&mut sc, 0.01, 0.02);
            let d = st.x.hypot(st.z);
            let (d_ideal, t_ideal) = (v0 * v0 / (2.0 * MU * GRAVITY), v0 / (MU * GRAVITY));
            println!("box {s:?} v0 {v0} angle {angle}: d {d:.4} (ideal {d_ideal:.4}), t {:.3} (ideal {t_ideal:.3})", st.t_v);
            assert!((d - d_ideal).abs() <= v0 * DT, "stop distance {d} vs {d_ideal}");
            // The direction is kept (tilting under the friction torque of a box with unequal
            // pitch and roll inertia may turn it by a few milliradians).
            let sideways = (st.z * angle.cos() - st.x * angle.sin()).abs();
            assert!(sideways < 0.005 * d, "sideways {sideways}");
            // Below 0.01 m/s the box is 0.015 s from stopping.
            assert!((st.t_v - t_ideal).abs() <= 2.0 * DT, "stop time {} vs {t_ideal}", st.t_v);
        }
    }
}

/// Spins the object in place at `w0` rad/s and measures its deceleration from the time the spin
/// takes to halve; returns it with the mass and the yaw inertia the laws need.
fn spin_deceleration(sc: &mut Scene, w0: f64) -> (f64, f64, f64) {
    sc.add_velocity([0.0; 3], [0.0, w0, 0.0]);
    let (m, iyy) = sc.mass_and_inertia_yy();
    let mut t_half = f64::NAN;
    while t_half.is_nan() {
        sc.step();
        if sc.state().angvel[1] < 0.5 * w0 {
            t_half = sc.steps as f64 * DT;
        }
    }
    (0.5 * w0 / t_half, m, iyy)
}

/// Rim/corner law for a spin in place: α = μ m g r / I, r the mean distance of the friction
/// points from the centre (the corners of a rectangle, the rim of a round footprint).
fn rim_alpha(obj: &ScaledObject, mass: f64, iyy: f64) -> f64 {
    let r = match &obj.foot {
        FootShape::Rect(r) => r.half[0].hypot(r.half[1]),
        FootShape::Round { semi, .. } => {
            // Mean radius of the 8 rim points of an ellipse.
            (0..8)
                .map(|k| {
                    let t = std::f64::consts::TAU * k as f64 / 8.0;
                    (semi[0] * t.cos()).hypot(semi[1] * t.sin())
                })
                .sum::<f64>()
                / 8.0
        }
        FootShape::Polygon(_) => unreachable!("no polygon footprints here"),
    };
    MU * mass * GRAVITY * r / iyy
}

#[test]
fn spin_in_place_decelerates_at_the_rim_law_without_drifting() {
    for o in objects() {
        let prep = Prepared::new(o, 0.5).unwrap();
        for s in SCALES {
            let obj = prep.scaled(s);
            let mut sc = scene(&obj);
            let (alpha, m, iyy) = spin_deceleration(&mut sc, 8.0);
            let st = run_until_rest(&mut sc, 0.01, 0.02);
            let want = rim_alpha(&obj, m, iyy);
            let drift = st.x.hypot(st.z);
            println!("{} {s:?}: α {alpha:.3} rad/s² (rim law {want:.3}, ratio {:.3}), drift {:.2} mm", obj.id, alpha / want, drift * 1e3);
            assert!((alpha / want - 1.0).abs() < 0.10, "{} {s:?}: α {alpha} vs {want}", obj.id);
            assert!(drift < 0.01, "{} {s:?}: drifted {drift} m", obj.id);
        }
    }
}

#[test]
fn sliding_and_spinning_stop_together() {
    for o in objects() {
        let prep = Prepared::new(o, 0.5).unwrap();
        for s in SCALES {
            let obj = prep.scaled(s);
            for (v0, offset) in [(1.5, 0.5), (1.0, 0.9), (2.0, 0.2)] {
                let mut sc = scene(&obj);
                let (m, _) = sc.mass_and_inertia_yy();
                // A push along x at a point offset sideways by a fraction of the footprint.
                let half_z = obj.vertices.iter().map(|v| v[2].abs()).fold(0.0, f64::max);
                sc.apply_impulse_at([v0 * m, 0.0, 0.0], [0.0, -obj.min_y, offset * half_z]);
                let st = run_until_rest(&mut sc, 0.01, 0.02);
                let gap = (st.t_v - st.t_w).abs() / DT;
                println!(
                    "{} {s:?} v0 {v0} ω0 {:.2}: slide stops {:.3} s, spin {:.3} s ({gap:.0} steps apart)",
                    obj.id, st.yaw_rate0, st.t_v, st.t_w
                );
                assert!(gap <= 20.0, "{} {s:?}: stops {gap} steps apart", obj.id);
                // A spinning object slides farther than v0²/(2μg) (minus the Euler offset).
                let d = st.x.hypot(st.z);
                assert!(d > v0 * v0 / (2.0 * MU * GRAVITY) - v0 * DT, "{} {s:?}: slid only {d}", obj.id);
            }
        }
    }
}

#[test]
fn cup_and_bin_spinning_fast_in_place_stay_upright() {
    for o in [
        meshes::cup("mugs/000", 0.3, 0.7, 0.03, 0.05, 48),
        meshes::mug("mugs/001", 0.2, 0.5, 0.02, 0.03, 48),
        meshes::bin_on_foot("trashcans/000", meshes::Bin::TALL, 48),
    ] {
        let prep = Prepared::new(o, 0.5).unwrap();
        for s in SCALES {
            let obj = prep.scaled(s);
            let mut sc = scene(&obj);
            sc.add_velocity([0.0; 3], [0.0, 15.0, 0.0]);
            let st = run_until_rest(&mut sc, 0.01, 0.02);
            let drift = st.x.hypot(st.z);
            println!("{} {s:?}: max tilt {:.3}°, drift {:.2} mm", obj.id, st.max_tilt.to_degrees(), drift * 1e3);
            assert!(st.max_tilt.to_degrees() < 1.0, "{} {s:?} tilted {}°", obj.id, st.max_tilt.to_degrees());
            assert!(drift < 0.01, "{} {s:?}: drifted {drift} m", obj.id);
        }
    }
}

/// The default placement (`PhysicsConfig::new`, points at `DEFAULT_INSET` of the corners'
/// distance) keeps the pure slide's Coulomb distance, whose friction force does not depend on
/// where the points are, and spins a box down at the corner law with the lever shortened by the
/// inset: α = μ m g (inset · half-diagonal) / I.
#[test]
fn inset_points_keep_the_slide_and_shorten_the_spin_lever() {
    use stage_simulate::scene::DEFAULT_INSET;
    let prep = Prepared::new(meshes::cuboid("cuboids/000", [0.6, 0.6, 0.6]), 0.5).unwrap();
    for s in SCALES {
        let obj = prep.scaled(s);
        let v0 = 1.5;
        let mut sc = Scene::new(&obj, DENSITY, &PhysicsConfig::new(MU));
        sc.add_velocity([v0, 0.0, 0.0], [0.0; 3]);
        let st = run_until_rest(&mut sc, 0.01, 0.02);
        let d_ideal = v0 * v0 / (2.0 * MU * GRAVITY);
        assert!((st.x.hypot(st.z) - d_ideal).abs() <= v0 * DT, "{s:?}: stop distance {} vs {d_ideal}", st.x);

        let mut sc = Scene::new(&obj, DENSITY, &PhysicsConfig::new(MU));
        let (alpha, m, iyy) = spin_deceleration(&mut sc, 8.0);
        let want = DEFAULT_INSET * rim_alpha(&obj, m, iyy);
        println!("box {s:?}: α {alpha:.3} rad/s² (inset corner law {want:.3})");
        // The half-time is resolved to a step (about 2 % here); the exact corners' law is 10 % off.
        assert!((alpha / want - 1.0).abs() < 0.05, "{s:?}: α {alpha} vs {want}");
    }
}
