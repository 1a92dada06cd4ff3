//! The `shapes` stage: makes or imports the objects of one family and writes their meshes, mass
//! properties, point clouds, split and a preview.

use std::path::{Path, PathBuf};

use rayon::prelude::*;
use stage_api::{InputSlot, TypedStage, StageContext, StageError};

use crate::error::{MeshProblem, ShapeError};
use crate::generators::generate;
use crate::import::{folder_name, id_stems, mesh_files, read_mesh};
use crate::object::{build_object, Method, ShapeObject};
use crate::mesh::TriMesh;
use crate::params::{Family, ObjectSize, OnBadMesh, ShapesParams};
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
        let (label, objects, skipped) = match params.family {
            Family::MeshDir => import_folder(ctx, &params)?,
            _ => {
                let label = params.family_label(None);
                (label.clone(), generate_family(ctx, &params, &label)?, 0)
            }
        };
        let splits = split_objects(objects.len(), params.test_fraction, params.val_fraction, ctx.seed);
        crate::tables::write_all(&ctx.out_dir, &objects, &splits)?;
        let title = format!("shapes: {label} ({})", crate::summary::count_of(objects.len(), "object"));
        crate::preview::write_previews(&ctx.out_dir, &title, &objects, &splits)?;
        log_repairs(ctx, &objects);
        ctx.log(family_summary(&label, &objects, &splits, skipped));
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
            let object = build_object(
                id.clone(),
                label.to_string(),
                source,
                g.mesh,
                params.voxel_size,
                params.points_per_object,
                &mut rng,
            )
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
fn import_folder(ctx: &StageContext, params: &ShapesParams) -> Result<(String, Vec<ShapeObject>, usize), ShapeError> {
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
    let results: Vec<Result<Result<ShapeObject, MeshProblem>, ShapeError>> = files
        .par_iter()
        .zip(stems.par_iter())
        .enumerate()
        .map(|(i, (path, stem))| {
            let source = path.strip_prefix(&dir).unwrap_or(path).to_string_lossy().replace('\\', "/");
            let object = read_mesh(path)?.and_then(|mut mesh| {
                if params.z_up {
                    mesh.z_up_to_y_up();
                }
                mesh.scale(params.mesh_scale);
                resize(&mut mesh, params);
                let mut rng = stage_api::rng::stream(ctx.seed, "points", i as u64);
                build_object(
                    format!("{label}/{stem}"),
                    label.clone(),
                    source,
                    mesh,
                    params.voxel_size,
                    params.points_per_object,
                    &mut rng,
                )
            });
            ctx.progress.inc(1);
            Ok(object)
        })
        .collect();
    let mut objects = Vec::new();
    let mut bad = 0;
    for (path, r) in files.iter().zip(results) {
        match r? {
            Ok(o) => objects.push(o),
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
    Ok((label, objects, bad))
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
        if o.method == Method::Voxel {
            ctx.log(format!("{}: surface is not closed; mass properties from the voxel winding-number solid", o.id));
        }
    }
}
