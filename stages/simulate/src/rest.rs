//! When a simulation ends: the object has stayed slow for long enough (rapier's sleeping is off, so
//! this rule alone decides), or it has fallen over.

use crate::scene::BodyState;

/// The simulation's sleeping rule (the rollouts' rule is `stage_api::RestRule`): at rest once
/// |v| < `speed` and |ω| < `omega` for `steps` consecutive physics steps.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SleepingRule {
    /// m/s
    pub speed: f64,
    /// rad/s
    pub omega: f64,
    pub steps: u32,
}

/// Counts consecutive slow steps.
#[derive(Debug, Clone, Copy)]
pub struct RestDetector {
    rule: SleepingRule,
    slow: u32,
}

impl RestDetector {
    pub fn new(rule: SleepingRule) -> Self {
        RestDetector { rule, slow: 0 }
    }

    /// Feeds the state after a physics step; true once the object is at rest.
    pub fn update(&mut self, s: &BodyState) -> bool {
        if s.speed() < self.rule.speed && s.spin() < self.rule.omega {
            self.slow += 1;
        } else {
            self.slow = 0;
        }
        self.slow >= self.rule.steps
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn state(v: f64, w: f64) -> BodyState {
        BodyState { pos: [0.0; 3], quat: [0.0, 0.0, 0.0, 1.0], linvel: [v, 0.0, 0.0], angvel: [0.0, w, 0.0] }
    }

    #[test]
    fn needs_consecutive_slow_steps() {
        let mut d = RestDetector::new(SleepingRule { speed: 0.01, omega: 0.02, steps: 3 });
        assert!(!d.update(&state(0.005, 0.0)));
        assert!(!d.update(&state(0.005, 0.0)));
        assert!(!d.update(&state(0.005, 0.03)), "spin resets the count");
        assert!(!d.update(&state(0.0, 0.0)));
        assert!(!d.update(&state(0.0, 0.0)));
        assert!(d.update(&state(0.0, 0.0)));
    }
}
