//! The floor a training step is measured against: its matrix products counted as dense
//! multiply-adds (forward, then the input and weight gradients of the backward), and the best
//! square fp32 matrix-product rate this machine reaches with the same kernel, so `bench train`
//! can say how far a step is from what its arithmetic alone would take.

use std::time::Instant;

use crate::config::{ModelConfig, FINAL_DIMS, STATE_DIMS};
use crate::ops::gemm::{matmul, Mat};
use crate::params::Variant;

/// Multiply-adds of one dense layer applied to `rows` inputs.
fn dense(rows: usize, input: usize, output: usize) -> f64 {
    (rows * input * output) as f64
}

/// Matrix FLOPs of one training step of `cfg` on `windows` windows of `steps` transitions cut from
/// `clouds` clouds: 2 per multiply-add; the backward twice the forward (input and weight
/// gradients), less the input gradient of the first point layer, whose input (the cloud) needs
/// none. Batch norm, activations, the loss and Adam are left out: they are not matrix products.
pub fn step_flops(cfg: &ModelConfig, clouds: usize, windows: usize, steps: usize) -> f64 {
    let points = clouds * cfg.points;
    let mut widths = vec![3];
    widths.extend(&cfg.encoder);
    let trunk: f64 = widths.windows(2).map(|w| dense(points, w[0], w[1])).sum();
    let first = dense(points, widths[0], widths[1]);
    let mut head_widths = vec![*cfg.encoder.last().expect("validated: encoder is not empty")];
    head_widths.extend(&cfg.head);
    let head: f64 = head_widths.windows(2).map(|w| dense(clouds, w[0], w[1])).sum();
    let input = cfg.step_input();
    let h = cfg.hidden;
    let dynamics = match cfg.variant {
        Variant::NoRnn => {
            // One prediction per simulation: FC layers on [shape, velocities] to the rest pose.
            let fc = (0..cfg.layers).map(|l| dense(windows, if l == 0 { input } else { h }, h)).sum::<f64>();
            fc + dense(windows, h, FINAL_DIMS)
        }
        Variant::Mlp => {
            let fc = (0..cfg.layers).map(|l| dense(windows * steps, if l == 0 { input } else { h }, h)).sum::<f64>();
            fc + dense(windows * steps, h, 2 * STATE_DIMS)
        }
        Variant::Rnn | Variant::Gru | Variant::Lstm => {
            let gates = match cfg.variant {
                Variant::Rnn => 1,
                Variant::Gru => 3,
                _ => 4,
            };
            let cells = (0..cfg.layers).map(|l| dense(windows * steps, (if l == 0 { input } else { h }) + h, gates * h)).sum::<f64>();
            cells + dense(windows * steps, h, 2 * STATE_DIMS)
        }
    };
    2.0 * (3.0 * (trunk + head + dynamics) - first)
}

/// The best rate (GFLOP/s) of square fp32 products of sizes 256, 512 and 1 024 with the custom
/// ops' matrix kernel, on the calling thread's rayon pool: the best of three runs of each.
pub fn gemm_rate() -> f64 {
    let mut best = 0f64;
    for n in [256usize, 512, 1024] {
        let a: Vec<f32> = (0..n * n).map(|i| ((i % 97) as f32 - 48.0) / 97.0).collect();
        let b: Vec<f32> = (0..n * n).map(|i| ((i % 89) as f32 - 44.0) / 89.0).collect();
        let mut c = vec![0f32; n * n];
        let reps = (1usize << 30) / (2 * n * n * n) + 1;
        for _ in 0..3 {
            let t = Instant::now();
            for _ in 0..reps {
                matmul(&mut c, n, Mat::rows(&a, n, n, n), Mat::rows(&b, n, n, n), false, true);
            }
            let secs = t.elapsed().as_secs_f64();
            best = best.max(2.0 * (n * n * n * reps) as f64 / secs / 1e9);
        }
        std::hint::black_box(&c);
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::TrainParams;

    #[test]
    fn the_paper_lstm3_step_counts_its_point_layers_and_cells() {
        // By hand, for P = 256 and 64 clouds (one window each, 15 steps): the point layers
        // 3·64 + 64·64 + 64·64 + 64·128 + 128·1024 = 147 648 multiply-adds a point; the head
        // 1024·1024 + 1024·512 + 512·128 + 128·32 + 32·9 a cloud; the cells (12 + 128)·512 +
        // 2·(256·512) and the output 128·12 a row and step.
        let cfg = ModelConfig::from_params(&TrainParams { model: Variant::Lstm, layers: Some(3), points: 256, ..TrainParams::default() });
        let points = 64.0 * 256.0;
        let trunk = points * 147_648.0;
        let head = 64.0 * (1024.0 * 1024.0 + 1024.0 * 512.0 + 512.0 * 128.0 + 128.0 * 32.0 + 32.0 * 9.0);
        let cells = 64.0 * 15.0 * (140.0 * 512.0 + 2.0 * 256.0 * 512.0 + 128.0 * 12.0);
        let want = 2.0 * (3.0 * (trunk + head + cells) - points * 3.0 * 64.0);
        assert_eq!(step_flops(&cfg, 64, 64, 15), want);
        // Sharing one encoder pass among four windows cuts the point layers and the head fourfold,
        // not the cells, which still run every window.
        let shared = 2.0 * (3.0 * (trunk / 4.0 + head / 4.0 + cells) - points / 4.0 * 3.0 * 64.0);
        assert_eq!(step_flops(&cfg, 16, 64, 15), shared);
    }

    #[test]
    fn the_rate_is_a_positive_finite_rate() {
        let r = gemm_rate();
        assert!(r.is_finite() && r > 0.1, "{r}");
    }
}
