//! The graph a CUDA device runs — every op on its plain-candle fallback — checked on the CPU
//! against the custom kernels: one seeded network and batch give the same loss, gradients, Adam
//! update and rollout, for every variant and both encoder schemes. In f64, so that a difference
//! of arithmetic is told from the rounding of two summation orders; and in f32, as trained.

use candle_core::{DType, Device, Tensor};

use crate::bench::{batch, config, rollout_inputs, step_loss, untrained_model, Batch, VARIANTS};
use crate::network::Network;
use crate::ops::with_plain_ops;
use crate::optim::Adam;
use crate::params::Variant;

/// Small clouds keep the check quick; the widths are the paper's, so every kernel's real shapes run.
const POINTS: usize = 64;

/// What one training step computes: the loss, every parameter's gradient, every parameter after
/// one Adam update, and (step models) a short mean rollout of the updated network.
struct Step {
    loss: f64,
    grads: Vec<(String, Vec<f64>)>,
    updated: Vec<(String, Vec<f64>)>,
    rollout: Vec<f64>,
}

fn values(t: &Tensor) -> Vec<f64> {
    t.flatten_all().unwrap().to_dtype(DType::F64).unwrap().to_vec1().unwrap()
}

/// The bench's seeded batch with its real-valued tensors in `dtype`.
fn batch_in(variant: Variant, share: usize, dtype: DType) -> Batch {
    let to = |t: &Tensor| t.to_dtype(dtype).unwrap();
    match batch(variant, POINTS, share, &Device::Cpu).unwrap() {
        Batch::Seq(mut s) => {
            (s.clouds, s.vel, s.delta) = (to(&s.clouds), to(&s.vel), to(&s.delta));
            Batch::Seq(s)
        }
        Batch::Final(mut f) => {
            (f.clouds, f.vel, f.target) = (to(&f.clouds), to(&f.vel), to(&f.target));
            Batch::Final(f)
        }
    }
}

fn step(variant: Variant, layers: usize, share: usize, dtype: DType) -> Step {
    let cfg = config(variant, layers, POINTS);
    let net = Network::init(&cfg, 0, dtype, &Device::Cpu).unwrap();
    let b = batch_in(variant, share, dtype);
    let loss = step_loss(&net, &b).unwrap();
    let grads = loss.backward().unwrap();
    let params = net.store.trainable();
    let g = params.iter().map(|(n, v)| (n.clone(), values(grads.get(v.as_tensor()).expect("every parameter has a gradient")))).collect();
    // The rollout runs on the weights both graphs start from (the batch statistics the training
    // forward gathered included); a trained model runs in f32 (its inputs are built as f32).
    let rollout = if !crate::objective::of(variant).predicts_steps() || dtype != DType::F32 {
        drop(net);
        Vec::new()
    } else {
        let model = untrained_model(net, cfg);
        let (clouds, init) = rollout_inputs(4, POINTS);
        model.rollout_mean(&clouds, &init, 5).unwrap().into_iter().flatten().flatten().collect()
    };
    // The parameters are shared with the network: Adam updates them in place.
    let mut adam = Adam::new(params.clone()).unwrap();
    adam.step(&grads, 1e-3).unwrap();
    let updated = params.iter().map(|(n, v)| (n.clone(), values(v.as_tensor()))).collect();
    Step { loss: loss.to_dtype(DType::F64).unwrap().to_scalar().unwrap(), grads: g, updated, rollout }
}

fn largest(v: &[f64]) -> f64 {
    v.iter().fold(0f64, |m, x| m.max(x.abs()))
}

/// Largest |a − b| over the largest |b| of a named tensor (a scale-free error of the whole
/// tensor), the scale no less than `floor`.
fn relative(a: &[f64], b: &[f64], floor: f64) -> f64 {
    assert_eq!(a.len(), b.len());
    a.iter().zip(b).fold(0f64, |m, (&x, &y)| m.max((x - y).abs())) / largest(b).max(floor).max(1e-300)
}

/// ‖a − b‖ over ‖b‖ (no less than `floor`): the error of a whole tensor, which one element
/// chosen differently cannot dominate.
fn relative_norm(a: &[f64], b: &[f64], floor: f64) -> f64 {
    assert_eq!(a.len(), b.len());
    let norm = |v: &mut dyn Iterator<Item = f64>| v.map(|x| x * x).sum::<f64>().sqrt();
    norm(&mut a.iter().zip(b).map(|(x, y)| x - y)) / norm(&mut b.iter().copied()).max(floor).max(1e-300)
}

