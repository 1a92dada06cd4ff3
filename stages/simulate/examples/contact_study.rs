//! Measures contact representations and friction models against the analytic oracles: pure
//! slide, pure spin (with drift), and coupled slide + spin (stop times).

use rapier3d::prelude::FrictionModel;
use stage_simulate::meshes;
use stage_simulate::object::Prepared;
use stage_simulate::scene::{FrictionKind, PhysicsConfig, Scene, DT, GRAVITY};

const MU: f64 = 0.07;

fn main() {
    let objs = vec![
        (meshes::cuboid("box", [0.6, 0.6, 0.6]), [1.0, 1.0, 1.0]),
        (meshes::cuboid("box", [0.6, 0.6, 0.6]), [1.4, 0.8, 0.6]),
        (meshes::cylinder("cyl", 0.3, 0.6, 48), [1.0, 1.0, 1.0]),
        (meshes::cylinder("cyl", 0.3, 0.6, 48), [1.4, 1.0, 0.7]),
        (meshes::cup("cup", 0.3, 0.7, 0.03, 0.05, 48), [1.0, 1.0, 1.0]),
        (meshes::cup("cup", 0.3, 0.7, 0.03, 0.05, 48), [0.6, 1.2, 1.3]),
        (meshes::mug("mug", 0.3, 0.7, 0.03, 0.05, 48), [1.0, 1.0, 1.0]),
        (meshes::bin_on_foot("bin", meshes::Bin::TALL, 48), [1.0, 1.0, 1.0]),
        (meshes::bin_on_foot("bin", meshes::Bin::TALL, 48), [1.3, 0.9, 0.8]),
    ];
    for kind in [FrictionKind::Points, FrictionKind::Rapier(FrictionModel::Coulomb), FrictionKind::Rapier(FrictionModel::Simplified)] {
        {
            println!("== {kind:?}");
            let cfg = PhysicsConfig { kind, ..PhysicsConfig::exact_corners(MU) };
            for (o, s) in &objs {
                let prep = Prepared::new(o.clone(), 0.5).unwrap();
                let obj = prep.scaled(*s);
                // Pure slide at 2 m/s through the centre of mass.
                let v0 = 2.0;
                let mut sc = Scene::new(&obj, 25.0, &cfg);
                sc.add_velocity([v0, 0.0, 0.0], [0.0; 3]);
                let (mut t_stop, mut d) = (0.0, 0.0);
                for k in 1..2000 {
                    sc.step();
                    let st = sc.state();
                    if st.speed() < 1e-3 {
                        t_stop = k as f64 * DT;
                        d = st.pos[0];
                        break;
                    }
                }
                let d_ideal = v0 * v0 / (2.0 * MU * GRAVITY);
                let t_ideal = v0 / (MU * GRAVITY);

                // Pure spin at 6 rad/s.
                let w0 = 6.0;
                let mut sc = Scene::new(&obj, 25.0, &cfg);
                sc.add_velocity([0.0; 3], [0.0, w0, 0.0]);
                let (m, iyy) = sc.mass_and_inertia_yy();
                let mut t_half = 0.0;
                let mut t_end = 0.0;
                let mut drift = 0.0;
                let mut max_tilt: f64 = 0.0;
                for k in 1..3000 {
                    sc.step();
                    let st = sc.state();
                    max_tilt = max_tilt.max(st.tilt());
                    if t_half == 0.0 && st.angvel[1] < 0.5 * w0 {
                        t_half = k as f64 * DT;
                    }
                    if st.spin() < 1e-3 && st.speed() < 1e-3 {
                        t_end = k as f64 * DT;
                        drift = st.pos[0].hypot(st.pos[2]);
                        break;
                    }
                }
                let alpha = 0.5 * w0 / t_half;
                let r_rim = rim_radius(&obj.foot);
                let alpha_rim = MU * m * GRAVITY * r_rim / iyy;

                // Coupled: push off-centre.
                let mut sc = Scene::new(&obj, 25.0, &cfg);
                let r = 0.5 * (obj.max_y - obj.min_y).min(0.3);
                sc.apply_impulse_at([1.5 * m, 0.0, 0.0], [0.0, -obj.min_y, r]);
                let s0 = sc.state();
                let (mut tv, mut tw) = (f64::NAN, f64::NAN);
                let mut dist = 0.0;
                for k in 1..3000 {
                    sc.step();
                    let st = sc.state();
                    if tv.is_nan() && st.speed() < 0.01 {
                        tv = k as f64 * DT;
                    }
                    if tw.is_nan() && st.spin() < 0.02 {
                        tw = k as f64 * DT;
                    }
                    if !tv.is_nan() && !tw.is_nan() {
                        dist = st.pos[0].hypot(st.pos[2]);
                        break;
                    }
                }
                println!(
                    "{:>4} s={:?} slide d {:.3}/{:.3} ({:+.1}%) t {:.2}/{:.2} | spin α/rim {:.3} drift {:.4} tilt {:.2}° t {:.2} | coupled ω0 {:.2} stop v {:.2} ω {:.2} (Δ {:.0} steps) dist {:.3}",
                    obj.id, s, d, d_ideal, 100.0 * (d / d_ideal - 1.0), t_stop, t_ideal, alpha / alpha_rim, drift,
                    max_tilt.to_degrees(), t_end, s0.angvel[1], tv, tw, (tv - tw) / DT, dist
                );
            }
        }
    }
}

fn rim_radius(f: &stage_simulate::footprint::FootShape) -> f64 {
    use stage_simulate::footprint::FootShape;
    match f {
        FootShape::Rect(r) => r.half[0].hypot(r.half[1]),
        FootShape::Round { semi, .. } => 0.5 * (semi[0] + semi[1]),
        FootShape::Polygon(p) => p.iter().map(|q| q[0].hypot(q[1])).sum::<f64>() / p.len() as f64,
    }
}
