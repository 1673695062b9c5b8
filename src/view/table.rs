//! Reading a result back for a look: a Parquet file or a dataset directory
//! of parts, only the columns asked for, and only the row groups whose
//! statistics can hold the rows a `--where` keeps.

use std::fs::File;
use std::path::{Path, PathBuf};
use std::sync::Arc;

#[cfg(feature = "cli")]
use arrow_array::Array;
use arrow_array::RecordBatch;
#[cfg(feature = "cli")]
use arrow_array::cast::AsArray;
#[cfg(feature = "cli")]
use arrow_array::types::{Float64Type, UInt64Type};
#[cfg(feature = "cli")]
use arrow_schema::DataType;
use arrow_schema::SchemaRef;
use parquet::arrow::ProjectionMask;
use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;
use parquet::file::metadata::ParquetMetaData;
#[cfg(feature = "cli")]
use parquet::file::statistics::Statistics;

use crate::table::META_GRID;

/// Why a table could not be read as asked.
#[derive(Debug, thiserror::Error)]
pub enum ViewError {
    /// The path is neither a Parquet file nor a directory of parts.
    #[error("{}: {reason}", .path.display())]
    Open {
        /// The path.
        path: PathBuf,
        /// What is wrong.
        reason: String,
    },
    /// A column that the table does not have.
    #[error("no column {name:?} in {}; its columns: {}", .path.display(), .columns.join(", "))]
    UnknownColumn {
        /// The name asked for.
        name: String,
        /// The table.
        path: PathBuf,
        /// Every column it has.
        columns: Vec<String>,
    },
    /// A `--where` that keeps no row, with the values the columns have.
    #[error("--where {spec} matches no row; {values}")]
    NoMatch {
        /// The conditions.
        spec: String,
        /// What values exist, per column.
        values: String,
    },
    /// A command line that cannot be used (a bad `--where`, a heat map cell
    /// with several rows, ...).
    #[error("{0}")]
    Usage(String),
    /// A table that cannot be used as asked: not the design an analysis
    /// needs, nulls where a value is needed, rows missing.
    #[error("{0}")]
    Data(String),
    /// The figure could not be drawn.
    #[error("cannot draw the figure: {0}")]
    Draw(String),
    /// A figure that cannot be written where asked: a missing or read-only
    /// directory, a failed write.
    #[error("cannot write {}: {reason}", .path.display())]
    Write {
        /// The file asked for.
        path: PathBuf,
        /// What is wrong (`the directory out does not exist`).
        reason: String,
    },
    /// A page whose CRC-32 does not match: the file was changed after it
    /// was written.
    #[error("{}: damaged: {reason}; `msd-sweep verify {}` reports every damaged page", .path.display(), .path.display())]
    Damaged {
        /// The file.
        path: PathBuf,
        /// What was found.
        reason: String,
    },
    /// Reading failed part-way.
    #[error("{}: {source}", .path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// What failed.
        #[source]
        source: parquet::errors::ParquetError,
    },
}

/// A Parquet file, or the parts of a dataset directory, read as one table.
pub struct Table {
    /// Where it was opened from.
    pub path: PathBuf,
    /// Its files, in order (one for a file; the `part-*.parquet` of a
    /// directory by name).
    pub files: Vec<PathBuf>,
    /// Each file's footer.
    pub metadata: Vec<Arc<ParquetMetaData>>,
    /// The Arrow schema (of the first file).
    pub schema: SchemaRef,
}

#[cfg(feature = "cli")]
/// One column's values: numbers (nulls as NaN) or categories.
#[derive(Clone, Debug, PartialEq)]
pub enum Values {
    /// Float, integer (`point`) columns, as f64; a null is NaN.
    Num(Vec<f64>),
    /// A dictionary column (`damping_class`): each row's index into
    /// `names`; `u32::MAX` for null.
    Cat(Vec<u32>, Vec<String>),
}

#[cfg(feature = "cli")]
impl Values {
    /// Rows.
    pub fn len(&self) -> usize {
        match self {
            Values::Num(v) => v.len(),
            Values::Cat(v, _) => v.len(),
        }
    }

