//! `columns!`: declares an artifact table once — its file, its columns in file order and their
//! types — and derives the typed columns, the row, the validating reader and the writer from it.

use crate::table::{ColumnData, Table, TableError};

/// A type a table column can hold.
pub trait Cell: Clone + Default {
    /// The column `name` of `t` (an error naming the file and column if it is missing or of
    /// another type).
    fn column(t: &Table, name: &str) -> Result<Vec<Self>, TableError>;
    fn data(values: Vec<Self>) -> ColumnData;
}

impl Cell for f64 {
    fn column(t: &Table, name: &str) -> Result<Vec<f64>, TableError> {
        t.get_f64(name).map(<[f64]>::to_vec)
    }
    fn data(values: Vec<f64>) -> ColumnData {
        ColumnData::F64(values)
    }
}

impl Cell for i64 {
    fn column(t: &Table, name: &str) -> Result<Vec<i64>, TableError> {
        t.get_i64(name).map(<[i64]>::to_vec)
    }
    fn data(values: Vec<i64>) -> ColumnData {
        ColumnData::I64(values)
    }
}

impl Cell for String {
    fn column(t: &Table, name: &str) -> Result<Vec<String>, TableError> {
        t.get_str(name).map(<[String]>::to_vec)
    }
    fn data(values: Vec<String>) -> ColumnData {
        ColumnData::Str(values)
    }
}

/// `columns! { /// doc  pub struct Points / PointRow in "points.parquet" { object_id: String, ... } }`
/// makes `Points` (one `Vec` per column, the table as stages hold it) and `PointRow` (one value
/// per column, for building tables row by row). The field order is the file's column order, so
/// a table written through it always has the same bytes.
#[macro_export]
macro_rules! columns {
    (
        $(#[$doc:meta])*
        pub struct $table:ident / $row:ident in $file:literal {
            $($(#[$fdoc:meta])* $field:ident: $ty:ty),+ $(,)?
        }
    ) => {
        $(#[$doc])*
        #[derive(Debug, Clone, Default, PartialEq)]
        pub struct $table {
            $($(#[$fdoc])* pub $field: Vec<$ty>,)+
        }

        #[doc = concat!("One row of [`", stringify!($table), "`].")]
        #[derive(Debug, Clone, Default, PartialEq)]
        pub struct $row {
            $($(#[$fdoc])* pub $field: $ty,)+
        }

        impl $table {
            /// The file the table is stored in, inside its artifact folder.
            pub const FILE: &'static str = $file;
            /// The column names, in file order.
            pub const COLUMNS: &'static [&'static str] = &[$(stringify!($field)),+];

            pub fn rows(&self) -> usize {
                [$(self.$field.len()),+][0]
            }
            pub fn push(&mut self, row: $row) {
                $(self.$field.push(row.$field);)+
            }
            pub fn row(&self, i: usize) -> $row {
                $row { $($field: self.$field[i].clone(),)+ }
            }
            /// The rows `rows`, in that order.
            pub fn select(&self, rows: &[usize]) -> Self {
                $table { $($field: rows.iter().map(|&r| self.$field[r].clone()).collect(),)+ }
            }
            /// Appends the rows of `other`.
            pub fn extend(&mut self, other: &Self) {
                $(self.$field.extend_from_slice(&other.$field);)+
            }
            /// Every column of `t`, each of its declared type; other columns are ignored.
            pub fn from_table(t: &$crate::Table) -> Result<Self, $crate::TableError> {
                Ok($table { $($field: <$ty as $crate::schema::define::Cell>::column(t, stringify!($field))?,)+ })
            }
            pub fn to_table(&self) -> $crate::Table {
                $crate::Table::new()
                    $(.with(stringify!($field), <$ty as $crate::schema::define::Cell>::data(self.$field.clone())))+
            }
            /// Reads `FILE` in the artifact folder `dir`.
            pub fn read(dir: &std::path::Path) -> Result<Self, $crate::TableError> {
                Self::from_table(&$crate::Table::read_parquet(&dir.join(Self::FILE))?)
            }
            /// Writes `FILE` into the artifact folder `dir`.
            pub fn write(&self, dir: &std::path::Path) -> Result<(), $crate::TableError> {
                self.to_table().write_parquet(&dir.join(Self::FILE))
            }
        }

        impl FromIterator<$row> for $table {
            fn from_iter<I: IntoIterator<Item = $row>>(rows: I) -> Self {
                let mut t = $table::default();
                for row in rows {
                    t.push(row);
                }
                t
            }
        }
    };
}
