//! The `shapes` stage: makes or imports the objects of one family and writes their meshes, mass
//! properties, point clouds, split and a preview.

use std::path::{Path, PathBuf};

use rayon::prelude::*;
use stage_api::{InputSlot, StageContext, StageError, TypedStage};

use crate::error::{MeshProblem, ShapeError};
use crate::generators::generate;
use crate::import::{folder_name, id_stems, mesh_files, read_mesh};
use crate::mesh::TriMesh;
use crate::object::{build_object, Method, ShapeObject};
use crate::params::{Family, ObjectSize, OnBadMesh, ShapesParams};
use crate::rest_pose::{distinct_rest_poses, random_rotation, IDENTITY};
use crate::split::split_objects;
use crate::summary::family_summary;

/// Makes the objects of one shape family (or imports a folder of meshes).
pub struct ShapesStage;

impl TypedStage for ShapesStage {
    const KIND: &'static str = "shapes";
    const ABOUT: &'static str = "Generates a shape family (cuboid, cylinders, mugs, trashcans) or imports a folder of meshes: \
         meshes, mass properties, surface point clouds and an object split";
    const INPUTS: &'static [InputSlot] = &[];
    type Params = ShapesParams;

    fn threads_for(&self, params: &Self::Params, available: usize) -> usize {
        if params.family == Family::Cuboid {
            1
        } else {
            available.max(1)
        }
    }

    fn external_inputs_for(&self, params: &Self::Params) -> Vec<PathBuf> {
        if params.family == Family::MeshDir {
            vec![PathBuf::from(&params.mesh_dir)]
        } else {
            Vec::new()
        }
    }

    fn produce(&self, ctx: &StageContext, params: &ShapesParams) -> Result<(), StageError> {
        let (label, FamilyObjects { objects, mesh_of }, skipped) = match params.family {
            Family::MeshDir => import_folder(ctx, params)?,
            _ => {
                let label = params.family_label(None);
                let objects = generate_family(ctx, params, &label)?;
                let mesh_of = (0..objects.len()).collect();
                (label.clone(), FamilyObjects { objects, mesh_of }, 0)
            }
        };
        // Split by mesh, so one mesh's poses are never both trained on and tested.
        let meshes = mesh_of.last().map_or(0, |m| m + 1);
        let by_mesh = split_objects(meshes, params.test_fraction, params.val_fraction, ctx.seed);
        let splits: Vec<&str> = mesh_of.iter().map(|&m| by_mesh[m]).collect();
        crate::tables::write_all(&ctx.out_dir, &objects, &splits)?;
        let title = format!("shapes: {label} ({})", crate::summary::count_of(objects.len(), "object"));
        crate::preview::write_previews(&ctx.out_dir, &title, &objects, &splits)?;
        log_repairs(ctx, &objects);
        ctx.log(family_summary(&label, &objects, &splits, meshes, skipped));
        Ok(())
    }
}

/// Object ids are `<label>/NNN`, zero-padded to at least three digits.
fn numbered_id(label: &str, i: usize, n: usize) -> String {
    let width = n.saturating_sub(1).to_string().len().max(3);
    format!("{label}/{i:0width$}")
}

fn generate_family(ctx: &StageContext, params: &ShapesParams, label: &str) -> Result<Vec<ShapeObject>, ShapeError> {
    let n = params.object_count();
    ctx.progress.set_length(n as u64);
    (0..n)
        .into_par_iter()
        .map(|i| {
            let id = numbered_id(label, i, n);
            let mut g = generate(params, ctx.seed, i, &id)?;
            let source = match resize(&mut g.mesh, params) {
                Some(k) => format!("{} ×{k:.4} to a unit diagonal", g.source),
                None => g.source,
            };
            let mut rng = stage_api::rng::stream(ctx.seed, "points", i as u64);
            let object = build_object(id.clone(), label.to_string(), source, g.mesh, params.voxel_size, params.points_per_object, &mut rng)
                .map_err(|problem| ShapeError::BadMesh { path: PathBuf::from(&id), problem })?;
            ctx.progress.inc(1);
            Ok(object)
        })
        .collect()
}

/// Scales a mesh to the size `params.size` asks for (about the origin, so a mesh standing on
/// y = 0 still does); returns the factor when it scaled.
fn resize(mesh: &mut TriMesh, params: &ShapesParams) -> Option<f64> {
    let diagonal = mesh.aabb().diagonal();
    if params.size != ObjectSize::UnitDiagonal || params.family == Family::Cuboid || diagonal <= 0.0 {
        return None;
    }
    mesh.scale(1.0 / diagonal);
    Some(1.0 / diagonal)
}

/// The mesh folder, relative paths taken from the manifest's folder.
fn mesh_folder(ctx: &StageContext, params: &ShapesParams) -> PathBuf {
    let p = Path::new(&params.mesh_dir);
    if p.is_absolute() {
        p.to_path_buf()
    } else {
        ctx.manifest_dir.join(p)
    }
}