    /// Whether it has no rows.
    #[cfg(feature = "internals")]
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Row `i` as a number (a category's index), NaN for null.
    pub fn num(&self, i: usize) -> f64 {
        match self {
            Values::Num(v) => v[i],
            Values::Cat(v, _) if v[i] == u32::MAX => f64::NAN,
            Values::Cat(v, _) => f64::from(v[i]),
        }
    }

    /// Row `i` as text, as a legend shows it.
    pub fn label(&self, i: usize) -> String {
        match self {
            Values::Num(v) => format_number(v[i]),
            Values::Cat(v, names) => names
                .get(v[i] as usize)
                .cloned()
                .unwrap_or_else(|| "null".into()),
        }
    }
}

#[cfg(feature = "cli")]
/// A number as short as it reads back the same (`0.5`, `1e-6`).
pub fn format_number(v: f64) -> String {
    if v.is_nan() {
        return "null".into();
    }
    let s = format!("{v}");
    let e = format!("{v:e}");
    if e.len() < s.len() { e } else { s }
}

#[cfg(feature = "cli")]
/// One `--where` condition: a column and the value wanted (a number, or a
/// category's name).
#[derive(Clone, Debug, PartialEq)]
pub struct Cond {
    /// The column.
    pub column: String,
    /// The value as given.
    pub value: String,
}

#[cfg(feature = "cli")]
/// Parses a `--where` into conditions: `COLUMN=VALUE` pairs separated by
/// commas, where a bare value after a comma is one more value of the column
/// before it. `"c=0.1,0.3,k=1"` is c in {0.1, 0.3} and k = 1; the
/// conditions of one column are alternatives, those of different columns
/// all hold (see [`crate::view::select::select`]).
pub fn parse_where(spec: &str) -> Result<Vec<Cond>, ViewError> {
    let mut out: Vec<Cond> = Vec::new();
    for part in spec.split(',').map(str::trim).filter(|s| !s.is_empty()) {
        let bad = |why: &str| {
            ViewError::Usage(format!(
                "--where {spec}: {part:?} {why} (as in --where \"c=0.1,0.3,k=1\": \
                 c is 0.1 or 0.3, and k is 1)"
            ))
        };
        let (column, value) = match part.split_once('=') {
            Some((c, v)) => (c.trim().to_owned(), v.trim().to_owned()),
            None => match out.last() {
                Some(prev) => (prev.column.clone(), part.to_owned()),
                None => return Err(bad("is not COLUMN=VALUE")),
            },
        };
        if column.is_empty() {
            return Err(bad("has no column before its ="));
        }
        if value.is_empty() || value.contains('=') {
            return Err(bad("is not COLUMN=VALUE"));
        }
        out.push(Cond { column, value });
    }
    Ok(out)
}

impl Table {
    /// Opens a Parquet file, or every `part-*.parquet` of a directory.
    pub fn open(path: &Path) -> Result<Table, ViewError> {
        let open_err = |reason: String| ViewError::Open {
            path: path.to_owned(),
            reason,
        };
        let files = if path.is_dir() {
            let mut parts: Vec<PathBuf> = std::fs::read_dir(path)
                .map_err(|e| open_err(e.to_string()))?
                .flatten()
                .map(|e| e.path())
                .filter(|p| {
                    let n = p.file_name().unwrap_or_default().to_string_lossy();
                    n.ends_with(".parquet") && !n.starts_with('.') && !n.starts_with('_')
                })
                .collect();
            parts.sort();
            if parts.is_empty() {
                return Err(open_err("a directory without Parquet files".into()));
            }
            parts
        } else if path.exists() {
            vec![path.to_owned()]
        } else {
            return Err(open_err("no such file or directory".into()));
        };
        let mut metadata = Vec::new();
        let mut schema = None;
        for f in &files {
            let file = File::open(f).map_err(|e| ViewError::Open {
                path: f.clone(),
                reason: e.to_string(),
            })?;
            let b =
                ParquetRecordBatchReaderBuilder::try_new(file).map_err(|e| ViewError::Open {
                    path: f.clone(),
                    reason: format!("not a readable Parquet file ({e})"),
                })?;
            metadata.push(b.metadata().clone());
            schema.get_or_insert_with(|| b.schema().clone());
        }
        Ok(Table {
            path: path.to_owned(),
            files,
            metadata,
            schema: schema.expect("at least one file"),
        })
    }

    /// Every column's name.
    pub fn names(&self) -> Vec<String> {
        self.schema
            .fields()
            .iter()
            .map(|f| f.name().clone())
            .collect()
    }

