//! One attempt at a simulation: push, step, record, and stop at rest, at a fall or at the time
//! limit.

use crate::geometry::P3;
use crate::impulse::Push;
use crate::object::ScaledObject;
use crate::record::{Frame, YawTracker};
use crate::rest::{RestDetector, SleepingRule};
use crate::scene::{PhysicsConfig, Scene, DT};

/// Settings of a run shared by all simulations of a dataset.
#[derive(Debug, Clone, Copy)]
pub struct RunConfig {
    /// kg/m³
    pub density: f64,
    pub physics: PhysicsConfig,
    pub rest: SleepingRule,
    /// Physics steps between recorded frames.
    pub record_every: u32,
    /// Physics steps after which an object still moving counts as never at rest.
    pub max_steps: u64,
    /// Tilt (rad) beyond which the object has fallen over.
    pub max_tilt: f64,
}

/// A change of velocity applied once, right after a recorded frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Kick {
    pub frame: u32,
    /// m/s, horizontal
    pub dv: P3,
    /// rad/s, about +y
    pub domega: f64,
}

/// A finished simulation.
#[derive(Debug, Clone, PartialEq)]
pub struct Run {
    pub frames: Vec<Frame>,
    /// kg, kg·m², as given to the physics engine.
    pub mass: f64,
    pub inertia_yy: f64,
    /// N·s
    pub impulse: P3,
    /// World point of the impulse (m).
    pub contact: P3,
}

#[derive(Debug, Clone, PartialEq)]
pub enum Outcome {
    Done(Run),
    FellOver,
    NeverAtRest,
}

/// The outcome and the physics steps it took.
#[derive(Debug, Clone, PartialEq)]
pub struct Attempt {
    pub outcome: Outcome,
    pub steps: u64,
}

/// Simulates `obj` after `push`, with an optional kick.
pub fn run(obj: &ScaledObject, push: &Push, kick: Option<Kick>, cfg: &RunConfig) -> Attempt {
    let mut scene = Scene::new(obj, cfg.density, &cfg.physics);
    let (mass, inertia_yy) = scene.mass_and_inertia_yy();
    let impulse = push.impulse(mass);
    let contact = [push.point[0], -obj.min_y, push.point[2]];
    scene.apply_impulse_at(impulse, contact);

    let s0 = scene.state();
    let mut yaw = YawTracker::new(&s0);
    let mut frames = vec![Frame::new(0, 0, DT, 0.0, &s0)];
    let mut rest = RestDetector::new(cfg.rest);
    let every = cfg.record_every as u64;
    loop {
        scene.step();
        let step = scene.steps;
        let s = scene.state();
        let theta = yaw.update(&s);
        if s.tilt() > cfg.max_tilt {
            return Attempt { outcome: Outcome::FellOver, steps: step };
        }
        let at_rest = rest.update(&s);
        if step.is_multiple_of(every) {
            let k = (step / every) as u32;
            frames.push(Frame::new(k, step, DT, theta, &s));
            if let Some(kick) = kick.filter(|k2| k2.frame == k && !at_rest) {
                scene.add_velocity(kick.dv, [0.0, kick.domega, 0.0]);
            }
        }
        if at_rest {
            if !step.is_multiple_of(every) {
                frames.push(Frame::new(frames.len() as u32, step, DT, theta, &s));
            }
            let run = Run { frames, mass, inertia_yy, impulse, contact };
            return Attempt { outcome: Outcome::Done(run), steps: step };
        }
        if step >= cfg.max_steps {
            return Attempt { outcome: Outcome::NeverAtRest, steps: step };
        }
    }
}
