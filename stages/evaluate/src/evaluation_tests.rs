//! Tests of the evaluation with the offset stand-in model, whose errors are known by hand.

use super::*;
use crate::double::OffsetModel;
use crate::testdata::{dataset, sliding};

const DEG_01: f64 = 5.729_577_951_308_232; // 0.1 rad in degrees

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() < 1e-9 * b.abs().max(1.0)
}

fn params() -> EvaluateParams {
    EvaluateParams {
        horizons: vec![5, 15],
        per_step_horizon: 20,
        final_state: true,
        final_max_steps: 60,
        max_trajectories: 0,
        qualitative: 1,
        samples: 2,
        batch: 1,
        integrate_pose: None,
        rest_rule: None,
        stop_step: 20,
        rest_by: 12,
    }
}

#[test]
fn a_known_offset_gives_known_errors_at_every_horizon_and_step() {
    let data = dataset(vec![sliding(1, 10, 1.0), sliding(2, 30, 1.5)]);
    let model = OffsetModel::new(DynamicsKind::Recurrent, data.trajectories.iter().map(|t| t.states.clone()).collect(), [0.03, 0.04, 0.1]);
    let done = std::cell::Cell::new(0);
    let ev = evaluate(&model, &data, &params(), 3, &|n| done.set(done.get() + n)).unwrap();
    assert_eq!(done.get(), 2);
    assert_eq!(model.largest_batch.get(), 1);
    assert_eq!(ev.horizons.len(), 4);
    for r in &ev.horizons {
        let h = r.horizon as f64;
        assert!(close(r.errors.single_pos_cm, 5.0), "{r:?}");
        assert!(close(r.errors.single_coord_pos_cm, 3.5), "{r:?}");
        assert!(close(r.errors.single_rot_deg, DEG_01), "{r:?}");
        assert!(close(r.errors.multi_pos_cm, 5.0), "{r:?}");
        assert!(close(r.errors.multi_rot_deg, DEG_01), "{r:?}");
        assert!(close(r.errors.multi_avg_pos_cm, 5.0 * h / (h + 1.0)), "{r:?}");
        assert!(close(r.errors.multi_avg_rot_deg, DEG_01 * h / (h + 1.0)), "{r:?}");
    }
    assert_eq!((ev.horizons[0].sim_id, ev.horizons[0].horizon, ev.horizons[3].sim_id, ev.horizons[3].horizon), (1, 5, 2, 15));
    assert_eq!(ev.steps.len(), 2 * 21);
    assert_eq!(ev.steps[0].pos_cm, 0.0);
    assert!(ev.steps[1..21].iter().all(|s| close(s.pos_cm, 5.0) && close(s.rot_deg, DEG_01)));
    // The final rollout runs for the longest trajectory's 29 transitions.
    assert_eq!(ev.finals.len(), 2);
    assert!(ev.finals.iter().all(|f| f.steps == 29 && close(f.final_pos_cm, 5.0) && close(f.final_rot_deg, DEG_01)));
    // Only the 10-frame simulation is at rest by frame 12; the exact velocities are then zero.
    assert_eq!(ev.stops.len(), 1);
    assert_eq!((ev.stops[0].sim_id, ev.stops[0].step, ev.stops[0].frames), (1, 20, 10));
    assert_eq!((ev.stops[0].speed_cm_s, ev.stops[0].omega_rad_s), (0.0, 0.0));
}

#[test]
fn the_final_state_is_compared_with_the_rest_state_not_the_frame_at_the_cap() {
    let data = dataset(vec![sliding(1, 30, 1.0)]);
    let model = OffsetModel::new(DynamicsKind::Recurrent, vec![data.trajectories[0].states.clone()], [0.0, 0.0, 0.0]);
    let p = EvaluateParams { final_max_steps: 10, ..params() };
    let ev = evaluate(&model, &data, &p, 3, &|_| ()).unwrap();
    // Stopped by the cap at frame 10, the exact model is still short of where the object rests.
    let (x10, xrest) = (data.trajectories[0].states[10][3], data.trajectories[0].states[29][3]);
    assert_eq!(ev.finals[0].steps, 10);
    assert!(close(ev.finals[0].final_pos_cm, (xrest - x10) * 100.0), "{:?}", ev.finals[0]);
}

