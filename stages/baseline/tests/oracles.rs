//! The baseline against the analytic oracles of planar sliding (pure slide, pure spin of a disk
//! on its rim and of a box on its corners) and its fit against trajectories of known friction.

use stage_baseline::fit::{fit, Sample};
use stage_baseline::physics::{rollout, Coefficients, FRAME_DT, G, SUBSTEPS};
use stage_baseline::Body;

const MU: f64 = 0.07;

fn coefficients(mu: f64) -> Coefficients {
    Coefficients { mu, radius_scale: 1.0, inertia_scale: 1.0 }
}

fn ring(r: f64, k: usize) -> Vec<[f64; 2]> {
    (0..k).map(|i| i as f64 / k as f64 * std::f64::consts::TAU).map(|a| [r * a.cos(), r * a.sin()]).collect()
}

fn box_corners(lx: f64, lz: f64) -> Vec<[f64; 2]> {
    vec![[lx / 2.0, lz / 2.0], [-lx / 2.0, lz / 2.0], [-lx / 2.0, -lz / 2.0], [lx / 2.0, -lz / 2.0]]
}

/// The state where the rollout has come to rest.
fn rest(body: &Body, c: &Coefficients, initial: [f64; 6]) -> [f64; 6] {
    let roll = rollout(body, c, &initial, 200);
    let last = *roll.last().unwrap();
    assert_eq!(&last[..3], &[0.0; 3], "at rest after 200 frames");
    last
}

const H: f64 = FRAME_DT / SUBSTEPS as f64;

#[test]
fn a_pure_slide_stops_at_v0_squared_over_two_mu_g() {
    let body = Body { support: box_corners(0.6, 0.6), rho2: 0.06 };
    let v0 = 2.0;
    let end = rest(&body, &coefficients(MU), [v0 * 0.6, v0 * 0.8, 0.0, 0.0, 0.0, 0.3]);
    let d = end[3].hypot(end[4]);
    let want = v0 * v0 / (2.0 * MU * G);
    // Semi-implicit Euler stops about v0·h/2 short.
    assert!((d - want).abs() < v0 * H, "slid {d} m, oracle {want} m");
    assert!((end[4] / end[3] - 0.8 / 0.6).abs() < 1e-9, "straight along the push");
    assert_eq!(end[5], 0.3, "no spin from a symmetric footprint");
}

#[test]
fn a_disk_on_its_rim_spins_down_at_two_mu_g_over_r() {
    let r = 0.2;
    let body = Body { support: ring(r, 32), rho2: r * r / 2.0 };
    let w0 = 5.0;
    let end = rest(&body, &coefficients(MU), [0.0, 0.0, w0, 0.0, 0.0, 0.0]);
    let alpha = 2.0 * MU * G / r;
    let want = w0 * w0 / (2.0 * alpha);
    assert!((end[5] - want).abs() < w0 * H, "turned {} rad, oracle {want} rad", end[5]);
    assert!(end[3].abs() < 1e-9 && end[4].abs() < 1e-9, "spinning in place does not drift");
}

#[test]
fn a_box_on_its_corners_spins_down_at_six_mu_g_over_its_diagonal() {
    let (lx, lz) = (0.6, 0.3);
    let body = Body { support: box_corners(lx, lz), rho2: (lx * lx + lz * lz) / 12.0 };
    let w0 = -4.0;
    let end = rest(&body, &coefficients(MU), [0.0, 0.0, w0, 0.0, 0.0, 0.0]);
    let alpha = 6.0 * MU * G / (lx * lx + lz * lz).sqrt();
    let want = -w0 * w0 / (2.0 * alpha);
    assert!((end[5] - want).abs() < w0.abs() * H, "turned {} rad, oracle {want} rad", end[5]);
}

#[test]
fn sliding_and_spinning_slow_each_other_down() {
    // Coupled dry friction: a spinning disk slides farther than a non-spinning one, and both
    // motions end within a frame of each other (rim contact).
    let r = 0.2;
    let body = Body { support: ring(r, 32), rho2: r * r / 2.0 };
    let c = coefficients(MU);
    let slide = rest(&body, &c, [1.5, 0.0, 0.0, 0.0, 0.0, 0.0])[3];
    let roll = rollout(&body, &c, &[1.5, 0.0, 6.0, 0.0, 0.0, 0.0], 200);
    let both = roll.last().unwrap()[3];
    assert!(both > slide * 1.05, "with spin {both} m, without {slide} m");
    let stops = |d: usize| roll.iter().position(|s| s[d] == 0.0).unwrap();
    assert!(stops(0).abs_diff(stops(2)) <= 1, "slide stops at frame {}, spin at {}", stops(0), stops(2));
}

#[test]
fn the_fit_recovers_a_known_friction_coefficient() {
    let bodies = [
        Body { support: ring(0.15, 16), rho2: 0.15 * 0.15 / 2.0 },
        Body { support: box_corners(0.5, 0.3), rho2: (0.25 + 0.09) / 12.0 },
        Body { support: ring(0.3, 16), rho2: 0.3 * 0.3 / 2.0 },
    ];
    let truth = coefficients(0.12);
    let trajectories: Vec<(usize, Vec<[f64; 6]>)> = (0..12)
        .map(|i| {
            let a = i as f64 * 0.9;
            let v = 1.0 + 0.08 * i as f64;
            let init = [v * a.cos(), v * a.sin(), (i as f64 - 6.0) * 0.7, 0.0, 0.0, 0.0];
            (i % 3, rollout(&bodies[i % 3], &truth, &init, 25))
        })
        .collect();
    let samples: Vec<Sample> = trajectories.iter().map(|(b, f)| Sample { body: &bodies[*b], frames: f }).collect();
    let (c, loss) = fit(&samples, 25, 3);
    assert!((c.mu - 0.12).abs() < 0.12 * 0.02, "fitted μ = {}", c.mu);
    assert!(loss < 1e-5, "loss {loss} m²");
}
