//! Gradient checks (f64) of the hand-written pieces against central finite differences: the
//! custom CPU kernels, their plain-op fallbacks, and the recurrent cells.

use candle_core::{DType, Device, Tensor, Var};
use rand::{Rng, SeedableRng};

use crate::cells::Recurrent;
use crate::ops::batch_norm::BatchNormParams;
use crate::ops::{bn_relu, lstm_cell, max_pool};
use crate::param_store::ParamStore;
use crate::params::Variant;

fn random(shape: &[usize], seed: u64) -> Tensor {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let n: usize = shape.iter().product();
    let v: Vec<f64> = (0..n).map(|_| rng.random::<f64>() * 2.0 - 1.0).collect();
    Tensor::from_vec(v, shape, &Device::Cpu).unwrap()
}

/// Max |analytic − numeric| / (1 + |numeric|) over every element of every input of the scalar
/// `f`, with the analytic gradient from backprop.
fn worst_error(inputs: &[Tensor], f: &dyn Fn(&[Tensor]) -> Tensor) -> f64 {
    let vars: Vec<Var> = inputs.iter().map(|t| Var::from_tensor(t).unwrap()).collect();
    let ts: Vec<Tensor> = vars.iter().map(|v| v.as_tensor().clone()).collect();
    let grads = f(&ts).backward().unwrap();
    let eval = |vals: &[Tensor]| f(vals).to_scalar::<f64>().unwrap();
    let mut worst = 0f64;
    for (i, v) in vars.iter().enumerate() {
        let g = grads.get(v.as_tensor()).expect("input has a gradient").flatten_all().unwrap().to_vec1::<f64>().unwrap();
        let base = inputs[i].flatten_all().unwrap().to_vec1::<f64>().unwrap();
        for (k, &gk) in g.iter().enumerate() {
            let h = 1e-6;
            let shifted = |d: f64| {
                let mut b = base.clone();
                b[k] += d;
                let mut vals: Vec<Tensor> = inputs.to_vec();
                vals[i] = Tensor::from_vec(b, inputs[i].shape(), &Device::Cpu).unwrap();
                eval(&vals)
            };
            let fd = (shifted(h) - shifted(-h)) / (2.0 * h);
            worst = worst.max((fd - gk).abs() / (1.0 + fd.abs()));
        }
    }
    worst
}

/// A batch norm with γ `g`, β `b` and the ε every check uses.
fn bn<'a>(g: &'a Tensor, b: &'a Tensor) -> BatchNormParams<'a> {
    BatchNormParams { gamma: g, beta: b, eps: 1e-3 }
}

/// A fixed random weighting of an output, so every output element's gradient is exercised.
fn weighted(y: &Tensor, seed: u64) -> Tensor {
    (y * random(y.dims(), seed)).unwrap().sum_all().unwrap()
}

#[test]
fn lstm_cell_kernel_matches_finite_differences_and_the_plain_ops() {
    let gates = (random(&[3, 16], 7) * 2.0).unwrap();
    let c = random(&[3, 4], 8);
    let f = |t: &[Tensor], custom: bool| {
        let (h, c) = if custom { lstm_cell::lstm_cell(&t[0], &t[1], 1.0).unwrap() } else { lstm_cell::plain(&t[0], &t[1], 1.0).unwrap() };
        (weighted(&h, 9) + weighted(&c, 10)).unwrap()
    };
    let custom = worst_error(&[gates.clone(), c.clone()], &|t| f(t, true));
    let plain = worst_error(&[gates.clone(), c.clone()], &|t| f(t, false));
    eprintln!("lstm cell: custom {custom:.2e}, plain {plain:.2e}");
    assert!(custom < 1e-6 && plain < 1e-6, "custom {custom}, plain {plain}");
    let diff = (f(&[gates.clone(), c.clone()], true) - f(&[gates, c], false)).unwrap().abs().unwrap().to_scalar::<f64>().unwrap();
    assert!(diff < 1e-12, "{diff}");
}

