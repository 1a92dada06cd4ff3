//! Concatenation of datasets: simulations renumbered consecutively in input order, object ids,
//! splits and frames kept, shape tables united (each object once).

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

use stage_api::schema;
use stage_api::{Column, ColumnData, Table};

use crate::error::SimError;

/// The combined tables: trajectories, simulations, and the four shape tables in
/// `schema::SHAPE_TABLES` order.
pub struct Combined {
    pub trajectories: Table,
    pub simulations: Table,
    pub shapes: Vec<Table>,
}

/// Reads and concatenates the datasets in `dirs`, in order.
pub fn combine(dirs: &[PathBuf]) -> Result<Combined, SimError> {
    if dirs.is_empty() {
        return Err(SimError::Datasets("no datasets given".into()));
    }
    let (mut trajs, mut sims) = (Vec::new(), Vec::new());
    let mut offset = 0i64;
    for dir in dirs {
        let mut s = Table::read_parquet(&dir.join(schema::SIMULATIONS))?;
        let mut t = Table::read_parquet(&dir.join(schema::TRAJECTORIES))?;
        let ids = s.get_i64("sim_id")?.to_vec();
        let renumber: BTreeMap<i64, i64> = ids.iter().enumerate().map(|(k, &id)| (id, offset + k as i64)).collect();
        if renumber.len() != ids.len() {
            return Err(SimError::Datasets(format!(
                "{}: sim_id values repeat",
                dir.join(schema::SIMULATIONS).display()
            )));
        }
        map_i64(&mut s, "sim_id", |v| renumber.get(&v).copied(), &dir.join(schema::SIMULATIONS))?;
        map_i64(&mut t, "sim_id", |v| renumber.get(&v).copied(), &dir.join(schema::TRAJECTORIES))?;
        offset += ids.len() as i64;
        sims.push(s);
        trajs.push(t);
    }
    let mut shapes = Vec::new();
    let objects: Vec<Table> =
        dirs.iter().map(|d| Table::read_parquet(&d.join(schema::OBJECTS))).collect::<Result<_, _>>()?;
    // Which input supplies each object: the first that has it; later copies must be identical.
    let mut owner: BTreeMap<String, (usize, usize)> = BTreeMap::new();
    for (k, t) in objects.iter().enumerate() {
        for (r, id) in t.get_str("object_id")?.iter().enumerate() {
            match owner.get(id) {
                None => {
                    owner.insert(id.clone(), (k, r));
                }
                Some(&(k0, r0)) if row(&objects[k0], r0) != row(t, r) => {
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
    for name in schema::SHAPE_TABLES {
        let parts: Vec<Table> = dirs
            .iter()
            .enumerate()
            .map(|(k, d)| {
                let t = if name == schema::OBJECTS { objects[k].clone() } else { Table::read_parquet(&d.join(name))? };
                let ids = t.get_str("object_id")?;
                let keep: Vec<usize> =
                    (0..t.rows()).filter(|&r| owner.get(&ids[r]).is_some_and(|o| o.0 == k)).collect();
                Ok(take_rows(&t, &keep))
            })
            .collect::<Result<_, SimError>>()?;
        shapes.push(concat(&parts, name)?);
    }
    Ok(Combined {
        trajectories: concat(&trajs, schema::TRAJECTORIES)?,
        simulations: concat(&sims, schema::SIMULATIONS)?,
        shapes,
    })
}

fn map_i64(t: &mut Table, name: &str, f: impl Fn(i64) -> Option<i64>, path: &Path) -> Result<(), SimError> {
    let col = t.columns.iter_mut().find(|c| c.name == name);
    match col.map(|c| &mut c.data) {
        Some(ColumnData::I64(v)) => {
            for x in v.iter_mut() {
                *x = f(*x).ok_or_else(|| {
                    SimError::Datasets(format!("{}: sim_id {x} is not in {}", path.display(), schema::SIMULATIONS))
                })?;
            }
            Ok(())
        }
        _ => Err(SimError::Datasets(format!("{}: no i64 column `{name}`", path.display()))),
    }
}

/// One row as comparable text (exact: floats by their bits).
fn row(t: &Table, r: usize) -> Vec<String> {
    t.columns
        .iter()
        .map(|c| match &c.data {
            ColumnData::F64(v) => format!("{:x}", v[r].to_bits()),
            ColumnData::F32(v) => format!("{:x}", v[r].to_bits()),
            ColumnData::I64(v) => v[r].to_string(),
            ColumnData::Bool(v) => v[r].to_string(),
            ColumnData::Str(v) => v[r].clone(),
        })
        .collect()
}

/// The rows `rows` of `t`, in that order.
pub fn take_rows(t: &Table, rows: &[usize]) -> Table {
    let columns = t
        .columns
        .iter()
        .map(|c| Column {
            name: c.name.clone(),
            data: match &c.data {
                ColumnData::F64(v) => ColumnData::F64(rows.iter().map(|&r| v[r]).collect()),
                ColumnData::F32(v) => ColumnData::F32(rows.iter().map(|&r| v[r]).collect()),
                ColumnData::I64(v) => ColumnData::I64(rows.iter().map(|&r| v[r]).collect()),
                ColumnData::Bool(v) => ColumnData::Bool(rows.iter().map(|&r| v[r]).collect()),
                ColumnData::Str(v) => ColumnData::Str(rows.iter().map(|&r| v[r].clone()).collect()),
            },
        })
        .collect();
    Table { columns, source: t.source.clone() }
}

/// Tables with the same columns (names, order and types), one after the other.
pub fn concat(parts: &[Table], name: &str) -> Result<Table, SimError> {
    let first = parts.first().ok_or_else(|| SimError::Datasets(format!("{name}: nothing to concatenate")))?;
    let names: Vec<&str> = first.columns.iter().map(|c| c.name.as_str()).collect();
    let mut out = Table { columns: first.columns.clone(), source: PathBuf::from(name) };
    for p in &parts[1..] {
        let these: Vec<&str> = p.columns.iter().map(|c| c.name.as_str()).collect();
        if these != names {
            return Err(SimError::Datasets(format!(
                "{}: columns {these:?} differ from {names:?} of {}",
                p.source.display(),
                first.source.display()
            )));
        }
        for (o, c) in out.columns.iter_mut().zip(&p.columns) {
            match (&mut o.data, &c.data) {
                (ColumnData::F64(a), ColumnData::F64(b)) => a.extend_from_slice(b),
                (ColumnData::F32(a), ColumnData::F32(b)) => a.extend_from_slice(b),
                (ColumnData::I64(a), ColumnData::I64(b)) => a.extend_from_slice(b),
                (ColumnData::Bool(a), ColumnData::Bool(b)) => a.extend_from_slice(b),
                (ColumnData::Str(a), ColumnData::Str(b)) => a.extend_from_slice(b),
                _ => {
                    return Err(SimError::Datasets(format!(
                        "{}: column `{}` has another type than in {}",
                        p.source.display(),
                        c.name,
                        first.source.display()
                    )))
                }
            }
        }
    }
    Ok(out)
}

/// Object ids in a table, in first-appearance order without repeats.
pub fn object_ids(t: &Table) -> Result<Vec<String>, SimError> {
    let mut seen = BTreeSet::new();
    Ok(t.get_str("object_id")?.iter().filter(|id| seen.insert(id.as_str())).cloned().collect())
}
