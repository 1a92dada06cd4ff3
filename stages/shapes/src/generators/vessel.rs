//! Containers (mug bodies, trashcans) as lofts of a profile: a list of rings, each the vessel's
//! outer cross-section at some height moved in or out, between two poles on the axis.

use crate::generators::loft::{loft, Station};
use crate::generators::section::{Outline, Section};
use crate::mesh::TriMesh;

/// A vessel whose outer wall runs straight from `bottom` (y = 0) to `top` (y = `height`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Vessel {
    pub bottom: Section,
    pub top: Section,
    pub height: f64,
    pub outline: Outline,
}

/// One point of a profile, in order from the bottom pole around the wall to the top pole.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ProfilePoint {
    /// A point on the axis at height y (m).
    Pole(f64),
    /// The outer section at height y (clamped to the wall's height range) moved inward by
    /// `inset` m (outward if negative), placed at height y.
    Ring { y: f64, inset: f64 },
}

pub use ProfilePoint::{Pole, Ring};

impl Vessel {
    /// The outer cross-section at height `y` (the wall's end sections above or below it).
    pub fn section_at(&self, y: f64) -> Section {
        self.bottom.lerp(&self.top, (y / self.height).clamp(0.0, 1.0))
    }

    /// The closed surface of `profile`, which must start and end with a pole and run
    /// counter-clockwise in the (radius, height) half-plane for outward-facing triangles.
    pub fn surface(&self, profile: &[ProfilePoint]) -> TriMesh {
        let stations: Vec<Station> = profile
            .iter()
            .map(|p| match *p {
                Pole(y) => Station::Pole([0.0, y, 0.0]),
                Ring { y, inset } => {
                    let s = self.section_at(y).inset(inset);
                    Station::Ring(self.outline.points(&s).iter().map(|q| [q[0], y, q[1]]).collect())
                }
            })
            .collect();
        loft(&stations)
    }

    /// An enclosed cavity: the surface of `profile` with its triangles facing inward, so that
    /// it subtracts its volume from the solid around it.
    pub fn cavity(&self, profile: &[ProfilePoint]) -> TriMesh {
        let mut m = self.surface(profile);
        m.flip();
        m
    }
}