#[test]
fn recurrent_stacks_match_finite_differences_in_inputs_and_weights() {
    for (variant, layers) in [(Variant::Rnn, 2), (Variant::Gru, 2), (Variant::Lstm, 2)] {
        let store = ParamStore::new(DType::F64, &Device::Cpu);
        let rnn = Recurrent::new(variant, layers, 3, 4, store.root()).unwrap();
        store.initialise(11).unwrap();
        // Non-zero biases, so the checks do not sit at a special point.
        for (_, v) in store.trainable() {
            v.set(&(v.as_tensor() + random(v.dims(), 12).affine(0.3, 0.0).unwrap()).unwrap()).unwrap();
        }
        let x = random(&[4, 2, 3], 13);
        let err_x = worst_error(std::slice::from_ref(&x), &|t| weighted(&rnn.forward_seq(&t[0]).unwrap(), 14));
        // Weights: gradient through every kernel and bias at once.
        let vars = store.trainable();
        let grads = weighted(&rnn.forward_seq(&x).unwrap(), 14).backward().unwrap();
        let mut err_w = 0f64;
        for (_, v) in &vars {
            let g = grads.get(v.as_tensor()).expect("weight has a gradient").flatten_all().unwrap().to_vec1::<f64>().unwrap();
            let base = v.as_tensor().flatten_all().unwrap().to_vec1::<f64>().unwrap();
            for k in (0..g.len()).step_by(3) {
                let at = |d: f64| {
                    let mut b = base.clone();
                    b[k] += d;
                    v.set(&Tensor::from_vec(b, v.shape(), &Device::Cpu).unwrap()).unwrap();
                    let y = weighted(&rnn.forward_seq(&x).unwrap(), 14).to_scalar::<f64>().unwrap();
                    v.set(&Tensor::from_vec(base.clone(), v.shape(), &Device::Cpu).unwrap()).unwrap();
                    y
                };
                let fd = (at(1e-6) - at(-1e-6)) / 2e-6;
                err_w = err_w.max((fd - g[k]).abs() / (1.0 + fd.abs()));
            }
        }
        eprintln!("{} × {layers}: inputs {err_x:.2e}, weights {err_w:.2e}", variant.name());
        assert!(err_x < 1e-6 && err_w < 1e-6, "{}: inputs {err_x}, weights {err_w}", variant.name());
    }
}

#[test]
fn fused_linear_batch_norm_matches_finite_differences_and_the_plain_ops() {
    use crate::ops::linear_bn;
    let h = random(&[3, 9], 41);
    let w = random(&[3, 4], 42);
    let g = Tensor::new(&[1.2f64, -0.7, 0.9, 1.5], &Device::Cpu).unwrap();
    let b = Tensor::new(&[0.3f64, 0.2, -0.1, 0.4], &Device::Cpu).unwrap();
    let max_diff = |a: &Tensor, b: &Tensor| (a - b).unwrap().abs().unwrap().max_all().unwrap().to_scalar::<f64>().unwrap();
    for relu in [false, true] {
        let fused = |t: &[Tensor]| weighted(&linear_bn::train(&t[0], &t[1], bn(&t[2], &t[3]), relu).unwrap().0, 43);
        let err = worst_error(&[h.clone(), w.clone(), g.clone(), b.clone()], &fused);
        eprintln!("linear + batch norm (relu {relu}): {err:.2e}");
        assert!(err < 1e-6, "{err}");
        let (yf, mf, vf) = linear_bn::train(&h, &w, bn(&g, &b), relu).unwrap();
        let (yp, mp, vp) = linear_bn::plain(&h, &w, bn(&g, &b), relu).unwrap();
        for (a, p) in [(&yf, &yp), (&mf, &mp), (&vf, &vp)] {
            assert!(max_diff(a, p) < 1e-12, "fused and plain differ by {}", max_diff(a, p));
        }
        let (m2, v2) = ((mp + 0.1).unwrap(), (vp * 1.5).unwrap());
        let ev = linear_bn::eval(&h, &w, bn(&g, &b), &m2, &v2, relu).unwrap();
        let want = bn_relu::batch_norm_eval(&w.t().unwrap().matmul(&h).unwrap(), bn(&g, &b), &m2, &v2, relu).unwrap();
        assert!(max_diff(&ev, &want) < 1e-12);
    }
}