    /// The index of column `name`, or the error that lists the columns.
    pub fn index(&self, name: &str) -> Result<usize, ViewError> {
        self.schema
            .index_of(name)
            .map_err(|_| ViewError::UnknownColumn {
                name: name.to_owned(),
                path: self.path.clone(),
                columns: self.names(),
            })
    }

    #[cfg(feature = "cli")]
    /// A column's unit, from its field's metadata (`""` when none).
    pub fn unit(&self, name: &str) -> String {
        self.schema
            .field_with_name(name)
            .ok()
            .and_then(|f| f.metadata().get("unit").cloned())
            .unwrap_or_default()
    }

    /// The grid text the table was written from, when msd-sweep wrote it.
    pub fn grid_text(&self) -> Option<String> {
        let kv = self.metadata[0].file_metadata().key_value_metadata()?;
        kv.iter()
            .find(|k| k.key == META_GRID)
            .and_then(|k| k.value.clone())
    }

    /// Rows in all files.
    pub fn rows(&self) -> u64 {
        self.metadata
            .iter()
            .map(|m| m.file_metadata().num_rows() as u64)
            .sum()
    }

    #[cfg(feature = "cli")]
    /// Columns `names` (each once), of the rows that `keep` holds, reading
    /// only the row groups whose statistics allow the ranges in `bounds`
    /// (column, inclusive min and max).
    pub fn read(
        &self,
        names: &[String],
        bounds: &[(String, f64, f64)],
    ) -> Result<Vec<Values>, ViewError> {
        let indices: Vec<usize> = names
            .iter()
            .map(|n| self.index(n))
            .collect::<Result<_, _>>()?;
        let mut out: Vec<Values> = indices
            .iter()
            .map(|&i| match self.schema.field(i).data_type() {
                DataType::Dictionary(..) => Values::Cat(Vec::new(), Vec::new()),
                _ => Values::Num(Vec::new()),
            })
            .collect();
        let bound_cols: Vec<(usize, f64, f64)> = bounds
            .iter()
            .map(|(n, lo, hi)| Ok((self.index(n)?, *lo, *hi)))
            .collect::<Result<_, ViewError>>()?;
        for (file, meta) in self.files.iter().zip(&self.metadata) {
            let groups: Vec<usize> = (0..meta.num_row_groups())
                .filter(|&g| {
                    bound_cols.iter().all(|&(c, lo, hi)| {
                        let rg = meta.row_group(g);
                        match rg.columns().get(c).and_then(|cc| cc.statistics()) {
                            Some(Statistics::Double(s)) => match (s.min_opt(), s.max_opt()) {
                                (Some(&min), Some(&max)) => !(max < lo || min > hi),
                                _ => true,
                            },
                            _ => true,
                        }
                    })
                })
                .collect();
            if groups.is_empty() {
                continue;
            }
            for batch in batches(file, &indices, Some(groups))? {
                append(&batch?, names, &mut out);
            }
        }
        Ok(out)
    }
}

impl Table {
    /// Every row of columns `names`, in file order, handed to `each` in
    /// record batches of up to 2^16 rows (projected: look columns up by
    /// name); memory stays at one batch whatever the table's size.
    pub fn stream(
        &self,
        names: &[String],
        mut each: impl FnMut(&RecordBatch) -> Result<(), ViewError>,
    ) -> Result<(), ViewError> {
        let indices: Vec<usize> = names
            .iter()
            .map(|n| self.index(n))
            .collect::<Result<_, _>>()?;
        for file in &self.files {
            for batch in batches(file, &indices, None)? {
                each(&batch?)?;
            }
        }
        Ok(())
    }
}

/// The record batches of columns `indices` of `file` (of its row groups
/// `groups`, or all), up to 2^16 rows each.
fn batches(
    file: &Path,
    indices: &[usize],
    groups: Option<Vec<usize>>,
) -> Result<impl Iterator<Item = Result<RecordBatch, ViewError>>, ViewError> {
    let read_err = |source| read_error(file, source);
    let f = File::open(file).map_err(|e| ViewError::Open {
        path: file.to_owned(),
        reason: e.to_string(),
    })?;
    let b = ParquetRecordBatchReaderBuilder::try_new(f).map_err(read_err)?;
    let mask = ProjectionMask::roots(b.parquet_schema(), indices.iter().copied());
    let b = b.with_projection(mask).with_batch_size(1 << 16);
    let b = match groups {
        Some(g) => b.with_row_groups(g),
        None => b,
    };
    let reader = b.build().map_err(read_err)?;
    let path = file.to_owned();
    Ok(reader.map(move |batch| batch.map_err(|e| read_error(&path, e.into()))))
}

/// The error of a failed read of `file`: [`ViewError::Damaged`] where the
/// parquet crate found a page whose CRC-32 does not match (it checks every
/// page that carries one), else [`ViewError::Read`].
fn read_error(file: &Path, source: parquet::errors::ParquetError) -> ViewError {
    if source.to_string().contains("CRC checksum mismatch") {
        ViewError::Damaged {
            path: file.to_owned(),
            reason: "a page's CRC-32 does not match its bytes".into(),
        }
    } else {
        ViewError::Read {
            path: file.to_owned(),
            source,
        }
    }
}

#[cfg(feature = "cli")]
/// Appends `batch`'s columns (projected, so looked up by name) to `out`.
fn append(batch: &RecordBatch, names: &[String], out: &mut [Values]) {
    for (name, values) in names.iter().zip(out.iter_mut()) {
        let col = batch.column_by_name(name).expect("a projected column");
        match values {
            Values::Num(v) => {
                if let Some(p) = col.as_primitive_opt::<Float64Type>() {
                    v.extend(
                        (0..p.len()).map(|i| if p.is_null(i) { f64::NAN } else { p.value(i) }),
                    );
                } else if let Some(p) = col.as_primitive_opt::<UInt64Type>() {
                    v.extend((0..p.len()).map(|i| {
                        if p.is_null(i) {
                            f64::NAN
                        } else {
                            p.value(i) as f64
                        }
                    }));
                } else {
                    let c = arrow_cast_f64(col.as_ref());
                    v.extend(c);
                }
            }
            Values::Cat(keys, names) => {
                // Any key type: msd-sweep writes int8 keys, its indices int32.
                let d = col.as_any_dictionary();
                let dict = d.values().as_string::<i32>();
                let codes = d.normalized_keys();
                // Map this batch's dictionary onto the names seen so far.
                let map: Vec<u32> = (0..dict.len())
                    .map(|j| {
                        let s = dict.value(j);
                        match names.iter().position(|n| n == s) {
                            Some(p) => p as u32,
                            None => {
                                names.push(s.to_owned());
                                (names.len() - 1) as u32
                            }
                        }
                    })
                    .collect();
                keys.extend((0..d.len()).map(|i| {
                    if d.is_null(i) {
                        u32::MAX
                    } else {
                        map[codes[i]]
                    }
                }));
            }
        }
    }
}

#[cfg(feature = "cli")]
/// Other numeric types (a file msd-sweep did not write) as f64.
fn arrow_cast_f64(col: &dyn Array) -> Vec<f64> {
    use arrow_array::types::*;
    macro_rules! try_type {
        ($($t:ty),*) => {$(
            if let Some(p) = col.as_primitive_opt::<$t>() {
                return (0..p.len())
                    .map(|i| if p.is_null(i) { f64::NAN } else { p.value(i) as f64 })
                    .collect();
            }
        )*};
    }
    try_type!(
        Float32Type,
        Int8Type,
        Int16Type,
        Int32Type,
        Int64Type,
        UInt8Type,
        UInt16Type,
        UInt32Type
    );
    vec![f64::NAN; col.len()]
}

#[cfg(test)]
mod tests {
    use super::*;

    fn conds(spec: &str) -> Vec<(String, String)> {
        parse_where(spec)
            .unwrap()
            .into_iter()
            .map(|c| (c.column, c.value))
            .collect()
    }

    /// A bare value after a comma is one more value of the column before it.
    #[test]
    fn where_takes_several_values_of_a_column() {
        let p = |c: &str, v: &str| (c.to_owned(), v.to_owned());
        assert_eq!(
            conds("c=0.1,0.3,k=1"),
            vec![p("c", "0.1"), p("c", "0.3"), p("k", "1")]
        );
        assert_eq!(conds(" m = 2 , ,k=1e6"), vec![p("m", "2"), p("k", "1e6")]);
        for bad in ["0.1,c=1", "=1", "c=", "c=1=2"] {
            let e = parse_where(bad).unwrap_err().to_string();
            assert!(e.starts_with(&format!("--where {bad}:")), "{e}");
        }
    }
}
