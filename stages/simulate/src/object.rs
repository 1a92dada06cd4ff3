//! An object ready to simulate: its footprint found once, and its per-axis scaled version for one
//! simulation (mesh and mass properties alike).

use rapier3d::parry::shape::ConvexPolyhedron;
use rapier3d::prelude::Vector;
use stage_api::MassProperties;

use crate::error::SimError;
use crate::footprint::{FootKind, FootShape, Footprint};
use crate::geometry::{points_above, P3};
use crate::scene::LIFT;
use crate::shapes::ShapeRecord;

/// A shape object with its unit-scale footprint and the convex hull of the rest of it.
#[derive(Clone)]
pub struct Prepared {
    pub obj: ShapeRecord,
    pub footprint: Footprint,
    /// Hull of the part of the mesh at least `LIFT / min_scale` above its bottom (unit scale),
    /// so that at any y scale ≥ `min_scale` it stays ≥ `LIFT` clear of the ground while upright.
    /// Hulls commute with per-axis scaling, so each simulation only scales it.
    rest: Option<ConvexPolyhedron>,
}

impl std::fmt::Debug for Prepared {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Prepared").field("obj", &self.obj.id).field("footprint", &self.footprint).finish()
    }
}

impl Prepared {
    /// Fails, naming the object, if it cannot stand upright on the plane. `min_scale` is the
    /// smallest y scale factor it will be simulated at.
    pub fn new(obj: ShapeRecord, min_scale: f64) -> Result<Prepared, SimError> {
        let footprint =
            Footprint::detect(&obj.vertices, obj.mass.volume).map_err(|reason| SimError::CannotStand { object: obj.id.clone(), reason })?;
        // A box is one native cuboid at full height whatever its scale; anything else may need
        // the hull (a plain cylinder only once scaling makes it elliptic).
        let rest = if footprint.prism && footprint.kind == FootKind::Rect { None } else { rest_hull(&obj, &footprint, min_scale) };
        Ok(Prepared { obj, footprint, rest })
    }

    /// The object scaled by `s` along x, y, z (about its centre of mass).
    pub fn scaled(&self, s: [f64; 3]) -> ScaledObject<'_> {
        ScaledObject {
            id: &self.obj.id,
            scale: s,
            mass: self.obj.mass.scaled(s),
            vertices: self.obj.vertices.iter().map(|v| [v[0] * s[0], v[1] * s[1], v[2] * s[2]]).collect(),
            triangles: &self.obj.triangles,
            foot: self.footprint.scaled_shape(s),
            rest: self.rest.as_ref(),
            prism: self.footprint.prism,
            min_y: self.footprint.min_y * s[1],
            max_y: self.footprint.max_y * s[1],
        }
    }
}

fn rest_hull(obj: &ShapeRecord, footprint: &Footprint, min_scale: f64) -> Option<ConvexPolyhedron> {
    let y0 = footprint.min_y + LIFT / min_scale;
    let pts: Vec<Vector> =
        points_above(&obj.vertices, &obj.triangles, y0).into_iter().map(|p| Vector::new(p[0] as f32, p[1] as f32, p[2] as f32)).collect();
    if pts.len() < 4 {
        return None;
    }
    let full = ConvexPolyhedron::from_convex_hull(&pts)?;
    if full.points().len() <= REST_VERTICES {
        return Some(full);
    }
    // The rest only meets the ground once the object tips, so a coarser hull does: the support
    // points of the full hull in evenly spread directions (a Fibonacci sphere), which keep it
    // inside the full hull and so above the lift. The broad phase bounds it every step.
    let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
    let mut support: Vec<usize> = (0..REST_DIRECTIONS)
        .map(|k| {
            let y = 1.0 - 2.0 * (k as f64 + 0.5) / REST_DIRECTIONS as f64;
            let (r, a) = ((1.0 - y * y).sqrt(), golden * k as f64);
            let d = Vector::new((r * a.cos()) as f32, y as f32, (r * a.sin()) as f32);
            let dots = full.points().iter().map(|p| p.dot(d));
            dots.enumerate().fold((0, f32::MIN), |best, (i, v)| if v > best.1 { (i, v) } else { best }).0
        })
        .collect();
    support.sort_unstable();
    support.dedup();
    let coarse: Vec<Vector> = support.iter().map(|&i| full.points()[i]).collect();
    ConvexPolyhedron::from_convex_hull(&coarse).or(Some(full))
}

/// Rest hulls with more vertices than this are coarsened ...
const REST_VERTICES: usize = 64;
/// ... to the support points in this many directions.
const REST_DIRECTIONS: usize = 96;

/// One simulation's instance of an object.
#[derive(Debug, Clone)]
pub struct ScaledObject<'a> {
    pub id: &'a str,
    pub scale: [f64; 3],
    /// At density 1.
    pub mass: MassProperties,
    pub vertices: Vec<P3>,
    pub triangles: &'a [[u32; 3]],
    pub foot: FootShape,
    /// Unit-scale hull of the rest of the shape (see `Prepared`), to be scaled by `scale`.
    pub rest: Option<&'a ConvexPolyhedron>,
    pub prism: bool,
    pub min_y: f64,
    pub max_y: f64,
}
