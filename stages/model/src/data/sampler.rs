//! Which training simulations a step uses: consecutive slices of a seeded permutation per epoch
//! (every simulation once per epoch, as the original), computed from the step number alone so a
//! resumed training draws exactly what an uninterrupted one would.

use std::cell::RefCell;

use rand::seq::SliceRandom;

pub struct Sampler {
    seed: u64,
    sims: usize,
    per_step: usize,
    cache: RefCell<Option<(u64, Vec<usize>)>>,
}

impl Sampler {
    pub fn new(seed: u64, sims: usize, per_step: usize) -> Self {
        Sampler { seed, sims, per_step, cache: RefCell::new(None) }
    }

    fn permutation(&self, epoch: u64) -> Vec<usize> {
        if let Some((e, p)) = &*self.cache.borrow() {
            if *e == epoch {
                return p.clone();
            }
        }
        let mut p: Vec<usize> = (0..self.sims).collect();
        p.shuffle(&mut stage_api::rng::stream(self.seed, "epoch", epoch));
        *self.cache.borrow_mut() = Some((epoch, p.clone()));
        p
    }

    /// Indices of the training simulations of `step`.
    pub fn sims_for_step(&self, step: usize) -> Vec<usize> {
        let first = step as u64 * self.per_step as u64;
        let n = self.sims as u64;
        let mut out = Vec::with_capacity(self.per_step);
        let mut perm: Option<(u64, Vec<usize>)> = None;
        for g in first..first + self.per_step as u64 {
            let epoch = g / n;
            if perm.as_ref().map(|(e, _)| *e) != Some(epoch) {
                perm = Some((epoch, self.permutation(epoch)));
            }
            out.push(perm.as_ref().expect("set above").1[(g % n) as usize]);
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_epoch_visits_every_simulation_once() {
        let s = Sampler::new(3, 10, 4);
        let mut seen: Vec<usize> = (0..5).flat_map(|k| s.sims_for_step(k)).collect();
        let second: Vec<usize> = seen.split_off(10);
        let mut first = seen;
        first.sort();
        assert_eq!(first, (0..10).collect::<Vec<_>>());
        assert_eq!(second.len(), 10);
        assert_eq!(Sampler::new(3, 10, 4).sims_for_step(3), s.sims_for_step(3));
    }
}
