//! The Mugs family: hollow, open-topped, tapered bodies with a thick base and a swept-tube
//! handle that stays clear of the ground.

use std::f64::consts::PI;

use rand::Rng;
use serde::{Deserialize, Serialize};
use stage_api::params::{check_interval, ParamError};

use crate::generators::draw::within;
use crate::generators::section::{Outline, Section};
use crate::generators::tube::planar_tube;
use crate::generators::vessel::{Pole, ProfilePoint, Ring, Vessel};
use crate::mesh::TriMesh;
use crate::stability::MAX_ASPECT;

/// The lowest point of a handle stays this far above the ground (m).
pub const HANDLE_CLEARANCE: f64 = 0.02;
/// Extra clearance drawn handles keep, so the bound holds strictly (m).
const CLEARANCE_MARGIN: f64 = 0.003;
/// Gap between the top of the handle and the rim (m).
const RIM_MARGIN: f64 = 0.006;
/// Smallest half of the vertical distance between the handle's two attachments (m).
const MIN_HALF_SPAN: f64 = 0.01;

/// Ranges the mugs are drawn from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct MugRanges {
    /// Outer radius at the rim, m. Default [0.035, 0.055].
    pub radius: [f64; 2],
    /// Outer radius at the bottom over that at the rim (below 1: narrower at the bottom).
    /// Default [0.75, 1.0].
    pub taper: [f64; 2],
    /// Height, m. Default [0.08, 0.13].
    pub height: [f64; 2],
    /// Wall thickness, m. Default [0.003, 0.006].
    pub wall: [f64; 2],
    /// Base thickness, m. Default [0.006, 0.012].
    pub base: [f64; 2],
    /// Half-width of the handle tube across the handle's plane, m. Default [0.005, 0.0075].
    pub handle_width: [f64; 2],
    /// Half-thickness of the tube in the handle's plane over its half-width. Default [0.6, 1.0].
    pub handle_flatness: [f64; 2],
    /// How far the handle's centreline reaches out from the wall, m. Default [0.018, 0.035].
    pub handle_reach: [f64; 2],
    /// Vertical distance between the handle's attachments, as a fraction of the height.
    /// Default [0.45, 0.75].
    pub handle_span: [f64; 2],
    /// Height of the handle's middle, as a fraction of the height. Default [0.45, 0.6].
    pub handle_centre: [f64; 2],
}

impl Default for MugRanges {
    fn default() -> Self {
        MugRanges {
            radius: [0.035, 0.055],
            taper: [0.75, 1.0],
            height: [0.08, 0.13],
            wall: [0.003, 0.006],
            base: [0.006, 0.012],
            handle_width: [0.005, 0.0075],
            handle_flatness: [0.6, 1.0],
            handle_reach: [0.018, 0.035],
            handle_span: [0.45, 0.75],
            handle_centre: [0.45, 0.6],
        }
    }
}

/// A handle: an elliptical tube bent in the x–y plane on the +x side of the body.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HandleSpec {
    /// Half-width across the handle's plane (along z), m.
    pub half_width: f64,
    /// Half-thickness in the handle's plane, m.
    pub half_thickness: f64,
    /// How far the centreline reaches beyond the wall, m.
    pub reach: f64,
    /// Heights of the centreline at the lower and upper attachment, m.
    pub bottom: f64,
    pub top: f64,
    /// How deep the flat end caps sit inside the wall, so no gap shows (m).
    pub sink: f64,
}

/// One drawn mug.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MugSpec {
    /// Outer radius at the rim and at the bottom, m.
    pub rim_radius: f64,
    pub bottom_radius: f64,
    pub height: f64,
    pub wall: f64,
    pub base: f64,
    pub handle: Option<HandleSpec>,
}