/// Imports every mesh under the folder; returns the label, the objects and how many files were
/// skipped as unusable.
fn import_folder(ctx: &StageContext, params: &ShapesParams) -> Result<(String, FamilyObjects, usize), ShapeError> {
    let dir = mesh_folder(ctx, params);
    let files = mesh_files(&dir)?;
    if files.is_empty() {
        return Err(ShapeError::NoMeshFiles { dir });
    }
    let label = params.family_label(folder_name(&dir).as_deref());
    let stems = id_stems(&dir, &files);
    ctx.progress.set_length(files.len() as u64);
    // The points stream is indexed by the file's place in the sorted list, so skipping a bad
    // file leaves the other objects' points unchanged.
    let results: Vec<Result<Result<Vec<ShapeObject>, MeshProblem>, ShapeError>> = files
        .par_iter()
        .zip(stems.par_iter())
        .enumerate()
        .map(|(i, (path, stem))| {
            let source = path.strip_prefix(&dir).unwrap_or(path).to_string_lossy().replace('\\', "/");
            let object =
                read_mesh(path)?.and_then(|mesh| import_mesh(mesh, format!("{label}/{stem}"), &label, source, params, ctx.seed, i));
            ctx.progress.inc(1);
            Ok(object)
        })
        .collect();
    let (mut objects, mut mesh_of) = (Vec::new(), Vec::new());
    let mut bad = 0;
    for (path, r) in files.iter().zip(results) {
        match r? {
            Ok(poses) => {
                let mesh = mesh_of.last().map_or(0, |m| m + 1);
                mesh_of.extend(std::iter::repeat_n(mesh, poses.len()));
                objects.extend(poses);
            }
            Err(problem) => match params.on_bad_mesh {
                OnBadMesh::Fail => return Err(ShapeError::BadMesh { path: path.clone(), problem }),
                OnBadMesh::Skip => {
                    ctx.log(format!("skipping {}: {problem}", path.display()));
                    bad += 1;
                }
            },
        }
    }
    if bad > 0 {
        ctx.log(format!("{label}: skipped {bad} of {} mesh files as unusable", files.len()));
    }
    if objects.is_empty() {
        return Err(ShapeError::AllMeshesBad { dir, bad });
    }
    Ok((label, FamilyObjects { objects, mesh_of }, bad))
}

/// One imported mesh as the objects of its resting poses: turned to y up, scaled, its mass
/// properties found, then settled (`index` is the file's place in the folder's sorted list, which
/// picks its random streams).
pub fn import_mesh(
    mut mesh: TriMesh,
    id: String,
    label: &str,
    source: String,
    params: &ShapesParams,
    seed: u64,
    index: usize,
) -> Result<Vec<ShapeObject>, MeshProblem> {
    if params.z_up {
        mesh.z_up_to_y_up();
    }
    mesh.scale(params.mesh_scale);
    resize(&mut mesh, params);
    let mut rng = stage_api::rng::stream(seed, "points", index as u64);
    let object = build_object(id, label.to_string(), source, mesh, params.voxel_size, params.points_per_object, &mut rng)?;
    in_resting_poses(object, params.rest_poses, stage_api::rng::stream(seed, "rest_pose", index as u64))
}

/// A family's objects and the mesh each came from: a generated object is its own mesh, an
/// imported mesh resting in several poses gives several objects.
struct FamilyObjects {
    objects: Vec<ShapeObject>,
    mesh_of: Vec<usize>,
}

/// The object in each distinct pose it comes to rest in when lowered onto the plane in `tries`
/// orientations — the file's own, then seeded random ones — the first pose under the mesh's
/// own id, the others as `<id>@2`, `<id>@3`, …; with no tries, the file's pose as it is.
fn in_resting_poses<R: rand::Rng>(object: ShapeObject, tries: usize, mut rng: R) -> Result<Vec<ShapeObject>, MeshProblem> {
    if tries == 0 {
        return Ok(vec![object]);
    }
    let mut starts = vec![IDENTITY];
    starts.extend((1..tries).map(|_| random_rotation(&mut rng)));
    let poses = distinct_rest_poses(&object.mesh.vertices, &starts)?;
    Ok(poses
        .iter()
        .enumerate()
        .map(|(k, pose)| {
            let id = if k == 0 { object.id.clone() } else { format!("{}@{}", object.id, k + 1) };
            object.in_pose(id, pose)
        })
        .collect())
}

/// One line per kind of repair, so a user knows which meshes were changed.
fn log_repairs(ctx: &StageContext, objects: &[ShapeObject]) {
    let degenerate: Vec<&ShapeObject> = objects.iter().filter(|o| o.repairs.degenerate_dropped > 0).collect();
    if !degenerate.is_empty() {
        let total: usize = degenerate.iter().map(|o| o.repairs.degenerate_dropped).sum();
        let names: Vec<&str> = degenerate.iter().map(|o| o.id.as_str()).collect();
        ctx.log(format!("dropped {total} degenerate triangles in {} meshes: {}", degenerate.len(), names.join(", ")));
    }
    for o in objects {
        if o.repairs.turned_outside_in {
            ctx.log(format!("{}: closed surface was inside out; turned its triangles around", o.id));
        }
        if o.repairs.tipped > 0 {
            ctx.log(format!("{}: rests after tipping over {} time(s)", o.id, o.repairs.tipped));
        }
        if o.method == Method::Voxel {
            ctx.log(format!("{}: surface is not closed; mass properties from the voxel winding-number solid", o.id));
        }
    }
}
