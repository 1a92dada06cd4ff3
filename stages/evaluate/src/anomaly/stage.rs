//! The `anomaly` stage: likelihoods of real and perturbed trajectories under a trained model, a
//! threshold chosen on the validation split, and its confusion matrix and ROC on the test split.

use serde::Serialize;
use stage_api::dynamics::Dynamics;
use stage_api::schema::{TEST, VAL};
use stage_api::{InputSlot, StageContext, StageError, Table, TypedStage};

use super::classify::{best_threshold, Confusion, ConfusionPct};
use super::params::AnomalyParams;
use super::roc::{auc, roc, RocPoint};
use crate::dataset::{self, Trajectory, TrajectorySet};
use crate::model_loader;
use crate::state::{padded, State};

pub const LIKELIHOODS: &str = "likelihoods.parquet";
pub const ROC: &str = "roc.parquet";
pub use stage_api::schema::evaluation::ANOMALY;

pub struct AnomalyStage;

const INPUTS: &[InputSlot] = &[
    InputSlot { name: "model", many: false, kinds: &["train", "baseline"], about: "the trained model, or the physics baseline" },
    InputSlot {
        name: "data",
        many: false,
        kinds: &["simulate"],
        about: "a perturbed dataset: perturbed_frame >= 0 marks a fake trajectory, -1 its real twin",
    },
];

impl TypedStage for AnomalyStage {
    const USES_DEVICE: bool = true;
    const KIND: &'static str = "anomaly";
    const ABOUT: &'static str =
        "Classifies real and perturbed trajectories by model likelihood: threshold on validation, confusion and ROC on test";
    const INPUTS: &'static [InputSlot] = INPUTS;
    type Params = AnomalyParams;
    fn threads_for(&self, _params: &Self::Params, available: usize) -> usize {
        available.max(1)
    }
    fn produce(&self, ctx: &StageContext, _params: &AnomalyParams) -> Result<(), StageError> {
        let model = model_loader::load(ctx.input("model")?, &ctx.device, &model_loader::Overrides::default())?;
        run_with(ctx, model.as_ref())
    }
}

/// A scored trajectory.
struct Scored<'a> {
    traj: &'a Trajectory,
    fake: bool,
    log_likelihood: f64,
}

/// The real and fake trajectories of a split, at most `max` of each, lowest sim_ids first.
fn pick<'a>(data: &'a TrajectorySet, split: &str, max: usize) -> (Vec<&'a Trajectory>, Vec<&'a Trajectory>) {
    let of = |fake: bool| -> Vec<&Trajectory> {
        data.trajectories.iter().filter(|t| t.split == split && (t.perturbed_frame >= 0) == fake).take(max).collect()
    };
    (of(false), of(true))
}

fn score<'a>(
    model: &dyn Dynamics,
    data: &TrajectorySet,
    trajs: &[&'a Trajectory],
    p: &AnomalyParams,
    progress: &dyn Fn(usize),
) -> Result<Vec<Scored<'a>>, StageError> {
    let mut out = Vec::with_capacity(trajs.len());
    for chunk in trajs.chunks(p.batch) {
        let clouds: Vec<_> = chunk.iter().map(|t| model.prepare_cloud(&data.clouds[&t.object_id], t.scale)).collect();
        let windows: Vec<Vec<State>> = chunk.iter().map(|t| padded(&t.states, p.window)).collect();
        let tf = model.teacher_forced(&clouds, &windows).map_err(|e| StageError::failed(e.to_string()))?;
        if tf.log_likelihood.len() != chunk.len() {
            return Err(StageError::failed(format!(
                "model returned {} likelihoods for {} trajectories",
                tf.log_likelihood.len(),
                chunk.len()
            )));
        }
        for (&t, ll) in chunk.iter().zip(tf.log_likelihood) {
            if !ll.is_finite() {
                return Err(StageError::Numerical(format!("log-likelihood of simulation {} is {ll}", t.sim_id)));
            }
            out.push(Scored { traj: t, fake: t.perturbed_frame >= 0, log_likelihood: ll });
        }
        progress(chunk.len());
    }
    Ok(out)
}

fn split_scores(s: &[Scored]) -> (Vec<f64>, Vec<f64>) {
    let of = |fake: bool| s.iter().filter(|x| x.fake == fake).map(|x| x.log_likelihood).collect();
    (of(false), of(true))
}