impl MugRanges {
    pub fn validate(&self, key: &str) -> Result<(), ParamError> {
        let k = |f: &str| format!("{key}.{f}");
        check_interval(&k("radius"), self.radius, 0.01, 0.5)?;
        check_interval(&k("taper"), self.taper, 0.5, 1.5)?;
        check_interval(&k("height"), self.height, 0.03, 1.0)?;
        check_interval(&k("wall"), self.wall, 0.001, 0.05)?;
        check_interval(&k("base"), self.base, 0.001, 0.1)?;
        check_interval(&k("handle_width"), self.handle_width, 0.001, 0.05)?;
        check_interval(&k("handle_flatness"), self.handle_flatness, 0.3, 1.0)?;
        check_interval(&k("handle_reach"), self.handle_reach, 0.005, 0.2)?;
        check_interval(&k("handle_span"), self.handle_span, 0.1, 0.95)?;
        check_interval(&k("handle_centre"), self.handle_centre, 0.2, 0.8)?;
        let invalid = |f: &str, reason: String| Err(ParamError::Invalid { key: k(f), reason });
        // Each check uses the most favourable end of the ranges: a range is refused only if no
        // mug drawn from it could be built and stand.
        if self.wall[0] >= 0.5 * self.radius[1] * self.taper[1].min(1.0) {
            return invalid("wall", "the thinnest wall leaves no inside even in the widest mug".into());
        }
        if self.base[0] >= 0.5 * self.height[1] {
            return invalid("base", "the thinnest base fills half of even the tallest mug".into());
        }
        let tube = self.handle_width[0] * self.handle_flatness[0];
        let room = self.height[1] - RIM_MARGIN - HANDLE_CLEARANCE - CLEARANCE_MARGIN - 2.0 * tube;
        if room < 2.0 * MIN_HALF_SPAN.max(1.2 * tube) {
            return invalid("height", format!("even the tallest mug has no room for a handle {HANDLE_CLEARANCE} m above the ground"));
        }
        let widest_base = 2.0 * self.radius[1] * self.taper[1];
        if self.height[0] / widest_base > MAX_ASPECT {
            return invalid("height", format!("even the squattest mug is more than {MAX_ASPECT} times as tall as wide"));
        }
        Ok(())
    }

    /// Draws a mug, or `None` if this draw's handle does not fit (the caller draws again).
    pub fn draw<R: Rng>(&self, rng: &mut R) -> Option<MugSpec> {
        let rim_radius = within(rng, self.radius);
        let bottom_radius = rim_radius * within(rng, self.taper);
        let height = within(rng, self.height);
        let wall = within(rng, self.wall);
        let base = within(rng, self.base);
        let half_width = within(rng, self.handle_width);
        let half_thickness = half_width * within(rng, self.handle_flatness);
        let reach = within(rng, self.handle_reach);
        let span = within(rng, self.handle_span);
        let centre = within(rng, self.handle_centre);

        // Vertical placement: the tube's lowest point keeps the clearance, its top the rim margin.
        let low = HANDLE_CLEARANCE + CLEARANCE_MARGIN + half_thickness;
        let high = height - RIM_MARGIN - half_thickness;
        let half_span = (0.5 * span * height).min(0.5 * (high - low));
        if half_span < MIN_HALF_SPAN.max(1.2 * half_thickness) {
            return None;
        }
        // max/min rather than clamp: the bounds may cross by a rounding error when the span fills the room.
        let middle = (centre * height).max(low + half_span).min(high - half_span);
        // The centreline is a half-ellipse with semi-axes (reach, half_span); its radius of
        // curvature (reach²/half_span at the ends, half_span²/reach at the apex) must exceed the
        // tube's half-thickness or the tube would fold into itself.
        let reach_lo = (1.2 * half_thickness * half_span).sqrt().max(1.5 * half_thickness);
        let reach_hi = half_span * half_span / (1.2 * half_thickness);
        if reach_lo > reach_hi {
            return None;
        }
        let reach = reach.clamp(reach_lo, reach_hi);
        // The flat end caps sit inside the wall: deep enough that the wall's curvature and slope
        // hide their edges, shallow enough not to break through to the inside.
        let slope = ((rim_radius - bottom_radius) / height).abs();
        let sink = slope * half_thickness + half_width * half_width / (2.0 * (bottom_radius.min(rim_radius) - wall)) + 3e-4;
        if sink > wall - slope * half_thickness - 5e-4 || bottom_radius <= 2.0 * wall {
            return None;
        }
        let handle = HandleSpec { half_width, half_thickness, reach, bottom: middle - half_span, top: middle + half_span, sink };
        Some(MugSpec { rim_radius, bottom_radius, height, wall, base, handle: Some(handle) })
    }
}