#[test]
fn fused_linear_batch_norm_relu_max_matches_finite_differences_and_the_unfused_ops() {
    use crate::ops::feature_max;
    // K = 3 inputs, C = 5 channels (more than one per tile would need > 128), 4 clouds of 3.
    let h = random(&[3, 12], 21);
    let w = random(&[3, 5], 22);
    // Mixed signs of γ exercise both the max and the min selection.
    let g = Tensor::new(&[1.2f64, -0.7, 0.9, -1.5, 0.4], &Device::Cpu).unwrap();
    let b = Tensor::new(&[0.3f64, 0.2, -0.1, 0.4, 0.0], &Device::Cpu).unwrap();
    let fused = |t: &[Tensor]| weighted(&feature_max::train(&t[0], &t[1], bn(&t[2], &t[3]), 3).unwrap().0, 23);
    let err = worst_error(&[h.clone(), w.clone(), g.clone(), b.clone()], &fused);
    eprintln!("linear + batch norm + relu + max: {err:.2e}");
    assert!(err < 1e-6, "{err}");
    let max_diff = |a: &Tensor, b: &Tensor| (a - b).unwrap().abs().unwrap().max_all().unwrap().to_scalar::<f64>().unwrap();
    let (yf, mf, vf) = feature_max::train(&h, &w, bn(&g, &b), 3).unwrap();
    let (yp, mp, vp) = feature_max::plain(&h, &w, bn(&g, &b), 3).unwrap();
    for (a, p) in [(&yf, &yp), (&mf, &mp), (&vf, &vp)] {
        assert!(max_diff(a, p) < 1e-12, "fused and plain differ by {}", max_diff(a, p));
    }
    // The same gradients as autodiff through the plain ops, for every input.
    let vars: Vec<Var> = [&h, &w, &g, &b].iter().map(|t| Var::from_tensor(t).unwrap()).collect();
    let ts: Vec<Tensor> = vars.iter().map(|v| v.as_tensor().clone()).collect();
    let gf = fused(&ts).backward().unwrap();
    let gp = weighted(&feature_max::plain(&ts[0], &ts[1], bn(&ts[2], &ts[3]), 3).unwrap().0, 23).backward().unwrap();
    for v in &vars {
        let d = max_diff(gf.get(v.as_tensor()).unwrap(), gp.get(v.as_tensor()).unwrap());
        assert!(d < 1e-10, "gradient differs from the plain ops' by {d}");
    }
    // Inference with given statistics equals the plain linear + affine + ReLU + pool.
    let (m2, v2) = ((mp + 0.1).unwrap(), (vp * 1.5).unwrap());
    let ev = feature_max::eval(&h, &w, bn(&g, &b), &m2, &v2, 3).unwrap();
    let z = w.t().unwrap().matmul(&h).unwrap();
    let scale = (&g / (&v2 + 1e-3).unwrap().sqrt().unwrap()).unwrap();
    let shift = (&b - (&m2 * &scale).unwrap()).unwrap();
    let y = z.broadcast_mul(&scale.unsqueeze(1).unwrap()).unwrap().broadcast_add(&shift.unsqueeze(1).unwrap()).unwrap().relu().unwrap();
    assert!(max_diff(&ev, &max_pool::plain(&y, 3).unwrap()) < 1e-12);
}

#[test]
fn fused_feature_layer_agrees_with_the_plain_ops_at_real_widths_in_f32() {
    use crate::ops::feature_max;
    // Several channel tiles (300 > 128) and clouds, in the dtype training uses.
    let h = random(&[64, 8 * 50], 24).relu().unwrap().to_dtype(DType::F32).unwrap();
    let w = (random(&[64, 300], 25) * 0.2).unwrap().to_dtype(DType::F32).unwrap();
    let g = (random(&[300], 26) * 1.5).unwrap().to_dtype(DType::F32).unwrap();
    let b = (random(&[300], 27) * 0.5).unwrap().to_dtype(DType::F32).unwrap();
    let dy = random(&[300, 8], 28).to_dtype(DType::F32).unwrap();
    let run = |fused: bool| {
        let vars: Vec<Var> = [&h, &w, &g, &b].iter().map(|t| Var::from_tensor(t).unwrap()).collect();
        let f = if fused { feature_max::train } else { feature_max::plain };
        let (y, m, v) = f(vars[0].as_tensor(), vars[1].as_tensor(), bn(vars[2].as_tensor(), vars[3].as_tensor()), 50).unwrap();
        let grads = (&y * &dy).unwrap().sum_all().unwrap().backward().unwrap();
        let mut out = vec![y, m, v];
        out.extend(vars.iter().map(|v| grads.get(v.as_tensor()).unwrap().clone()));
        out
    };
    let (a, b) = (run(true), run(false));
    for (i, (x, y)) in a.iter().zip(&b).enumerate() {
        let scale = y.abs().unwrap().max_all().unwrap().to_scalar::<f32>().unwrap().max(1e-3);
        let d = (x - y).unwrap().abs().unwrap().max_all().unwrap().to_scalar::<f32>().unwrap() / scale;
        assert!(d < 2e-4, "output {i}: relative difference {d}");
    }
}

