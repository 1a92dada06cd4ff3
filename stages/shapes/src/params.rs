//! The `shapes` stage's parameters: which family, how many objects, per-family ranges, point
//! cloud size, the object split, and how imported meshes are read.

use serde::{Deserialize, Serialize};
use stage_api::params::{check_range, ParamError, Params};

use crate::generators::cylinder::CylinderRanges;
use crate::generators::mug::MugRanges;
use crate::generators::trashcan::TrashcanRanges;
use crate::stability::MAX_ASPECT;

/// Which objects the stage makes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Family {
    /// One box (by default the original's 0.6 m cube); its split is `any`.
    Cuboid,
    Cylinders,
    Mugs,
    Trashcans,
    /// Every .obj, .stl and .ply file under `mesh_dir`.
    MeshDir,
}

impl Family {
    /// The family's name in object ids and the `family` column.
    pub fn name(&self) -> &'static str {
        match self {
            Family::Cuboid => "cuboid",
            Family::Cylinders => "cylinders",
            Family::Mugs => "mugs",
            Family::Trashcans => "trashcans",
            Family::MeshDir => "mesh_dir",
        }
    }

    /// How many objects the family has unless `count` says otherwise: the report's 1, 200, 37
    /// and 47 (`None` for a folder: all its meshes).
    pub fn default_count(&self) -> Option<usize> {
        match self {
            Family::Cuboid => Some(1),
            Family::Cylinders => Some(200),
            Family::Mugs => Some(37),
            Family::Trashcans => Some(47),
            Family::MeshDir => None,
        }
    }
}

/// What to do with a mesh file that cannot be used.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum OnBadMesh {
    /// Stop with an error naming the file and the problem.
    Fail,
    /// Leave the file out and log how many were left out.
    Skip,
}

/// The size objects are built at, before a simulation's random per-axis scale.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ObjectSize {
    /// Every object scaled to a unit bounding-box diagonal, as ShapeNet's models are (the report's
    /// mugs and trashcans). The Cuboids family keeps its own box (the original's 0.6 m cube).
    UnitDiagonal,
    /// The sizes the family's ranges (or the mesh files times `mesh_scale`) give, in metres.
    RealWorld,
}

/// The box of the Cuboids family.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CuboidShape {
    /// Edge lengths (x, y, z), m. Default [0.6, 0.6, 0.6], the original's cube.
    pub size: [f64; 3],
}

impl Default for CuboidShape {
    fn default() -> Self {
        CuboidShape { size: [0.6, 0.6, 0.6] }
    }
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ShapesParams {
    /// `cuboid`, `cylinders`, `mugs`, `trashcans` or `mesh_dir`. Default `cuboid`.
    pub family: Family,
    /// Number of objects; `null` (default) means the family's own: cuboid 1, cylinders 200,
    /// mugs 37, trashcans 47. Must stay `null` for `mesh_dir` (the folder decides) and 1 for
    /// `cuboid`.
    pub count: Option<usize>,
    /// Name used in object ids (`<label>/NNN`) and the `family` column, so that datasets
    /// combined later keep distinct ids. Default `null`: the family's name, or for `mesh_dir`
    /// the folder's name.
    pub label: Option<String>,
    /// Surface points sampled per object. Default 1024.
    pub points_per_object: usize,
    /// Fraction of the objects held out for testing. Default 0.2.
    pub test_fraction: f64,
    /// Fraction of the remaining (training) objects held out for validation. Default 0.1.
    pub val_fraction: f64,
    /// Points around a round cross-section (a multiple of 4). Default 48.
    pub segments: usize,
    /// Cell size of the voxel grid used for meshes that are not closed, m. Default 0.025, the
    /// original's grid; smaller is more accurate and slower.
    pub voxel_size: f64,
    /// The Cuboids family's box.
    pub cuboid: CuboidShape,
    /// The Cylinders family's ranges.
    pub cylinder: CylinderRanges,
    /// The Mugs family's ranges.
    pub mug: MugRanges,
    /// The Trashcans family's ranges.
    pub trashcan: TrashcanRanges,
    /// Folder of meshes for `mesh_dir` (relative to the manifest's folder). Default "".
    pub mesh_dir: String,
    /// Imported meshes are z-up and are rotated to y-up. Default false.
    pub z_up: bool,
    /// Orientations each imported mesh is lowered onto the plane in: the file's own, then seeded
    /// random ones. In each it tips over its support until its centre of mass stands over it,
    /// and every distinct face it comes to rest on becomes an object (`<id>`, `<id>@2`, …, all in
    /// the mesh's split). Default 8; 1 settles the file's pose only; 0 keeps the file's pose as
    /// it is, which must then stand.
    pub rest_poses: usize,
    /// Factor applied to imported coordinates to get metres (e.g. 0.001 for millimetres).
    /// Default 1.
    pub mesh_scale: f64,
    /// `fail` (default) or `skip` a mesh file that cannot be used.
    pub on_bad_mesh: OnBadMesh,
    /// `unit_diagonal` (default: every object but the cuboid scaled to a 1 m bounding-box
    /// diagonal, the report's scale) or `real_world` (the ranges' sizes in metres). At real-world
    /// size a 1–2 m/s impulse at up to 0.2 m off the centre spins a 10 cm mug at a median
    /// 24 rad/s, twelve times the original cube's 1.9.
    pub size: ObjectSize,
}

impl Default for ShapesParams {
    fn default() -> Self {
        ShapesParams {
            family: Family::Cuboid,
            count: None,
            label: None,
            points_per_object: 1024,
            test_fraction: 0.2,
            val_fraction: 0.1,
            segments: 48,
            voxel_size: 0.025,
            cuboid: CuboidShape::default(),
            cylinder: CylinderRanges::default(),
            mug: MugRanges::default(),
            trashcan: TrashcanRanges::default(),
            mesh_dir: String::new(),
            z_up: false,
            rest_poses: 8,
            mesh_scale: 1.0,
            on_bad_mesh: OnBadMesh::Fail,
            size: ObjectSize::UnitDiagonal,
        }
    }
}

impl ShapesParams {
    /// The number of objects a procedural family makes.
    pub fn object_count(&self) -> usize {
        self.count.or(self.family.default_count()).unwrap_or(0)
    }

