//! Procedural shape families: seeded draws of closed, outward-facing triangle meshes standing
//! on y = 0.

pub mod cuboid;
pub mod cylinder;
pub mod draw;
pub mod loft;
pub mod mug;
pub mod section;
pub mod trashcan;
pub mod tube;
pub mod vessel;

use crate::error::ShapeError;
use crate::mass::solid_of;
use crate::mesh::TriMesh;
use crate::params::{Family, ShapesParams};
use crate::stability::{tipping_angle, MIN_TIPPING_ANGLE};

/// Draws per object before giving up on finding one that fits together and stands.
pub const MAX_ATTEMPTS: usize = 1000;

/// A generated mesh and a line describing how it was made.
#[derive(Debug, Clone)]
pub struct Generated {
    pub mesh: TriMesh,
    pub source: String,
}

/// Object `index` of a procedural family, drawn from its own random stream so objects do not
/// depend on each other or on the order they are made in.
pub fn generate(params: &ShapesParams, seed: u64, index: usize, object_id: &str) -> Result<Generated, ShapeError> {
    let mut rng = stage_api::rng::stream(seed, "shape", index as u64);
    let segments = params.segments;
    for _ in 0..MAX_ATTEMPTS {
        let drawn = match params.family {
            Family::Cuboid => {
                let s = params.cuboid.size;
                Some((cuboid::cuboid(s), format!("cuboid size={:.4}x{:.4}x{:.4}", s[0], s[1], s[2])))
            }
            Family::Cylinders => {
                let c = params.cylinder.draw(&mut rng);
                Some((cylinder::cylinder(c.radius, c.height, segments), c.describe()))
            }
            Family::Mugs => params.mug.draw(&mut rng).map(|m| (mug::mug(&m, segments), m.describe())),
            Family::Trashcans => params.trashcan.draw(&mut rng).map(|t| (trashcan::trashcan(&t, segments), t.describe())),
            Family::MeshDir => unreachable!("imported meshes are not generated"),
        };
        let Some((mesh, source)) = drawn else { continue };
        let solid = solid_of(&mesh);
        if tipping_angle(&mesh, solid.centre_of_mass) >= MIN_TIPPING_ANGLE {
            return Ok(Generated { mesh, source });
        }
    }
    Err(ShapeError::NoStandingShape { object: object_id.to_string(), attempts: MAX_ATTEMPTS })
}
