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

/// A cell reference that is not three words.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("cell `{text}` must be written `STAGE ROW COLUMN`")]
pub struct CellRefError {
    pub text: String,
}

pub fn parse_cell(s: &str) -> Result<CellRef, CellRefError> {
    let parts: Vec<&str> = s.split_whitespace().collect();
    match parts.as_slice() {
        [stage, row, column] => Ok(CellRef { stage: stage.to_string(), row: row.to_string(), column: column.to_string() }),
        _ => Err(CellRefError { text: s.to_string() }),
    }
}

/// The significance level of an `order` unless the manifest gives one.
pub const DEFAULT_ALPHA: f64 = 0.05;

/// Why an expectation, as written, is not one `check` can verify.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ExpectationError {
    #[error("`{field}` must be a finite number")]
    NotFinite { field: &'static str, value: f64 },
    #[error("`order` cannot be combined with `cell`, `value`, `min` or `max`")]
    OrderWithCell,
    #[error("`order` needs at least two cells")]
    OrderTooShort { cells: usize },
    #[error("`alpha` must lie in (0, 0.5), got {alpha}")]
    AlphaOutOfRange { alpha: f64 },
    #[error("`alpha` is the level of an `order`")]
    AlphaWithoutOrder,
    #[error("an expectation needs `cell` (or `order`)")]
    NoCell,
    #[error(transparent)]
    Cell(#[from] CellRefError),
    #[error("tolerance `{field}` must be ≥ 0")]
    NegativeTolerance { field: &'static str, value: f64 },
    #[error("`value` needs a tolerance: `abs`, `rel` or both")]
    NoTolerance,
    #[error("give either `value` (with `abs`/`rel`) or `min`/`max`")]
    NoTarget,
}

/// Checks the shape of one expectation.
pub fn validate(raw: &RawExpectation) -> Result<Expectation, ExpectationError> {
    for (field, v) in [("value", raw.value), ("abs", raw.abs), ("rel", raw.rel), ("min", raw.min), ("max", raw.max), ("alpha", raw.alpha)] {
        if let Some(value) = v.filter(|x| !x.is_finite()) {
            return Err(ExpectationError::NotFinite { field, value });
        }
    }
    if let Some(order) = &raw.order {
        if raw.cell.is_some() || raw.value.is_some() || raw.min.is_some() || raw.max.is_some() {
            return Err(ExpectationError::OrderWithCell);
        }
        if order.len() < 2 {
            return Err(ExpectationError::OrderTooShort { cells: order.len() });
        }
        let alpha = raw.alpha.unwrap_or(DEFAULT_ALPHA);
        if !(alpha > 0.0 && alpha < 0.5) {
            return Err(ExpectationError::AlphaOutOfRange { alpha });
        }
        return Ok(Expectation::Order { cells: order.iter().map(|c| parse_cell(c)).collect::<Result<_, _>>()?, alpha });
    }
    if raw.alpha.is_some() {
        return Err(ExpectationError::AlphaWithoutOrder);
    }
    let cell = parse_cell(raw.cell.as_deref().ok_or(ExpectationError::NoCell)?)?;
    for (field, v) in [("abs", raw.abs), ("rel", raw.rel)] {
        if let Some(value) = v.filter(|t| t.is_nan() || *t < 0.0) {
            return Err(ExpectationError::NegativeTolerance { field, value });
        }
    }
    match (raw.value, raw.min, raw.max) {
        (Some(value), None, None) => {
            if raw.abs.is_none() && raw.rel.is_none() {
                return Err(ExpectationError::NoTolerance);
            }
            Ok(Expectation::Near { cell, value, abs: raw.abs, rel: raw.rel })
        }
        (None, min, max) if min.is_some() || max.is_some() => Ok(Expectation::Bound { cell, min, max }),
        _ => Err(ExpectationError::NoTarget),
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
        for (yaml, field) in [
            ("{cell: s r c, value: .nan, abs: 1}", "value"),
            ("{cell: s r c, value: 1, abs: .inf}", "abs"),
            ("{cell: s r c, max: .nan}", "max"),
        ] {
            let e = validate(&raw(yaml)).unwrap_err();
            assert!(matches!(e, ExpectationError::NotFinite { field: f, .. } if f == field), "{yaml}: {e:?}");
            assert_eq!(e.to_string(), format!("`{field}` must be a finite number"));
        }
    }

    #[test]
    fn orders_take_a_level_and_default_to_five_percent() {
        let Expectation::Order { alpha, .. } = validate(&raw("{order: [s r a, s r b]}")).unwrap() else { panic!("an order") };
        assert_eq!(alpha, DEFAULT_ALPHA);
        let Expectation::Order { alpha, .. } = validate(&raw("{order: [s r a, s r b], alpha: 0.01}")).unwrap() else { panic!("an order") };
        assert_eq!(alpha, 0.01);
        let e = validate(&raw("{order: [s r a, s r b], alpha: 0.7}")).unwrap_err();
        assert_eq!(
            (e.clone(), e.to_string()),
            (ExpectationError::AlphaOutOfRange { alpha: 0.7 }, "`alpha` must lie in (0, 0.5), got 0.7".into())
        );
        assert_eq!(validate(&raw("{cell: s r c, max: 1, alpha: 0.1}")).unwrap_err(), ExpectationError::AlphaWithoutOrder);
        assert_eq!(validate(&raw("{order: [s r a]}")).unwrap_err(), ExpectationError::OrderTooShort { cells: 1 });
    }

    #[test]
    fn cells_are_three_words_and_tolerances_not_negative() {
        let e = validate(&raw("{order: [s r a, s r]}")).unwrap_err();
        assert_eq!(e, ExpectationError::Cell(CellRefError { text: "s r".into() }));
        assert_eq!(e.to_string(), "cell `s r` must be written `STAGE ROW COLUMN`");
        assert_eq!(
            validate(&raw("{cell: s r c, value: 1, rel: -0.5}")).unwrap_err(),
            ExpectationError::NegativeTolerance { field: "rel", value: -0.5 }
        );
        assert_eq!(validate(&raw("{cell: s r c, value: 1}")).unwrap_err(), ExpectationError::NoTolerance);
        assert_eq!(validate(&raw("{cell: s r c}")).unwrap_err(), ExpectationError::NoTarget);
        assert_eq!(validate(&raw("{value: 1, abs: 1}")).unwrap_err(), ExpectationError::NoCell);
    }
}