    /// The name in object ids; `folder_name` is used for `mesh_dir` without a label.
    pub fn family_label(&self, folder_name: Option<&str>) -> String {
        match (&self.label, self.family, folder_name) {
            (Some(l), _, _) => l.clone(),
            (None, Family::MeshDir, Some(f)) => f.to_string(),
            (None, f, _) => f.name().to_string(),
        }
    }
}

impl Params for ShapesParams {
    fn validate(&self) -> Result<(), ParamError> {
        let invalid = |key: &str, reason: &str| Err(ParamError::Invalid { key: key.into(), reason: reason.into() });
        check_range("points_per_object", self.points_per_object, 1, 1 << 20)?;
        check_range("test_fraction", self.test_fraction, 0.0, 0.9)?;
        check_range("val_fraction", self.val_fraction, 0.0, 0.9)?;
        check_range("segments", self.segments, 12, 512)?;
        if !self.segments.is_multiple_of(4) {
            return invalid("segments", "must be a multiple of 4 (points are spread evenly over four quadrants)");
        }
        check_range("voxel_size", self.voxel_size, 1e-4, 0.5)?;
        check_range("mesh_scale", self.mesh_scale, 1e-6, 1e6)?;
        if let Some(label) = &self.label {
            if label.is_empty() || label.contains('/') {
                return invalid("label", "must be a non-empty name without `/`");
            }
        }
        match (self.family, self.count) {
            (Family::MeshDir, Some(_)) => return invalid("count", "a mesh folder has as many objects as mesh files; leave `count` out"),
            (Family::Cuboid, Some(n)) if n != 1 => return invalid("count", "the cuboid family is a single box"),
            (_, Some(n)) => check_range("count", n, 1, 100_000)?,
            _ => {}
        }
        if self.family == Family::MeshDir && self.mesh_dir.is_empty() {
            return invalid("mesh_dir", "family `mesh_dir` needs the folder of meshes");
        }
        let s = self.cuboid.size;
        for (k, v) in s.iter().enumerate() {
            check_range(&format!("cuboid.size[{k}]"), *v, 0.005, 10.0)?;
        }
        if s[1] / s[0].min(s[2]) > MAX_ASPECT {
            return invalid(
                "cuboid.size",
                &format!("a box more than {MAX_ASPECT} times as tall as its narrowest side tips over too easily"),
            );
        }
        self.cylinder.validate("cylinder")?;
        self.mug.validate("mug")?;
        self.trashcan.validate("trashcan")?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use stage_api::normalize_params;

    fn raw(v: serde_json::Value) -> serde_json::Map<String, serde_json::Value> {
        v.as_object().unwrap().clone()
    }

    #[test]
    fn defaults_normalise_and_restating_one_changes_nothing() {
        let a = normalize_params::<ShapesParams>(&raw(serde_json::json!({"family": "mugs"}))).unwrap();
        let b = normalize_params::<ShapesParams>(&raw(serde_json::json!({"family": "mugs", "points_per_object": 1024}))).unwrap();
        assert_eq!(a, b);
        assert_eq!(a["test_fraction"], serde_json::json!(0.2));
    }

    #[test]
    fn ranges_that_cannot_stand_are_refused() {
        let e = normalize_params::<ShapesParams>(&raw(serde_json::json!({
            "family": "cylinders", "cylinder": {"radius": [0.01, 0.02], "height": [0.3, 0.5], "aspect": [0.1, 3.0]}
        })))
        .unwrap_err();
        assert_eq!(e.key(), "cylinder.aspect", "{e}");
        let e = normalize_params::<ShapesParams>(&raw(serde_json::json!({"cylinder": {"aspect": [0.1, 8.0]}}))).unwrap_err();
        assert_eq!(e.key(), "cylinder.aspect");
        let e = normalize_params::<ShapesParams>(&raw(serde_json::json!({"mug": {"height": [0.03, 0.04]}}))).unwrap_err();
        assert_eq!(e.key(), "mug.height", "{e}");
        let e = normalize_params::<ShapesParams>(&raw(serde_json::json!({"cuboid": {"size": [0.1, 0.6, 0.1]}}))).unwrap_err();
        assert_eq!(e.key(), "cuboid.size");
    }

    #[test]
    fn misuse_is_named() {
        let e = normalize_params::<ShapesParams>(&raw(serde_json::json!({"family": "mesh_dir"}))).unwrap_err();
        assert_eq!(e.key(), "mesh_dir");
        let e = normalize_params::<ShapesParams>(&raw(serde_json::json!({"family": "cuboid", "count": 3}))).unwrap_err();
        assert_eq!(e.key(), "count");
        let e = normalize_params::<ShapesParams>(&raw(serde_json::json!({"familly": "mugs"}))).unwrap_err();
        assert!(e.to_string().contains("did you mean `family`"), "{e}");
        let e = normalize_params::<ShapesParams>(&raw(serde_json::json!({"family": "bowls"}))).unwrap_err();
        assert_eq!(e.key(), "family");
        let e = normalize_params::<ShapesParams>(&raw(serde_json::json!({"voxel_size": 0.0}))).unwrap_err();
        assert_eq!(e.key(), "voxel_size");
    }
}