#[test]
fn point_trunk_matches_the_chain_of_layer_ops_and_finite_differences() {
    use crate::ops::point_trunk::{plain, trunk, TrunkLayer};
    let x = random(&[3, 12], 51);
    let widths = [3usize, 4, 5, 6];
    let params: Vec<Var> = (0..3)
        .flat_map(|l| {
            let (k, c) = (widths[l], widths[l + 1]);
            [random(&[k, c], 52 + l as u64), (random(&[c], 60 + l as u64) * 1.2).unwrap(), random(&[c], 70 + l as u64)]
        })
        .map(|t| Var::from_tensor(&t).unwrap())
        .collect();
    let ts: Vec<Tensor> = params.iter().map(|v| v.as_tensor().clone()).collect();
    let layers =
        |t: &[Tensor]| -> Vec<(Tensor, Tensor, Tensor)> { t.chunks(3).map(|c| (c[0].clone(), c[1].clone(), c[2].clone())).collect() };
    let run = |t: &[Tensor], fused: bool| {
        let ls = layers(t);
        let tl: Vec<TrunkLayer> = ls.iter().map(|(k, g, b)| TrunkLayer { kernel: k, gamma: g, beta: b }).collect();
        if fused {
            trunk(&x, &tl, 1e-3, 3, None).unwrap()
        } else {
            plain(&x, &tl, 1e-3, 3, None).unwrap()
        }
    };
    let max_diff = |a: &Tensor, b: &Tensor| (a - b).unwrap().abs().unwrap().max_all().unwrap().to_scalar::<f64>().unwrap();
    let ((yf, sf), (yp, sp)) = (run(&ts, true), run(&ts, false));
    assert!(max_diff(&yf, &yp) < 1e-12, "outputs differ by {}", max_diff(&yf, &yp));
    assert_eq!(sf.len(), 3);
    for ((mf, vf), (mp, vp)) in sf.iter().zip(&sp) {
        assert!(max_diff(mf, mp) < 1e-12 && max_diff(vf, vp) < 1e-12, "batch statistics differ");
    }
    let (gf, gp) = (weighted(&yf, 80).backward().unwrap(), weighted(&yp, 80).backward().unwrap());
    for v in &params {
        let d = max_diff(gf.get(v.as_tensor()).unwrap(), gp.get(v.as_tensor()).unwrap());
        assert!(d < 1e-10, "gradient differs from the chained ops' by {d}");
    }
    let err = worst_error(&ts, &|t| weighted(&run(t, true).0, 80));
    eprintln!("point trunk: {err:.2e}");
    assert!(err < 1e-6, "{err}");
    // Inference with running statistics: the same as the chained inference ops.
    let running: Vec<(Tensor, Tensor)> = sp.iter().map(|(m, v)| ((m + 0.05).unwrap(), (v * 1.3).unwrap())).collect();
    let ls = layers(&ts);
    let tl: Vec<TrunkLayer> = ls.iter().map(|(k, g, b)| TrunkLayer { kernel: k, gamma: g, beta: b }).collect();
    let ef = trunk(&x, &tl, 1e-3, 3, Some(&running)).unwrap().0;
    let ep = plain(&x, &tl, 1e-3, 3, Some(&running)).unwrap().0;
    assert!(max_diff(&ef, &ep) < 1e-12);
}

#[test]
fn fused_lstm_layer_matches_finite_differences_and_the_step_by_step_cell() {
    use crate::ops::lstm_layer::lstm_layer;
    let xp = random(&[4, 3, 8], 31);
    let w = random(&[2, 8], 32);
    let err = worst_error(&[xp.clone(), w.clone()], &|t| weighted(&lstm_layer(&t[0], &t[1], 1.0).unwrap().unwrap(), 33));
    eprintln!("lstm layer: {err:.2e}");
    assert!(err < 1e-6, "{err}");
    // Same hidden states as stepping the cell kernel.
    let (mut h, mut c) =
        (Tensor::zeros((3, 2), DType::F64, &Device::Cpu).unwrap(), Tensor::zeros((3, 2), DType::F64, &Device::Cpu).unwrap());
    let fused = lstm_layer(&xp, &w, 1.0).unwrap().unwrap();
    for k in 0..4 {
        let gates = (xp.get(k).unwrap() + h.matmul(&w).unwrap()).unwrap();
        let (hn, cn) = lstm_cell::plain(&gates, &c, 1.0).unwrap();
        let d = (&hn - fused.get(k).unwrap()).unwrap().abs().unwrap().max_all().unwrap().to_scalar::<f64>().unwrap();
        assert!(d < 1e-12, "step {k}: {d}");
        (h, c) = (hn, cn);
    }
}