impl MugSpec {
    pub fn describe(&self) -> String {
        let mut s = format!(
            "mug rim_radius={:.4} bottom_radius={:.4} height={:.4} wall={:.4} base={:.4}",
            self.rim_radius, self.bottom_radius, self.height, self.wall, self.base
        );
        if let Some(h) = &self.handle {
            s += &format!(
                " handle reach={:.4} from={:.4} to={:.4} half_width={:.4} half_thickness={:.4}",
                h.reach, h.bottom, h.top, h.half_width, h.half_thickness
            );
        }
        s
    }

    /// Outer radius of the body at height `y`.
    pub fn radius_at(&self, y: f64) -> f64 {
        self.bottom_radius + (self.rim_radius - self.bottom_radius) * (y / self.height)
    }

    /// The body's profile: bevelled bottom edge, outer wall, flat rim, inner wall, floor.
    fn profile(&self) -> Vec<ProfilePoint> {
        let bevel = 0.3 * self.wall;
        vec![
            Pole(0.0),
            Ring { y: 0.0, inset: bevel },
            Ring { y: bevel, inset: 0.0 },
            Ring { y: self.height, inset: 0.0 },
            Ring { y: self.height, inset: self.wall },
            Ring { y: self.base, inset: self.wall },
            Pole(self.base),
        ]
    }
}