/// Tolerances of one precision: the loss, each gradient and updated tensor, the rollout, all
/// relative to the largest element of what is compared.
struct Tolerance {
    loss: f64,
    /// How a gradient's error is measured: `relative` (every element) in f64; `relative_norm` in
    /// f32, where a near-tie of two points for a channel's maximum can round either way and route
    /// that channel's gradient through the other point.
    grad_error: fn(&[f64], &[f64], f64) -> f64,
    grad: f64,
    /// None: not compared. Adam's first step moves every element by about ±lr whatever the
    /// gradient's size, so in f32, where a tiny gradient's sign is rounding, the updated values
    /// may differ by 2·lr, which bounds every update anyway: only f64 tells the two Adams apart.
    updated: Option<f64>,
    rollout: f64,
    /// The least scale of a gradient, as a fraction of the step's largest gradient element: a
    /// gradient that is zero in exact arithmetic (the last point layer's β, whose shift the next
    /// batch norm removes) is only the rounding of cancelling sums, compared at this scale.
    grad_floor: f64,
}

fn compare(label: &str, custom: &Step, plain: &Step, tol: &Tolerance) -> bool {
    let loss_err = (custom.loss - plain.loss).abs() / plain.loss.abs().max(1e-12);
    assert!(loss_err < tol.loss, "{label}: loss {} (custom) against {} (plain), relative {loss_err:.2e}", custom.loss, plain.loss);
    let mut differs = custom.loss != plain.loss;
    assert_eq!(custom.grads.len(), plain.grads.len());
    let floor = tol.grad_floor * plain.grads.iter().map(|(_, g)| largest(g)).fold(0f64, f64::max);
    for ((name, c), (pname, p)) in custom.grads.iter().zip(&plain.grads) {
        assert_eq!(name, pname);
        let e = (tol.grad_error)(c, p, floor);
        assert!(e < tol.grad, "{label}: gradient of {name} differs by {e:.2e} of its largest element");
        differs |= c != p;
    }
    for ((name, c), (_, p)) in custom.updated.iter().zip(&plain.updated).filter(|_| tol.updated.is_some()) {
        // Parameters are of order one at most: an absolute difference, so that one starting at
        // zero with a zero gradient (that β again) is not measured against its own rounding.
        let e = relative(c, p, 1.0);
        assert!(e < tol.updated.unwrap_or(0.0), "{label}: {name} after one Adam step differs by {e:.2e} of its largest element");
    }
    assert_eq!(custom.rollout.len(), plain.rollout.len());
    let e = relative(&custom.rollout, &plain.rollout, 0.0);
    assert!(e < tol.rollout, "{label}: the rollouts differ by {e:.2e} of their largest state");
    differs
}

/// Both graphs for every variant (and both encoder schemes of the step models) in `dtype`;
/// whether any result differed in any bit.
fn check_all(dtype: DType, tol: &Tolerance) -> bool {
    let mut any_difference = false;
    for &(name, variant, layers) in &VARIANTS {
        let shares: &[usize] = if !crate::objective::of(variant).predicts_steps() { &[1] } else { &[1, 4] };
        for &share in shares {
            let custom = step(variant, layers, share, dtype);
            let plain = with_plain_ops(|| step(variant, layers, share, dtype));
            any_difference |= compare(&format!("{name}, {share} windows per pass, {dtype:?}"), &custom, &plain, tol);
        }
    }
    any_difference
}

#[test]
fn the_plain_op_graph_computes_what_the_custom_kernels_do_in_f64() {
    // Same arithmetic in another order: agreement to rounding at double precision.
    let tol = Tolerance { loss: 1e-11, grad_error: relative, grad: 1e-8, updated: Some(1e-8), rollout: 1e-9, grad_floor: 1e-7 };
    let differs = check_all(DType::F64, &tol);
    // The two graphs sum in different orders, so bit-identical results everywhere would mean the
    // plain path was never taken and this check compared the kernels with themselves.
    assert!(differs, "the plain-op graph gave bit-identical results: the custom kernels did not stand aside");
}

#[test]
fn the_plain_op_graph_agrees_with_the_custom_kernels_in_f32() {
    // As trained: single precision through the whole step. Where two points nearly tie for a
    // channel's maximum, rounding picks either, and the gradients below that layer follow the
    // pick: about 1 % of a first-layer gradient's norm at worst here.
    let tol = Tolerance { loss: 1e-5, grad_error: relative_norm, grad: 5e-2, updated: None, rollout: 1e-3, grad_floor: 1e-4 };
    check_all(DType::F32, &tol);
}

#[test]
fn plain_ops_are_scoped_to_the_closure() {
    let t = Tensor::zeros(2, DType::F32, &Device::Cpu).unwrap();
    assert!(crate::ops::use_custom(&t));
    with_plain_ops(|| assert!(!crate::ops::use_custom(&t)));
    assert!(crate::ops::use_custom(&t));
    let nested = std::panic::catch_unwind(|| with_plain_ops(|| panic!("inside")));
    assert!(nested.is_err());
    assert!(crate::ops::use_custom(&t), "the setting is restored after a panic");
}
