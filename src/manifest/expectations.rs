//! Expected results: values with tolerances, bounds and orderings over cells of regenerated
//! tables, verified by `pipeline check`.

use serde::Deserialize;

/// As written: `cell` with `value` and `abs`/`rel`, or `cell` with `min`/`max`, or `order`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawExpectation {
    /// `STAGE ROW COLUMN`, e.g. `report/table1 lstm3 multi_25_pos_cm`.
    pub cell: Option<String>,
    pub value: Option<f64>,
    /// Absolute tolerance around `value`.
    pub abs: Option<f64>,
    /// Relative tolerance around `value` (0.5 = ±50 %).
    pub rel: Option<f64>,
    pub min: Option<f64>,
    pub max: Option<f64>,
    /// Cells that must be in strictly ascending order: each one's replicates below the next's,
    /// by Welch's one-sided t-test at level `alpha`.
    pub order: Option<Vec<String>>,
    /// Significance level of an `order` (default 0.05).
    pub alpha: Option<f64>,
    /// Whether a failure fails `check` (default true); `false` reports the claim only.
    pub required: Option<bool>,
    /// Why this expectation holds (printed beside it).
    pub note: Option<String>,
}

#[derive(Debug, Clone, PartialEq)]
pub struct CellRef {
    pub stage: String,
    pub row: String,
    pub column: String,
}

impl std::fmt::Display for CellRef {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{} {} {}", self.stage, self.row, self.column)
    }
}

#[derive(Debug, Clone, PartialEq)]
pub enum Expectation {
    Near { cell: CellRef, value: f64, abs: Option<f64>, rel: Option<f64> },
    Bound { cell: CellRef, min: Option<f64>, max: Option<f64> },
    Order { cells: Vec<CellRef>, alpha: f64 },
}

impl Expectation {
    /// Every cell the expectation reads.
    pub fn cells(&self) -> Vec<&CellRef> {
        match self {
            Expectation::Near { cell, .. } | Expectation::Bound { cell, .. } => vec![cell],
            Expectation::Order { cells, .. } => cells.iter().collect(),
        }
    }
}

pub fn parse_cell(s: &str) -> Result<CellRef, String> {
    let parts: Vec<&str> = s.split_whitespace().collect();
    match parts.as_slice() {
        [stage, row, column] => Ok(CellRef { stage: stage.to_string(), row: row.to_string(), column: column.to_string() }),
        _ => Err(format!("cell `{s}` must be written `STAGE ROW COLUMN`")),
    }
}

/// The significance level of an `order` unless the manifest gives one.
pub const DEFAULT_ALPHA: f64 = 0.05;

/// Checks the shape of one expectation.
pub fn validate(raw: &RawExpectation) -> Result<Expectation, String> {
    for (name, v) in [("value", raw.value), ("abs", raw.abs), ("rel", raw.rel), ("min", raw.min), ("max", raw.max), ("alpha", raw.alpha)] {
        if matches!(v, Some(x) if !x.is_finite()) {
            return Err(format!("`{name}` must be a finite number"));
        }
    }
    if let Some(order) = &raw.order {
        if raw.cell.is_some() || raw.value.is_some() || raw.min.is_some() || raw.max.is_some() {
            return Err("`order` cannot be combined with `cell`, `value`, `min` or `max`".into());
        }
        if order.len() < 2 {
            return Err("`order` needs at least two cells".into());
        }
        let alpha = raw.alpha.unwrap_or(DEFAULT_ALPHA);
        if !(alpha > 0.0 && alpha < 0.5) {
            return Err(format!("`alpha` must lie in (0, 0.5), got {alpha}"));
        }
        return Ok(Expectation::Order { cells: order.iter().map(|c| parse_cell(c)).collect::<Result<_, _>>()?, alpha });
    }
    if raw.alpha.is_some() {
        return Err("`alpha` is the level of an `order`".into());
    }
    let cell = parse_cell(raw.cell.as_deref().ok_or("an expectation needs `cell` (or `order`)")?)?;
    for (name, v) in [("abs", raw.abs), ("rel", raw.rel)] {
        if matches!(v, Some(t) if !(t >= 0.0)) {
            return Err(format!("tolerance `{name}` must be ≥ 0"));
        }
    }
    match (raw.value, raw.min, raw.max) {
        (Some(value), None, None) => {
            if raw.abs.is_none() && raw.rel.is_none() {
                return Err("`value` needs a tolerance: `abs`, `rel` or both".into());
            }
            Ok(Expectation::Near { cell, value, abs: raw.abs, rel: raw.rel })
        }
        (None, min, max) if min.is_some() || max.is_some() => Ok(Expectation::Bound { cell, min, max }),
        _ => Err("give either `value` (with `abs`/`rel`) or `min`/`max`".into()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn raw(yaml: &str) -> RawExpectation {
        serde_yaml::from_str(yaml).unwrap()
    }

    #[test]
    fn non_finite_numbers_are_refused() {
        for yaml in ["{cell: s r c, value: .nan, abs: 1}", "{cell: s r c, value: 1, abs: .inf}", "{cell: s r c, max: .nan}"] {
            let e = validate(&raw(yaml)).unwrap_err();
            assert!(e.contains("finite"), "{yaml}: {e}");
        }
    }

    #[test]
    fn orders_take_a_level_and_default_to_five_percent() {
        let Expectation::Order { alpha, .. } = validate(&raw("{order: [s r a, s r b]}")).unwrap() else { panic!("an order") };
        assert_eq!(alpha, DEFAULT_ALPHA);
        let Expectation::Order { alpha, .. } = validate(&raw("{order: [s r a, s r b], alpha: 0.01}")).unwrap() else { panic!("an order") };
        assert_eq!(alpha, 0.01);
        assert!(validate(&raw("{order: [s r a, s r b], alpha: 0.7}")).unwrap_err().contains("alpha"));
        assert!(validate(&raw("{cell: s r c, max: 1, alpha: 0.1}")).unwrap_err().contains("order"));
    }
}
