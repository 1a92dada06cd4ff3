//! Concatenation of datasets: simulations renumbered consecutively in input order, object ids,
//! splits and frames kept, shape tables united (each object once).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use stage_api::schema::{MeshTriangles, MeshVertices, Objects, Points, Simulations, Trajectories};
use stage_api::TableError;

use crate::error::SimError;

/// The combined tables.
pub struct Combined {
    pub trajectories: Trajectories,
    pub simulations: Simulations,
    pub objects: Objects,
    pub points: Points,
    pub vertices: MeshVertices,
    pub triangles: MeshTriangles,
}

impl Combined {
    /// Writes the four shape tables into `dir` (the dataset tables go with the summary).
    pub fn write_shapes(&self, dir: &Path) -> Result<(), TableError> {
        self.objects.write(dir)?;
        self.points.write(dir)?;
        self.vertices.write(dir)?;
        self.triangles.write(dir)
    }
}

/// Reads and concatenates the datasets in `dirs`, in order.
pub fn combine(dirs: &[PathBuf]) -> Result<Combined, SimError> {
    if dirs.is_empty() {
        return Err(SimError::Datasets("no datasets given".into()));
    }
    let (mut trajectories, mut simulations) = (Trajectories::default(), Simulations::default());
    let mut offset = 0i64;
    for dir in dirs {
        let mut s = Simulations::read(dir)?;
        let mut t = Trajectories::read(dir)?;
        let renumber: BTreeMap<i64, i64> = s.sim_id.iter().enumerate().map(|(k, &id)| (id, offset + k as i64)).collect();
        if renumber.len() != s.rows() {
            return Err(SimError::Datasets(format!("{}: sim_id values repeat", dir.join(Simulations::FILE).display())));
        }
        let path = dir.join(Trajectories::FILE);
        for id in s.sim_id.iter_mut().chain(t.sim_id.iter_mut()) {
            *id = *renumber
                .get(id)
                .ok_or_else(|| SimError::Datasets(format!("{}: sim_id {id} is not in {}", path.display(), Simulations::FILE)))?;
        }
        offset += s.rows() as i64;
        simulations.extend(&s);
        trajectories.extend(&t);
    }

    let objects: Vec<Objects> = dirs.iter().map(|d| Objects::read(d)).collect::<Result<_, _>>()?;
    // Which input supplies each object: the first that has it; later copies must be identical.
    let mut owner: BTreeMap<String, (usize, usize)> = BTreeMap::new();
    for (k, t) in objects.iter().enumerate() {
        for (r, id) in t.object_id.iter().enumerate() {
            match owner.get(id) {
                None => {
                    owner.insert(id.clone(), (k, r));
                }
                Some(&(k0, r0)) if objects[k0].row(r0) != t.row(r) => {
                    return Err(SimError::Datasets(format!(
                        "object `{id}` differs between {} and {}",
                        dirs[k0].display(),
                        dirs[k].display()
                    )));
                }
                Some(_) => {}
            }
        }
    }
    let owned =
        |k: usize, ids: &[String]| -> Vec<usize> { (0..ids.len()).filter(|&r| owner.get(&ids[r]).is_some_and(|o| o.0 == k)).collect() };
    let mut c = Combined {
        trajectories,
        simulations,
        objects: Objects::default(),
        points: Points::default(),
        vertices: MeshVertices::default(),
        triangles: MeshTriangles::default(),
    };
    for (k, d) in dirs.iter().enumerate() {
        c.objects.extend(&objects[k].select(&owned(k, &objects[k].object_id)));
        let p = Points::read(d)?;
        c.points.extend(&p.select(&owned(k, &p.object_id)));
        let v = MeshVertices::read(d)?;
        c.vertices.extend(&v.select(&owned(k, &v.object_id)));
        let t = MeshTriangles::read(d)?;
        c.triangles.extend(&t.select(&owned(k, &t.object_id)));
    }
    Ok(c)
}
