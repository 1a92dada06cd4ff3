//! The Trashcans family: round or rounded-rectangular bins, straight or tapered, open, with a
//! rolled rim, or with a lid (closed, or with an opening), some standing on a foot ring.

use rand::Rng;
use serde::{Deserialize, Serialize};
use stage_api::params::{check_interval, check_range, ParamError};

use crate::generators::draw::{chance, within};
use crate::generators::section::{Outline, Section};
use crate::generators::vessel::{Pole, ProfilePoint, Ring, Vessel};
use crate::mesh::TriMesh;
use crate::stability::MAX_ASPECT;

/// Ranges and probabilities the trashcans are drawn from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TrashcanRanges {
    /// Probability of a round cross-section (else a rounded rectangle). Default 0.5.
    pub round_probability: f64,
    /// Outer radius at the top (round), or half-width along x (rectangular), m.
    /// Default [0.12, 0.22].
    pub radius: [f64; 2],
    /// Rectangular: half-depth (z) over half-width (x). Default [0.55, 1.0].
    pub depth: [f64; 2],
    /// Rectangular: corner radius over the smaller half extent. Default [0.15, 0.5].
    pub corner: [f64; 2],
    /// Height of the wall, m (a lid adds its thickness). Default [0.28, 0.6].
    pub height: [f64; 2],
    /// Probability of a tapered wall (else straight). Default 0.5.
    pub taper_probability: f64,
    /// Tapered: bottom size over top size. Default [0.7, 0.92].
    pub taper: [f64; 2],
    /// Wall thickness, m. Default [0.003, 0.01].
    pub wall: [f64; 2],
    /// Base thickness, m. Default [0.005, 0.02].
    pub base: [f64; 2],
    /// Probability of a lid; half of the lids are closed, half have an opening. Default 0.35.
    pub lid_probability: f64,
    /// Lid thickness, m. Default [0.012, 0.04].
    pub lid_thickness: [f64; 2],
    /// How far the lid reaches beyond the wall, m. Default [0.002, 0.012].
    pub lid_overhang: [f64; 2],
    /// Size of a lid's opening over the inside's size. Default [0.35, 0.7].
    pub lid_opening: [f64; 2],
    /// Probability of a rolled rim on a can without a lid. Default 0.4.
    pub rim_probability: f64,
    /// How far the rim sticks out, m. Default [0.005, 0.015].
    pub rim_width: [f64; 2],
    /// Rim height, m. Default [0.01, 0.03].
    pub rim_height: [f64; 2],
    /// Probability of a foot ring (a recessed bottom). Default 0.3.
    pub foot_probability: f64,
    /// Depth of the recess under the bottom, m. Default [0.005, 0.02].
    pub foot_height: [f64; 2],
    /// Width of the ring the can stands on, m. Default [0.01, 0.03].
    pub foot_width: [f64; 2],
}

impl Default for TrashcanRanges {
    fn default() -> Self {
        TrashcanRanges {
            round_probability: 0.5,
            radius: [0.12, 0.22],
            depth: [0.55, 1.0],
            corner: [0.15, 0.5],
            height: [0.28, 0.6],
            taper_probability: 0.5,
            taper: [0.7, 0.92],
            wall: [0.003, 0.01],
            base: [0.005, 0.02],
            lid_probability: 0.35,
            lid_thickness: [0.012, 0.04],
            lid_overhang: [0.002, 0.012],
            lid_opening: [0.35, 0.7],
            rim_probability: 0.4,
            rim_width: [0.005, 0.015],
            rim_height: [0.01, 0.03],
            foot_probability: 0.3,
            foot_height: [0.005, 0.02],
            foot_width: [0.01, 0.03],
        }
    }
}

/// How a trashcan ends at the top.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Top {
    Open,
    /// A band around the top, `width` m proud of the wall and `height` m tall.
    Rim {
        width: f64,
        height: f64,
    },
    /// A lid over a closed cavity.
    ClosedLid {
        thickness: f64,
        overhang: f64,
    },
    /// A lid with a central opening, inset `opening_inset` m from the outer wall.
    LidWithOpening {
        thickness: f64,
        overhang: f64,
        opening_inset: f64,
    },
}

/// A recessed bottom: the can stands on a ring `width` m wide, the rest `height` m up.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Foot {
    pub height: f64,
    pub width: f64,
}

/// One drawn trashcan.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrashcanSpec {
    pub round: bool,
    /// Outer cross-sections at the bottom and top of the wall.
    pub bottom: Section,
    pub top: Section,
    pub height: f64,
    pub wall: f64,
    pub base: f64,
    pub foot: Option<Foot>,
    pub lid: Top,
}