/// The mug's surface: the body (one closed surface) plus, if it has one, the handle (a second
/// closed surface whose capped ends sit just inside the wall).
pub fn mug(spec: &MugSpec, segments: usize) -> TriMesh {
    let vessel = Vessel {
        bottom: Section::circle(spec.bottom_radius),
        top: Section::circle(spec.rim_radius),
        height: spec.height,
        outline: Outline::round(segments),
    };
    let mut mesh = vessel.surface(&spec.profile());
    if let Some(h) = &spec.handle {
        let (middle, half_span) = (0.5 * (h.top + h.bottom), 0.5 * (h.top - h.bottom));
        let steps = 24;
        let path: Vec<[f64; 2]> = (0..=steps)
            .map(|i| {
                let t = i as f64 / steps as f64;
                let y = middle + half_span * (PI * t).cos();
                // Following the (possibly tapered) wall keeps both ends equally deep in it.
                [spec.radius_at(y) - h.sink + h.reach * (PI * t).sin(), y]
            })
            .collect();
        mesh.append(&planar_tube(&path, h.half_thickness, h.half_width, (segments / 3).max(12)));
    }
    mesh
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mass::solid_of;
    use crate::stability::{tipping_angle, MIN_TIPPING_ANGLE};
    use crate::topology::edge_report;
    use rand::SeedableRng;
    use std::f64::consts::PI;

    fn rel(a: f64, b: f64) -> f64 {
        (a - b).abs() / b.abs()
    }

    #[test]
    fn straight_body_without_handle_matches_the_hollow_cylinder_within_one_percent() {
        let (r_out, h, wall, base) = (0.05, 0.1, 0.004, 0.008);
        let spec = MugSpec { rim_radius: r_out, bottom_radius: r_out, height: h, wall, base, handle: None };
        let m = mug(&spec, 64);
        assert!(edge_report(&m).is_closed());
        let s = solid_of(&m);
        // Outer cylinder minus the inside (radius r_out − wall, from the base up).
        let r_in = r_out - wall;
        let (v_out, v_in) = (PI * r_out * r_out * h, PI * r_in * r_in * (h - base));
        let v = v_out - v_in;
        let y_com = (v_out * h / 2.0 - v_in * (h + base) / 2.0) / v;
        let syy_origin = PI * r_out * r_out * h.powi(3) / 3.0 - PI * r_in * r_in * (h.powi(3) - base.powi(3)) / 3.0;
        let syy = syy_origin - v * y_com * y_com;
        let sxx = PI * r_out.powi(4) * h / 4.0 - PI * r_in.powi(4) * (h - base) / 4.0;
        let errors = [
            rel(s.volume, v),
            rel(s.centre_of_mass[1], y_com),
            rel(s.second_moments[0][0], sxx),
            rel(s.second_moments[2][2], sxx),
            rel(s.second_moments[1][1], syy),
        ];
        eprintln!("hollow cylinder relative errors (64 segments, bevelled foot): {errors:?}");
        assert!(errors.iter().all(|&e| e < 0.01), "{errors:?}");
    }

    #[test]
    fn handles_clear_the_ground_and_mugs_stand_and_close() {
        let ranges = MugRanges::default();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        let mut built = 0;
        while built < 60 {
            let Some(spec) = ranges.draw(&mut rng) else { continue };
            let body = mug(&MugSpec { handle: None, ..spec }, 48);
            let m = mug(&spec, 48);
            let handle_low = m.vertices[body.vertices.len()..].iter().map(|v| v[1]).fold(f64::INFINITY, f64::min);
            assert!(handle_low > HANDLE_CLEARANCE, "handle reaches down to {handle_low} m: {spec:?}");
            let top = m.vertices[body.vertices.len()..].iter().map(|v| v[1]).fold(f64::NEG_INFINITY, f64::max);
            assert!(top < spec.height, "handle above the rim: {spec:?}");
            let reach = m.vertices.iter().map(|v| v[0]).fold(f64::NEG_INFINITY, f64::max);
            assert!(reach > spec.rim_radius.max(spec.bottom_radius) + 0.01, "the handle sticks out");
            assert!(edge_report(&m).is_closed());
            let s = solid_of(&m);
            assert!(s.volume > solid_of(&body).volume, "the handle adds volume");
            assert!(tipping_angle(&m, s.centre_of_mass) > MIN_TIPPING_ANGLE);
            built += 1;
        }
    }

    #[test]
    fn handles_are_attached_and_their_overlap_with_the_wall_is_negligible() {
        // The handle's end caps sit inside the wall, so the exact sum counts that sliver twice.
        // Estimate the sliver by sampling the part of the handle's box next to the wall, with the
        // body's inside tested analytically.
        use crate::mesh::TriMesh;
        use crate::winding::winding_number;
        use rand::Rng;
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(8);
        let mut checked = 0;
        while checked < 4 {
            let Some(spec) = MugRanges::default().draw(&mut rng) else { continue };
            let body = mug(&MugSpec { handle: None, ..spec }, 48);
            let m = mug(&spec, 48);
            let (nv, nt) = (body.vertices.len(), body.triangles.len());
            let handle = TriMesh::new(m.vertices[nv..].to_vec(), m.triangles[nt..].iter().map(|t| t.map(|i| i - nv as u32)).collect());
            let in_body = |p: [f64; 3]| {
                let r = p[0].hypot(p[2]);
                let outer = spec.radius_at(p[1]);
                (0.0..=spec.height).contains(&p[1]) && r <= outer && !(p[1] > spec.base && r < outer - spec.wall)
            };
            let b = handle.aabb();
            let hi_x = spec.rim_radius.max(spec.bottom_radius) + 1e-3;
            let region = [b.min, [hi_x, b.max[1], b.max[2]]];
            let size: [f64; 3] = std::array::from_fn(|k| region[1][k] - region[0][k]);
            let n = 6000;
            let mut both = 0;
            for _ in 0..n {
                let p: [f64; 3] = std::array::from_fn(|k| region[0][k] + size[k] * rng.random::<f64>());
                if in_body(p) && winding_number(&handle, p) > 0.5 {
                    both += 1;
                }
            }
            let overlap = both as f64 / n as f64 * size[0] * size[1] * size[2];
            let total = solid_of(&m).volume;
            eprintln!("handle/wall overlap ≈ {:.2e} m³ = {:.3} % of {total:.3e} m³", overlap, 100.0 * overlap / total);
            assert!(both > 0, "the handle's ends reach into the wall");
            assert!(overlap < 0.005 * total, "overlap {overlap} of {total}");
            checked += 1;
        }
    }
}
