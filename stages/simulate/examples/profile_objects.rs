//! `profile_objects SHAPES_DIR`: where the time of a simulation goes, per object (building the
//! world, drawing the push, stepping), and how many contact pairs the narrow phase tracks.

use rand::SeedableRng;
use stage_simulate::impulse::draw_push;
use stage_simulate::params::OnUnstable;
use stage_simulate::scene::{PhysicsConfig, Scene};
use stage_simulate::stage::prepare;
use stage_simulate::ShapeSet;

fn main() {
    let dir = std::path::PathBuf::from(std::env::args().nth(1).expect("usage: profile_objects SHAPES_DIR"));
    let objects = prepare(&ShapeSet::read(&dir).unwrap(), 0.5, OnUnstable::Fail).unwrap().objects;
    let cfg = PhysicsConfig::new(0.07);
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
    for p in objects.iter().take(6) {
        let obj = p.scaled([1.2, 0.9, 0.8]);
        let kind = std::env::var("KIND").unwrap_or_default();
        let cfg = if kind == "rapier" {
            PhysicsConfig {
                friction: 0.07,
                kind: stage_simulate::scene::FrictionKind::Rapier(rapier3d::prelude::FrictionModel::Coulomb),
                ..cfg
            }
        } else {
            cfg
        };
        let (mut t_new, mut t_push, mut t_step, mut steps, mut pairs, mut sweeps) = (0.0, 0.0, 0.0, 0u64, 0usize, 0u64);
        for _ in 0..20 {
            let t0 = std::time::Instant::now();
            let push = draw_push(&obj, &mut rng, [1.0, 2.0], 0.2).unwrap();
            t_push += t0.elapsed().as_secs_f64();
            let t0 = std::time::Instant::now();
            let mut sc = Scene::new(&obj, 25.0, &cfg);
            t_new += t0.elapsed().as_secs_f64();
            let (m, _) = sc.mass_and_inertia_yy();
            sc.apply_impulse_at(push.impulse(m), [push.point[0], -obj.min_y, push.point[2]]);
            let t0 = std::time::Instant::now();
            for _ in 0..150 {
                sc.step();
            }
            t_step += t0.elapsed().as_secs_f64();
            steps += 150;
            sweeps += sc.friction_sweeps();
            pairs = pairs.max(sc.world.narrow_phase.contact_pairs().count());
        }
        println!(
            "{} ({} triangles, foot {:?}, prism {}): push {:.0} us, world {:.0} us, step {:.2} us, pairs {pairs}, sweeps/step {:.2}",
            p.obj.id,
            p.obj.triangles.len(),
            std::mem::discriminant(&obj.foot),
            obj.prism,
            t_push * 1e6 / 20.0,
            t_new * 1e6 / 20.0,
            t_step * 1e6 / steps as f64,
            sweeps as f64 / steps as f64
        );
    }
}