#[derive(Debug, Serialize)]
struct Counts {
    real: usize,
    fake: usize,
    /// Fakes whose perturbation happened inside the scored window (the others look real).
    fake_perturbed_in_window: usize,
}

#[derive(Debug, Serialize)]
struct Report {
    window_frames: usize,
    /// Classified real when the log-likelihood is at least this.
    threshold: f64,
    threshold_rule: &'static str,
    val_balanced_accuracy: f64,
    test_balanced_accuracy: f64,
    confusion_pct: ConfusionPct,
    confusion: Confusion,
    auc: f64,
    mean_log_likelihood_real: f64,
    mean_log_likelihood_fake: f64,
    /// The validation split's own confusion at the threshold: whether the threshold that is
    /// best there sits where it classifies the test split alike.
    val_confusion_pct: ConfusionPct,
    /// The log-likelihood's quantiles (see `QUANTILES`) of each class in each split, side by side.
    log_likelihood_quantiles: LikelihoodQuantiles,
    val: Counts,
    test: Counts,
}

/// The quantiles reported of each class's log-likelihoods.
const QUANTILES: [f64; 5] = [0.1, 0.25, 0.5, 0.75, 0.9];

#[derive(Debug, Serialize)]
struct LikelihoodQuantiles {
    quantiles: [f64; 5],
    val_real: [f64; 5],
    val_fake: [f64; 5],
    test_real: [f64; 5],
    test_fake: [f64; 5],
}

/// `QUANTILES` of `v` (linear between order statistics, as numpy's default).
fn quantiles(v: &[f64]) -> [f64; 5] {
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    QUANTILES.map(|q| {
        if s.is_empty() {
            return f64::NAN;
        }
        let at = q * (s.len() - 1) as f64;
        let (lo, hi) = (at.floor() as usize, at.ceil() as usize);
        s[lo] + (s[hi] - s[lo]) * (at - lo as f64)
    })
}

fn counts(s: &[Scored], window: usize) -> Counts {
    Counts {
        real: s.iter().filter(|x| !x.fake).count(),
        fake: s.iter().filter(|x| x.fake).count(),
        // A kick after frame k first shows in frame k + 1.
        fake_perturbed_in_window: s.iter().filter(|x| x.fake && ((x.traj.perturbed_frame + 1) as usize) < window).count(),
    }
}

fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len() as f64
}

/// The stage's work once the model is loaded.
pub(crate) fn run_with(ctx: &StageContext, model: &dyn Dynamics) -> Result<(), StageError> {
    let p: AnomalyParams = ctx.typed_params()?;
    let dir = ctx.input("data")?;
    let data = dataset::load(dir, &[VAL, TEST])?;
    let (val_real, val_fake) = pick(&data, VAL, p.max_per_class);
    let (test_real, test_fake) = pick(&data, TEST, p.max_per_class);
    for (split, real, fake) in [(VAL, &val_real, &val_fake), (TEST, &test_real, &test_fake)] {
        if real.is_empty() || fake.is_empty() {
            return Err(StageError::Input {
                slot: "data".into(),
                reason: format!(
                    "{}: the {split} split has {} real and {} fake trajectories; both are needed",
                    dir.display(),
                    real.len(),
                    fake.len()
                ),
            });
        }
    }
    ctx.log(format!(
        "scoring {} + {} validation and {} + {} test trajectories (real + fake)",
        val_real.len(),
        val_fake.len(),
        test_real.len(),
        test_fake.len()
    ));
    ctx.progress.set_length((val_real.len() + val_fake.len() + test_real.len() + test_fake.len()) as u64);
    let tick = |n: usize| ctx.progress.inc(n as u64);
    let val: Vec<&Trajectory> = val_real.iter().chain(&val_fake).copied().collect();
    let test: Vec<&Trajectory> = test_real.iter().chain(&test_fake).copied().collect();
    let val = score(model, &data, &val, &p, &tick)?;
    let test = score(model, &data, &test, &p, &tick)?;

    let (vr, vf) = split_scores(&val);
    let (threshold, val_balanced_accuracy) = best_threshold(&vr, &vf);
    let (tr, tf) = split_scores(&test);
    let confusion = Confusion::of(&tr, &tf, threshold);
    let curve = roc(&tr, &tf);
    let report = Report {
        window_frames: p.window,
        threshold,
        threshold_rule: "maximises balanced accuracy on the validation split; real if log-likelihood >= threshold",
        val_balanced_accuracy,
        test_balanced_accuracy: confusion.balanced_accuracy(),
        confusion_pct: confusion.pct(),
        confusion,
        auc: auc(&curve),
        mean_log_likelihood_real: mean(&tr),
        mean_log_likelihood_fake: mean(&tf),
        val_confusion_pct: Confusion::of(&vr, &vf, threshold).pct(),
        log_likelihood_quantiles: LikelihoodQuantiles {
            quantiles: QUANTILES,
            val_real: quantiles(&vr),
            val_fake: quantiles(&vf),
            test_real: quantiles(&tr),
            test_fake: quantiles(&tf),
        },
        val: counts(&val, p.window),
        test: counts(&test, p.window),
    };
    ctx.log(format!(
        "threshold {:.3}: real {:.2}% / fake {:.2}% classified correctly, AUC {:.4}",
        threshold, report.confusion_pct.real_classified_real_pct, report.confusion_pct.fake_classified_fake_pct, report.auc
    ));
    likelihood_table(&val, &test, threshold).write_parquet(&ctx.out(LIKELIHOODS))?;
    roc_table(&curve).write_parquet(&ctx.out(ROC))?;
    let path = ctx.out(ANOMALY);
    let json = serde_json::to_string_pretty(&report).expect("report serialises");
    std::fs::write(&path, json + "\n").map_err(|e| StageError::io(path, e))
}