#[test]
fn qualitative_rollouts_hold_truth_mean_and_samples_covering_the_whole_trajectory() {
    let data = dataset(vec![sliding(1, 30, 1.0), sliding(2, 10, 1.5)]);
    let model = OffsetModel::new(DynamicsKind::Recurrent, data.trajectories.iter().map(|t| t.states.clone()).collect(), [0.03, 0.0, 0.0]);
    let ev = evaluate(&model, &data, &EvaluateParams { qualitative: 1, ..params() }, 3, &|_| ()).unwrap();
    let sources: Vec<(i64, &str, usize)> = ev.rollouts.iter().map(|r| (r.sim_id, r.source.label(), r.sample)).collect();
    assert_eq!(sources, vec![(1, "truth", 0), (1, "mean", 0), (1, "sample", 0), (1, "sample", 1)]);
    assert!(ev.rollouts.iter().all(|r| r.states.len() == 30));
    // Sample 1 lies 2 cm beyond the mean.
    let (mean, s1) = (&ev.rollouts[1].states, &ev.rollouts[3].states);
    assert!(close(s1[29][3] - mean[29][3], 0.02));
    assert_eq!(ev.rollouts[0].states, data.trajectories[0].states);
}

#[test]
fn the_direct_baseline_gets_only_the_final_state() {
    let data = dataset(vec![sliding(1, 10, 1.0), sliding(2, 12, 1.5)]);
    let model = OffsetModel::new(DynamicsKind::NoRnn, data.trajectories.iter().map(|t| t.states.clone()).collect(), [0.0, 0.06, -0.1]);
    let ev = evaluate(&model, &data, &params(), 3, &|_| ()).unwrap();
    assert!(ev.horizons.is_empty() && ev.steps.is_empty());
    assert_eq!(ev.finals.len(), 2);
    assert!(ev.finals.iter().all(|f| f.steps == 0 && close(f.final_pos_cm, 6.0) && close(f.final_rot_deg, DEG_01)));
    let labels: Vec<&str> = ev.rollouts.iter().map(|r| r.source.label()).collect();
    assert_eq!(labels, vec!["truth", "final"]);
    assert_eq!(ev.rollouts[1].first_frame, 9);
}

#[test]
fn one_step_is_measured_from_the_fresh_and_the_carried_state_at_each_first_frame() {
    let data = dataset(vec![sliding(1, 10, 1.0), sliding(2, 4, 1.5)]);
    let model = OffsetModel::new(DynamicsKind::Recurrent, data.trajectories.iter().map(|t| t.states.clone()).collect(), [0.03, 0.04, 0.0]);
    let ev = evaluate(&model, &data, &params(), 3, &|_| ()).unwrap();
    // The 4-frame simulation moves on from frames 0, 1 and 2 only; the 10-frame one from all four.
    let frames: Vec<(i64, usize)> = ev.first_steps.iter().map(|r| (r.sim_id, r.frame)).collect();
    assert_eq!(frames, vec![(1, 0), (1, 1), (1, 2), (1, 4), (2, 0), (2, 1), (2, 2)]);
    // The stand-in has no state: both predictions are the next true state shifted by 5 cm.
    assert!(ev.first_steps.iter().all(|r| close(r.fresh_pos_cm, 5.0) && close(r.carried_pos_cm, 5.0)), "{:?}", ev.first_steps);
    let means = crate::first_step::means(&ev.first_steps);
    assert_eq!(means.iter().map(|m| (m.frame, m.trajectories)).collect::<Vec<_>>(), vec![(0, 2), (1, 2), (2, 2), (4, 1)]);
    assert!(means.iter().all(|m| close(m.fresh_motion_ratio, m.carried_motion_ratio)));
}
