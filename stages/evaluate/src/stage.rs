//! The `evaluate` stage: a trained model against the test split of a dataset.

use stage_api::dynamics::Dynamics;
use stage_api::rng::derive_seed;
use stage_api::schema::TEST;
use stage_api::{InputSlot, StageContext, StageError, TypedStage};

use crate::dataset;
use crate::evaluation::evaluate;
use crate::model_loader;
use crate::outputs;
use crate::params::EvaluateParams;

pub struct EvaluateStage;

const INPUTS: &[InputSlot] = &[
    InputSlot { name: "model", many: false, kinds: &["train", "baseline"], about: "the trained model, or the physics baseline" },
    InputSlot { name: "data", many: false, kinds: &["simulate", "combine"], about: "the dataset whose test split is evaluated" },
];

impl TypedStage for EvaluateStage {
    const USES_DEVICE: bool = true;
    const KIND: &'static str = "evaluate";
    const ABOUT: &'static str =
        "Single-step, multi-step, final-state and per-step errors of a model on unseen test objects, plus rollouts for figures";
    const INPUTS: &'static [InputSlot] = INPUTS;
    type Params = EvaluateParams;
    fn threads_for(&self, _params: &Self::Params, _available: usize) -> usize {
        // One thread each, two evaluations side by side: rollouts of LSTM-3 ran at 622–624
        // trajectories/s on one thread and 892–903 on two (`pipeline bench train`, P = 256).
        1
    }
    fn produce(&self, ctx: &StageContext, params: &EvaluateParams) -> Result<(), StageError> {
        let model = model_loader::load(
            ctx.input("model")?,
            &ctx.device,
            &model_loader::Overrides { integrate_pose: params.integrate_pose, rest_rule: params.rest_rule },
        )?;
        run_with(ctx, model.as_ref())
    }
}

/// The stage's work once the model is loaded.
pub(crate) fn run_with(ctx: &StageContext, model: &dyn Dynamics) -> Result<(), StageError> {
    let p: EvaluateParams = ctx.typed_params()?;
    let data_dir = ctx.input("data")?;
    let mut data = dataset::load(data_dir, &[TEST])?;
    if data.trajectories.is_empty() {
        return Err(StageError::Input { slot: "data".into(), reason: format!("{}: no test trajectories", data_dir.display()) });
    }
    if p.max_trajectories > 0 {
        data.trajectories.truncate(p.max_trajectories);
    }
    ctx.log(format!("evaluating {:?} model on {} test trajectories", model.kind(), data.trajectories.len()));
    ctx.progress.set_length(data.trajectories.len() as u64);
    let ev = evaluate(model, &data, &p, derive_seed(ctx.seed, "samples"), &|n| ctx.progress.inc(n as u64))
        .map_err(|e| StageError::failed(e.to_string()))?;
    for h in outputs::horizon_means(&ev.horizons) {
        ctx.log(format!(
            "horizon {}: single {:.4} cm {:.4} deg, multi {:.3} cm {:.3} deg ({} of {} padded)",
            h.horizon,
            h.errors.single_pos_cm,
            h.errors.single_rot_deg,
            h.errors.multi_pos_cm,
            h.errors.multi_rot_deg,
            h.padded,
            h.trajectories
        ));
    }
    outputs::write(&ctx.out_dir, &ev)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dataset::{fixture, Trajectory};
    use crate::double::OffsetModel;
    use crate::testdata::sliding;
    use stage_api::dynamics::DynamicsKind;
    use stage_api::Table;

    #[test]
    fn evaluates_only_test_trajectories_and_writes_every_output() {
        let dir = tempfile::tempdir().unwrap();
        let (data_dir, out) = (dir.path().join("data"), dir.path().join("out"));
        std::fs::create_dir_all(&data_dir).unwrap();
        std::fs::create_dir_all(&out).unwrap();
        let trajs =
            vec![sliding(3, 12, 1.0), Trajectory { split: "train".into(), ..sliding(1, 12, 1.3) }, sliding(2, 20, 1.6), sliding(7, 8, 1.9)];
        fixture::write(&data_dir, &trajs);
        let model = OffsetModel::new(DynamicsKind::Mlp, trajs.iter().map(|t| t.states.clone()).collect(), [0.05, 0.0, 0.0]);
        let params = serde_json::json!({"horizons": [4, 15], "per_step_horizon": 6, "max_trajectories": 2, "qualitative": 1, "samples": 1, "batch": 8});
        let params = stage_api::Stage::params(&EvaluateStage, params.as_object().unwrap()).unwrap();
        let mut ctx = StageContext::for_test("evaluate/t", params, out.clone());
        ctx.inputs.insert("data".into(), vec![data_dir]);
        run_with(&ctx, &model).unwrap();

        let per = Table::read_parquet(&out.join(outputs::PER_TRAJECTORY)).unwrap();
        assert_eq!(per.get_i64("sim_id").unwrap(), &[2, 2, 3, 3]);
        assert_eq!(per.get_i64("horizon").unwrap(), &[4, 15, 4, 15]);
        assert!(per.get_f64("multi_pos_cm").unwrap().iter().all(|v| (v - 5.0).abs() < 1e-9));
        let steps = Table::read_parquet(&out.join(outputs::PER_STEP)).unwrap();
        assert_eq!(steps.rows(), 2 * 7);
        let fin = Table::read_parquet(&out.join(outputs::FINAL_STATE)).unwrap();
        assert_eq!(fin.get_i64("steps").unwrap(), &[19, 19]);
        let roll = Table::read_parquet(&out.join(outputs::ROLLOUTS)).unwrap();
        // truth, mean and one sample of sim 2, each over max(15, 19) + 1 frames.
        assert_eq!(roll.rows(), 3 * 20);
        assert!(roll.get_i64("sim_id").unwrap().iter().all(|&s| s == 2));
        assert_eq!(roll.get_f64("scale_z").unwrap()[0], 0.8);
        let summary: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(out.join(outputs::SUMMARY)).unwrap()).unwrap();
        assert_eq!(summary["model_kind"], "mlp");
        assert_eq!(summary["test_trajectories"], 2);
        assert_eq!(summary["horizons"][1]["padded"], 1);
        assert_eq!(summary["per_step"].as_array().unwrap().len(), 7);
    }
}