impl TrashcanRanges {
    pub fn validate(&self, key: &str) -> Result<(), ParamError> {
        let k = |f: &str| format!("{key}.{f}");
        for (name, p) in [
            ("round_probability", self.round_probability),
            ("taper_probability", self.taper_probability),
            ("lid_probability", self.lid_probability),
            ("rim_probability", self.rim_probability),
            ("foot_probability", self.foot_probability),
        ] {
            check_range(&k(name), p, 0.0, 1.0)?;
        }
        check_interval(&k("radius"), self.radius, 0.02, 2.0)?;
        check_interval(&k("depth"), self.depth, 0.2, 1.0)?;
        check_interval(&k("corner"), self.corner, 0.05, 1.0)?;
        check_interval(&k("height"), self.height, 0.05, 4.0)?;
        check_interval(&k("taper"), self.taper, 0.4, 1.0)?;
        check_interval(&k("wall"), self.wall, 0.0005, 0.1)?;
        check_interval(&k("base"), self.base, 0.0005, 0.2)?;
        check_interval(&k("lid_thickness"), self.lid_thickness, 0.001, 0.2)?;
        check_interval(&k("lid_overhang"), self.lid_overhang, 0.0005, 0.1)?;
        check_interval(&k("lid_opening"), self.lid_opening, 0.05, 0.95)?;
        check_interval(&k("rim_width"), self.rim_width, 0.0005, 0.1)?;
        check_interval(&k("rim_height"), self.rim_height, 0.001, 0.2)?;
        check_interval(&k("foot_height"), self.foot_height, 0.0005, 0.1)?;
        check_interval(&k("foot_width"), self.foot_width, 0.0005, 0.2)?;
        let invalid = |f: &str, reason: String| Err(ParamError::Invalid { key: k(f), reason });
        // Most favourable ends of the ranges: refuse only what no draw could build.
        let widest = if self.round_probability > 0.0 { self.radius[1] } else { self.radius[1] * self.depth[1] };
        let foot = if self.foot_probability < 1.0 { 0.0 } else { self.foot_width[0] };
        if 2.0 * (self.wall[0] + foot) >= widest {
            return invalid("wall", "the thinnest wall (and foot ring) leaves no inside even in the widest can".into());
        }
        if self.base[0] + if self.foot_probability < 1.0 { 0.0 } else { self.foot_height[0] } >= 0.5 * self.height[1] {
            return invalid("base", "the thinnest base fills half of even the tallest can".into());
        }
        if self.height[0] / (2.0 * widest) > MAX_ASPECT {
            return invalid("height", format!("even the squattest can is more than {MAX_ASPECT} times as tall as wide"));
        }
        Ok(())
    }

    /// Draws a trashcan, or `None` if this draw's parts do not fit together.
    pub fn draw<R: Rng>(&self, rng: &mut R) -> Option<TrashcanSpec> {
        let round = chance(rng, self.round_probability);
        let size = within(rng, self.radius);
        let top = if round {
            Section::circle(size)
        } else {
            let hz = size * within(rng, self.depth);
            Section::rounded_rect(size, hz, within(rng, self.corner) * hz)
        };
        let bottom = if chance(rng, self.taper_probability) { top.scaled(within(rng, self.taper)) } else { top };
        let height = within(rng, self.height);
        let wall = within(rng, self.wall);
        let base = within(rng, self.base);
        let foot =
            chance(rng, self.foot_probability).then(|| Foot { height: within(rng, self.foot_height), width: within(rng, self.foot_width) });
        let lid = if chance(rng, self.lid_probability) {
            let thickness = within(rng, self.lid_thickness);
            let overhang = within(rng, self.lid_overhang);
            if chance(rng, 0.5) {
                Top::ClosedLid { thickness, overhang }
            } else {
                let inside = top.half_min() - wall;
                let opening_inset = top.half_min() - within(rng, self.lid_opening) * inside;
                Top::LidWithOpening { thickness, overhang, opening_inset }
            }
        } else if chance(rng, self.rim_probability) {
            Top::Rim { width: within(rng, self.rim_width), height: within(rng, self.rim_height) }
        } else {
            Top::Open
        };
        let spec = TrashcanSpec { round, bottom, top, height, wall, base, foot, lid };
        spec.fits().then_some(spec)
    }
}

impl TrashcanSpec {
    /// Whether the parts leave room for each other (a positive inside, a floor below the top).
    fn fits(&self) -> bool {
        let foot = self.foot.map(|f| (f.width, f.height)).unwrap_or((0.0, 0.0));
        let rim = match self.lid {
            Top::Rim { height, .. } => height,
            _ => 0.0,
        };
        self.bottom.half_min() > 2.0 * (self.wall + foot.0) && self.floor() + rim < 0.8 * self.height
    }

    /// Height of the inside's floor.
    pub fn floor(&self) -> f64 {
        self.base + self.foot.map(|f| f.height).unwrap_or(0.0)
    }

    pub fn describe(&self) -> String {
        let shape = if self.round {
            format!("round radius={:.4}", self.top.hx)
        } else {
            format!("rectangular half_x={:.4} half_z={:.4} corner={:.4}", self.top.hx, self.top.hz, self.top.corner)
        };
        let taper = self.bottom.hx / self.top.hx;
        let mut s = format!("trashcan {shape} taper={taper:.3} height={:.4} wall={:.4} base={:.4}", self.height, self.wall, self.base);
        if let Some(f) = self.foot {
            s += &format!(" foot height={:.4} width={:.4}", f.height, f.width);
        }
        s += &match self.lid {
            Top::Open => " open".to_string(),
            Top::Rim { width, height } => format!(" rim width={width:.4} height={height:.4}"),
            Top::ClosedLid { thickness, overhang } => format!(" closed_lid thickness={thickness:.4} overhang={overhang:.4}"),
            Top::LidWithOpening { thickness, overhang, opening_inset } => {
                format!(" lid_with_opening thickness={thickness:.4} overhang={overhang:.4} opening_inset={opening_inset:.4}")
            }
        };
        s
    }

