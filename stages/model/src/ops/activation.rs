//! The recurrent kernels' sigmoid and tanh, applied to a slice at a time, and the square root the
//! optimiser needs. In f32 they use a branch-free exponential the compiler vectorises (the libm
//! calls were most of an LSTM layer's forward); in f64 — the gradient checks — the standard
//! library's.

use candle_core::WithDType;

use super::simd;

pub trait Activation: WithDType {
    /// x ← σ(x + shift) for every element.
    fn sigmoid_in_place(xs: &mut [Self], shift: Self);
    /// x ← tanh(x) for every element.
    fn tanh_in_place(xs: &mut [Self]);
    /// √x (the square root `WithDType` does not offer).
    fn sqrt_(self) -> Self;
}

impl Activation for f64 {
    fn sigmoid_in_place(xs: &mut [f64], shift: f64) {
        xs.iter_mut().for_each(|x| *x = 1.0 / (1.0 + (-(*x + shift)).exp()));
    }
    fn tanh_in_place(xs: &mut [f64]) {
        xs.iter_mut().for_each(|x| *x = x.tanh());
    }
    #[inline(always)]
    fn sqrt_(self) -> f64 {
        self.sqrt()
    }
}

impl Activation for f32 {
    fn sigmoid_in_place(xs: &mut [f32], shift: f32) {
        simd::dispatch(
            #[inline(always)]
            || xs.iter_mut().for_each(|x| *x = 1.0 / (1.0 + exp_f32(-(*x + shift)))),
        );
    }
    fn tanh_in_place(xs: &mut [f32]) {
        simd::dispatch(
            #[inline(always)]
            || xs.iter_mut().for_each(|x| *x = 1.0 - 2.0 / (exp_f32(2.0 * *x) + 1.0)),
        );
    }
    #[inline(always)]
    fn sqrt_(self) -> f32 {
        self.sqrt()
    }
}

/// eˣ in f32 with a relative error below 3·10⁻⁷, without branches: x = n·ln 2 + r with |r| ≤ ln 2 / 2 (the rounding
/// of n by the 1.5·2²³ trick, ln 2 split in two for an exact product), a degree-6 polynomial for
/// eʳ, and 2ⁿ built in the exponent bits. Inputs are clamped to where 2ⁿ stays a normal number,
/// so the result saturates at about 2.2·10³⁸ and 1.2·10⁻³⁸.
#[inline(always)]
pub fn exp_f32(x: f32) -> f32 {
    const MAGIC: f32 = 12_582_912.0;
    const LN2_HI: f32 = 0.693_145_75;
    const LN2_LO: f32 = 1.428_606_8e-6;
    let x = x.clamp(-87.3, 88.3);
    let t = x * std::f32::consts::LOG2_E + MAGIC;
    let n = t - MAGIC;
    let r = (x - n * LN2_HI) - n * LN2_LO;
    let p = 1.0 + r * (1.0 + r * (0.5 + r * (1.0 / 6.0 + r * (1.0 / 24.0 + r * (1.0 / 120.0 + r * (1.0 / 720.0))))));
    let e = (t.to_bits() as i32).wrapping_sub(MAGIC.to_bits() as i32);
    p * f32::from_bits(((e + 127) << 23) as u32)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grid() -> impl Iterator<Item = f32> {
        (-40_000..=40_000).map(|i| i as f32 * 2.5e-4 * (1.0 + (i as f32).abs() * 1e-4))
    }

    #[test]
    fn the_exponential_is_accurate_to_f32_precision_over_its_range() {
        let mut worst = 0f64;
        for x in (-87_000..=88_000).map(|i| i as f32 * 1e-3).chain(grid()) {
            let want = (x as f64).exp();
            worst = worst.max(((exp_f32(x) as f64) - want).abs() / want);
        }
        assert!(worst < 3e-7, "relative error {worst}");
        assert_eq!(exp_f32(0.0), 1.0);
        assert!(exp_f32(1000.0).is_finite() && exp_f32(-1000.0) > 0.0, "saturates instead of overflowing");
    }

    #[test]
    fn sigmoid_and_tanh_match_f64_to_f32_precision() {
        let xs: Vec<f32> = grid().collect();
        let (mut s, mut t) = (xs.clone(), xs.clone());
        f32::sigmoid_in_place(&mut s, 0.5);
        f32::tanh_in_place(&mut t);
        for ((&x, &s), &t) in xs.iter().zip(&s).zip(&t) {
            let (x, s, t) = (x as f64, s as f64, t as f64);
            assert!((s - 1.0 / (1.0 + (-(x + 0.5)).exp())).abs() < 2e-7, "σ({x}) = {s}");
            assert!((t - x.tanh()).abs() < 3e-7, "tanh({x}) = {t}");
        }
        let mut ends = [-200.0f32, 200.0];
        f32::tanh_in_place(&mut ends);
        assert_eq!(ends, [-1.0, 1.0]);
    }
}