fn likelihood_table(val: &[Scored], test: &[Scored], threshold: f64) -> Table {
    let all: Vec<&Scored> = val.iter().chain(test).collect();
    Table::new()
        .i64("sim_id", all.iter().map(|s| s.traj.sim_id).collect())
        .str("object_id", all.iter().map(|s| s.traj.object_id.clone()).collect())
        .str("split", all.iter().map(|s| s.traj.split.clone()).collect())
        .bool("fake", all.iter().map(|s| s.fake).collect())
        .i64("perturbed_frame", all.iter().map(|s| s.traj.perturbed_frame).collect())
        .i64("frames", all.iter().map(|s| s.traj.frames() as i64).collect())
        .f64("log_likelihood", all.iter().map(|s| s.log_likelihood).collect())
        .bool("classified_fake", all.iter().map(|s| s.log_likelihood < threshold).collect())
}

fn roc_table(curve: &[RocPoint]) -> Table {
    Table::new()
        .f64("threshold", curve.iter().map(|p| p.threshold).collect())
        .f64("fpr", curve.iter().map(|p| p.fpr).collect())
        .f64("tpr", curve.iter().map(|p| p.tpr).collect())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dataset::fixture;
    use crate::double::OffsetModel;
    use crate::testdata::{kicked, sliding};
    use stage_api::dynamics::DynamicsKind;

    #[test]
    fn perturbed_twins_are_told_apart_and_the_outputs_say_so() {
        let dir = tempfile::tempdir().unwrap();
        let (data_dir, out) = (dir.path().join("data"), dir.path().join("out"));
        std::fs::create_dir_all(&data_dir).unwrap();
        std::fs::create_dir_all(&out).unwrap();
        let mut trajs = Vec::new();
        for (i, split) in ["val", "val", "test", "test", "test", "train"].iter().enumerate() {
            let real = Trajectory { split: split.to_string(), ..sliding(2 * i as i64, 20, 1.0 + 0.1 * i as f64) };
            // The last test fake is kicked after the window and so looks real.
            let at = if i == 4 { 27 } else { 5 };
            let long = Trajectory { split: split.to_string(), ..sliding(2 * i as i64 + 1, 40, 1.0 + 0.1 * i as f64) };
            trajs.push(real);
            trajs.push(kicked(long, at, 0.3));
        }
        fixture::write(&data_dir, &trajs);
        let truths = trajs.iter().map(|t| t.states.clone()).collect();
        let model = OffsetModel::new(DynamicsKind::Recurrent, truths, [0.0; 3]);
        let mut ctx = StageContext::for_test("anomaly/t", serde_json::json!({"window": 26, "max_per_class": 10, "batch": 2}), out.clone());
        ctx.inputs.insert("data".into(), vec![data_dir]);
        run_with(&ctx, &model).unwrap();
        assert_eq!(model.largest_batch.get(), 2);

        let json: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(out.join(ANOMALY)).unwrap()).unwrap();
        assert_eq!(json["val"]["real"], 2);
        assert_eq!(json["test"]["fake"], 3);
        assert_eq!(json["test"]["fake_perturbed_in_window"], 2);
        assert_eq!(json["val_balanced_accuracy"], 1.0);
        // Real ones never speed up (log-likelihood 0); a kick of 0.3 m/s after frame 5 speeds the
        // object up by 0.3 less one frame's deceleration (v0 / 39). The threshold lies halfway
        // between 0 and the less unlikely validation fake (v0 = 1.1).
        let want = -0.5 * (0.3 - 1.1 / 39.0);
        assert!((json["threshold"].as_f64().unwrap() - want).abs() < 1e-12, "{json}");
        assert_eq!(json["confusion_pct"]["real_classified_real_pct"], 100.0);
        let fake_real = json["confusion_pct"]["fake_classified_real_pct"].as_f64().unwrap();
        assert!((fake_real - 100.0 / 3.0).abs() < 1e-9, "{fake_real}");
        // Two of three fakes below every real, one tied with all of them: (2 + 0.5) / 3.
        assert!((json["auc"].as_f64().unwrap() - 2.5 / 3.0).abs() < 1e-9, "{json}");
        // On validation the threshold separates the classes (balanced accuracy 1), and the real
        // trajectories' log-likelihoods are all 0 in both splits.
        assert_eq!(json["val_confusion_pct"]["real_classified_real_pct"], 100.0);
        assert_eq!(json["val_confusion_pct"]["fake_classified_fake_pct"], 100.0);
        let q = &json["log_likelihood_quantiles"];
        assert_eq!(q["quantiles"][2], 0.5);
        assert_eq!((q["val_real"][0].as_f64(), q["test_real"][4].as_f64()), (Some(0.0), Some(0.0)), "{q}");
        assert!(q["test_fake"][0].as_f64().unwrap() < want, "{q}");

        let t = Table::read_parquet(&out.join(LIKELIHOODS)).unwrap();
        assert_eq!(t.rows(), 10);
        let splits: Vec<&str> = t.get_str("split").unwrap().iter().map(String::as_str).collect();
        assert_eq!(splits.iter().filter(|s| **s == "train").count(), 0);
        assert_eq!(t.get_bool("classified_fake").unwrap().iter().filter(|b| **b).count(), 4);
        let r = Table::read_parquet(&out.join(ROC)).unwrap();
        assert_eq!(r.get_f64("tpr").unwrap().last(), Some(&1.0));
    }

    #[test]
    fn quantiles_interpolate_between_order_statistics() {
        assert_eq!(quantiles(&[3.0, 1.0, 2.0, 5.0, 4.0]), [1.4, 2.0, 3.0, 4.0, 4.6]);
        assert_eq!(quantiles(&[7.0]), [7.0; 5]);
        assert!(quantiles(&[]).iter().all(|q| q.is_nan()));
    }

    #[test]
    fn no_validation_fakes_is_an_input_error() {
        let dir = tempfile::tempdir().unwrap();
        let (data_dir, out) = (dir.path().join("data"), dir.path().join("out"));
        std::fs::create_dir_all(&data_dir).unwrap();
        let trajs = vec![
            Trajectory { split: "val".into(), ..sliding(1, 10, 1.0) },
            Trajectory { split: "test".into(), ..sliding(2, 10, 1.1) },
            kicked(Trajectory { split: "test".into(), ..sliding(3, 10, 1.2) }, 2, 0.2),
        ];
        fixture::write(&data_dir, &trajs);
        let model = OffsetModel::new(DynamicsKind::Recurrent, trajs.iter().map(|t| t.states.clone()).collect(), [0.0; 3]);
        let mut ctx = StageContext::for_test("anomaly/t", serde_json::json!({"window": 26, "max_per_class": 10, "batch": 2}), out);
        ctx.inputs.insert("data".into(), vec![data_dir]);
        let e = run_with(&ctx, &model).unwrap_err().to_string();
        assert!(e.contains("val split has 1 real and 0 fake"), "{e}");
    }
}