    /// The outer profile from the bottom pole to the top pole, and the profile of an enclosed
    /// cavity if the lid closes the can.
    fn profiles(&self) -> (Vec<ProfilePoint>, Option<Vec<ProfilePoint>>) {
        let (h, w, floor) = (self.height, self.wall, self.floor());
        let mut p = Vec::new();
        match self.foot {
            None => p.extend([Pole(0.0), Ring { y: 0.0, inset: 0.0 }]),
            Some(f) => p.extend([
                Pole(f.height),
                Ring { y: f.height, inset: f.width },
                Ring { y: 0.0, inset: f.width },
                Ring { y: 0.0, inset: 0.0 },
            ]),
        }
        let inside_down = [Ring { y: h, inset: w }, Ring { y: floor, inset: w }, Pole(floor)];
        let mut cavity = None;
        match self.lid {
            Top::Open => {
                p.push(Ring { y: h, inset: 0.0 });
                p.extend(inside_down);
            }
            Top::Rim { width, height } => {
                p.extend([Ring { y: h - height, inset: 0.0 }, Ring { y: h - height, inset: -width }, Ring { y: h, inset: -width }]);
                p.extend(inside_down);
            }
            Top::ClosedLid { thickness, overhang } => {
                p.extend([
                    Ring { y: h, inset: 0.0 },
                    Ring { y: h, inset: -overhang },
                    Ring { y: h + thickness, inset: -overhang },
                    Pole(h + thickness),
                ]);
                cavity = Some(vec![Pole(floor), Ring { y: floor, inset: w }, Ring { y: h, inset: w }, Pole(h)]);
            }
            Top::LidWithOpening { thickness, overhang, opening_inset } => {
                p.extend([
                    Ring { y: h, inset: 0.0 },
                    Ring { y: h, inset: -overhang },
                    Ring { y: h + thickness, inset: -overhang },
                    Ring { y: h + thickness, inset: opening_inset },
                    Ring { y: h, inset: opening_inset },
                ]);
                p.extend(inside_down);
            }
        }
        (p, cavity)
    }
}

/// The trashcan's surface: one closed surface, plus an inward-facing cavity under a closed lid.
pub fn trashcan(spec: &TrashcanSpec, segments: usize) -> TriMesh {
    let outline = if spec.round { Outline::round(segments) } else { Outline::rectangular(segments) };
    let vessel = Vessel { bottom: spec.bottom, top: spec.top, height: spec.height, outline };
    let (outer, cavity) = spec.profiles();
    let mut mesh = vessel.surface(&outer);
    if let Some(c) = cavity {
        mesh.append(&vessel.cavity(&c));
    }
    mesh
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mass::solid_of;
    use crate::topology::edge_report;
    use rand::SeedableRng;

    #[test]
    fn every_variant_is_closed_with_positive_volume() {
        let ranges = TrashcanRanges::default();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(2);
        let mut seen = std::collections::BTreeSet::new();
        let mut built = 0;
        while built < 120 {
            let Some(spec) = ranges.draw(&mut rng) else { continue };
            let m = trashcan(&spec, 48);
            let r = edge_report(&m);
            assert!(r.is_closed(), "{r:?} for {}", spec.describe());
            let v = solid_of(&m).volume;
            let outer = spec.top.hx * spec.top.hz * 4.0 * spec.height;
            assert!(v > 0.0 && v < 0.5 * outer, "a hollow can: {v} for {}", spec.describe());
            let top = match spec.lid {
                Top::Open => "open",
                Top::Rim { .. } => "rim",
                Top::ClosedLid { .. } => "closed",
                Top::LidWithOpening { .. } => "opening",
            };
            seen.insert((spec.round, top, spec.foot.is_some(), spec.bottom != spec.top));
            built += 1;
        }
        assert!(seen.len() >= 20, "variants drawn: {seen:?}");
    }

    #[test]
    fn a_closed_lid_encloses_a_cavity() {
        let top = Section::circle(0.15);
        let base = TrashcanSpec { round: true, bottom: top, top, height: 0.4, wall: 0.005, base: 0.01, foot: None, lid: Top::Open };
        let open = solid_of(&trashcan(&base, 48)).volume;
        let lid = Top::ClosedLid { thickness: 0.02, overhang: 0.01 };
        let closed = trashcan(&TrashcanSpec { lid, ..base }, 48);
        let v = solid_of(&closed).volume;
        // The lid adds a disc of radius 0.16 m and 2 cm, minus nothing: the cavity stays empty.
        let disc = std::f64::consts::PI * 0.16f64.powi(2) * 0.02 * 0.9972;
        assert!((v - open - disc).abs() < 0.01 * disc, "{v} {open} {disc}");
    }
}
