//! `msd-sweep inspect`: what a result holds, from its footers (rows, row
//! groups, each column's range, nulls and bytes from the statistics, without
//! reading the data), the grid text that made it and its axes, and the
//! damping-class counts (the one column read, a byte per row at most).

use serde::Serialize;

use super::select::table_grid;
use super::table::{Table, Values, ViewError};
use parquet::file::statistics::Statistics;

/// One column as the footers describe it.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct ColumnInfo {
    /// Its name.
    pub name: String,
    /// Its unit (`""` when none).
    pub unit: String,
    /// Its Arrow type.
    pub data_type: String,
    /// The smallest and largest value in the statistics (numbers, or text
    /// for strings), `None` when no row group has them.
    pub min: Option<serde_json::Value>,
    /// See [`ColumnInfo::min`].
    pub max: Option<serde_json::Value>,
    /// Nulls, summed over the row groups.
    pub nulls: u64,
    /// Compressed bytes on disk, summed over the row groups.
    pub bytes: u64,
}

/// One axis of the grid.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct AxisInfo {
    /// The parameter.
    pub name: String,
    /// Its unit.
    pub unit: String,
    /// Values.
    pub len: usize,
    /// The first and last values.
    pub min: f64,
    /// See [`AxisInfo::min`]; for a sampled parameter, the least and the
    /// largest value its distribution can give in a design.
    pub max: f64,
    /// The distribution of a parameter a design samples (`uniform(0.01,
    /// 0.1)`); `None` for a grid axis.
    pub sampled: Option<String>,
}

/// What `inspect` reports.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct Report {
    /// The path inspected.
    pub path: String,
    /// Its files (one, or a dataset directory's parts).
    pub files: usize,
    /// Rows in all.
    pub rows: u64,
    /// Row groups in all.
    pub row_groups: usize,
    /// Bytes of the files.
    pub bytes: u64,
    /// The grid text, when msd-sweep wrote the file.
    pub grid: Option<String>,
    /// The version that wrote it.
    pub version: Option<String>,
    /// The grid's axes (none when the grid is unknown).
    pub axes: Vec<AxisInfo>,
    /// The sampled design, in a line, when the grid has one.
    pub design: Option<String>,
    /// Rows per damping class, when the table has `damping_class`.
    pub damping_classes: Vec<(String, u64)>,
    /// Every column.
    pub columns: Vec<ColumnInfo>,
}

/// A float for JSON, which has no infinities: those as `"inf"`, `"-inf"`.
fn float(x: f64) -> serde_json::Value {
    if x.is_finite() {
        serde_json::json!(x)
    } else {
        serde_json::json!(x.to_string())
    }
}

fn stat_range(s: &Statistics) -> (Option<serde_json::Value>, Option<serde_json::Value>) {
    use serde_json::json;
    match s {
        Statistics::Double(v) => (
            v.min_opt().map(|x| float(*x)),
            v.max_opt().map(|x| float(*x)),
        ),
        Statistics::Float(v) => (
            v.min_opt().map(|x| float(f64::from(*x))),
            v.max_opt().map(|x| float(f64::from(*x))),
        ),
        Statistics::Int32(v) => (v.min_opt().map(|x| json!(x)), v.max_opt().map(|x| json!(x))),
        Statistics::Int64(v) => (v.min_opt().map(|x| json!(x)), v.max_opt().map(|x| json!(x))),
        Statistics::ByteArray(v) => (
            v.min_opt()
                .map(|x| json!(String::from_utf8_lossy(x.data()))),
            v.max_opt()
                .map(|x| json!(String::from_utf8_lossy(x.data()))),
        ),
        _ => (None, None),
    }
}

fn order(a: &serde_json::Value, b: &serde_json::Value) -> std::cmp::Ordering {
    let num = |v: &serde_json::Value| {
        v.as_f64().or_else(|| {
            v.as_str()
                .and_then(|s| s.parse::<f64>().ok().filter(|x| x.is_infinite()))
        })
    };
    match (num(a), num(b)) {
        (Some(x), Some(y)) => x.total_cmp(&y),
        _ => a.to_string().cmp(&b.to_string()),
    }
}

/// The report of the table at `table`, after checking the CRC-32 of every
/// page of its files (`crate::verify`): the report's ranges come from
/// the footers' statistics, which a damaged page would contradict unseen.
///
/// # Errors
///
/// [`ViewError::Damaged`] for the first damaged file, with its first damaged
/// page; [`ViewError::Open`] when a file cannot be read.
pub fn inspect(table: &Table) -> Result<Report, ViewError> {
    for file in &table.files {
        let report = crate::verify::verify_file(file).map_err(|e| ViewError::Open {
            path: file.clone(),
            reason: e.to_string(),
        })?;
        if let Some(reason) = report.problems().into_iter().next() {
            return Err(ViewError::Damaged {
                path: file.clone(),
                reason,
            });
        }
    }
    let names = table.names();
    let mut columns: Vec<ColumnInfo> = names
        .iter()
        .map(|n| ColumnInfo {
            name: n.clone(),
            unit: table.unit(n),
            data_type: table
                .schema
                .field_with_name(n)
                .map(|f| f.data_type().to_string())
                .unwrap_or_default(),
            min: None,
            max: None,
            nulls: 0,
            bytes: 0,
        })
        .collect();
    let mut row_groups = 0;
    for meta in &table.metadata {
        row_groups += meta.num_row_groups();
        for rg in meta.row_groups() {
            for (c, info) in rg.columns().iter().zip(columns.iter_mut()) {
                info.bytes += c.compressed_size() as u64;
                if let Some(s) = c.statistics() {
                    info.nulls += s.null_count_opt().unwrap_or(0);
                    // A u64 column (`point`) is stored as INT64: its
                    // statistics read as i64, which is exact below 2^63.
                    let (lo, hi) = stat_range(s);
                    if let Some(lo) = lo
                        && info.min.as_ref().is_none_or(|m| order(&lo, m).is_lt())
                    {
                        info.min = Some(lo);
                    }
                    if let Some(hi) = hi
                        && info.max.as_ref().is_none_or(|m| order(&hi, m).is_gt())
                    {
                        info.max = Some(hi);
                    }
                }
            }
        }
    }
    let grid_text = table.grid_text();
    let version = table.metadata[0]
        .file_metadata()
        .key_value_metadata()
        .and_then(|kv| {
            kv.iter()
                .find(|k| k.key == crate::table::META_VERSION)
                .and_then(|k| k.value.clone())
        });
    let grid = table_grid(table);
    let axes = grid
        .as_ref()
        .map(|g| {
            // As the grid gave them: a frequency given in Hz as `f_hz`.
            g.given_axes()
                .iter()
                .enumerate()
                .map(|(i, a)| {
                    let dist = g.design.as_ref().and_then(|d| {
                        let k = d.parameters.iter().position(|&p| p == i)?;
                        Some(&d.dists[k])
                    });
                    match dist {
                        Some(dist) => AxisInfo {
                            name: a.name.to_owned(),
                            unit: a.unit.to_owned(),
                            len: g.design.as_ref().map_or(0, |d| d.points as usize),
                            min: dist.quantile(0.0),
                            max: dist.quantile(1.0),
                            sampled: Some(crate::grid::dist_text(dist)),
                        },
                        None => AxisInfo {
                            name: a.name.to_owned(),
                            unit: a.unit.to_owned(),
                            len: a.values.len(),
                            min: a.values.iter().copied().fold(f64::INFINITY, f64::min),
                            max: a.values.iter().copied().fold(f64::NEG_INFINITY, f64::max),
                            sampled: None,
                        },
                    }
                })
                .collect()
        })
        .unwrap_or_default();
    let design = grid
        .as_ref()
        .and_then(|g| g.design.as_ref().map(|d| crate::grid::describe(g, d)));
    let mut damping_classes = Vec::new();
    if names.iter().any(|n| n == "damping_class")
        && let Values::Cat(keys, cats) = table.read(&["damping_class".to_owned()], &[])?.remove(0)
    {
        let mut counts = vec![0u64; cats.len()];
        let mut nulls = 0;
        for k in keys {
            match counts.get_mut(k as usize) {
                Some(c) => *c += 1,
                None => nulls += 1,
            }
        }
        damping_classes = cats.into_iter().zip(counts).collect();
        if nulls > 0 {
            damping_classes.push(("null".into(), nulls));
        }
    }
    let bytes = table
        .files
        .iter()
        .map(|f| std::fs::metadata(f).map(|m| m.len()).unwrap_or(0))
        .sum();
    Ok(Report {
        path: table.path.display().to_string(),
        files: table.files.len(),
        rows: table.rows(),
        row_groups,
        bytes,
        grid: grid_text,
        version,
        axes,
        design,
        damping_classes,
        columns,
    })
}

/// Bytes in SI units (`605.3 MB`).
fn si_bytes(b: u64) -> String {
    let b = b as f64;
    for (unit, scale) in [("TB", 1e12), ("GB", 1e9), ("MB", 1e6), ("kB", 1e3)] {
        if b >= scale {
            return format!("{:.1} {unit}", b / scale);
        }
    }
    format!("{b} B")
}

fn show(v: &Option<serde_json::Value>) -> String {
    match v {
        None => "-".into(),
        Some(serde_json::Value::String(s)) => s.clone(),
        Some(x) => match x.as_f64() {
            Some(f) if x.is_f64() => {
                let s = super::table::format_number(f);
                if s.len() <= 14 { s } else { format!("{f:.6e}") }
            }
            _ => x.to_string(),
        },
    }
}

impl Report {
    /// The human-readable report.
    pub fn text(&self) -> String {
        use std::fmt::Write;
        let mut s = String::new();
        let _ = writeln!(
            s,
            "{}: {} rows in {} row groups, {} file{}, {}",
            self.path,
            self.rows,
            self.row_groups,
            self.files,
            if self.files == 1 { "" } else { "s" },
            si_bytes(self.bytes)
        );
        match &self.grid {
            Some(g) => {
                let _ = writeln!(
                    s,
                    "\ngrid (msd-sweep {}):",
                    self.version.as_deref().unwrap_or("?")
                );
                for line in g.lines() {
                    let _ = writeln!(s, "  {line}");
                }
            }
            None => {
                let _ = writeln!(
                    s,
                    "\ngrid: unknown (not written by msd-sweep: no msd-sweep.grid metadata)"
                );
            }
        }
        if !self.axes.is_empty() {
            let _ = writeln!(s, "\naxes (slowest first):");
            for a in &self.axes {
                if let Some(dist) = &a.sampled {
                    let _ = writeln!(s, "  {:<12}  sampled  {dist} {}", a.name, a.unit);
                    continue;
                }
                let _ = writeln!(
                    s,
                    "  {:<12} {:>8} values  {} … {} {}",
                    a.name,
                    a.len,
                    super::table::format_number(a.min),
                    super::table::format_number(a.max),
                    a.unit
                );
            }
            if let Some(d) = &self.design {
                let _ = writeln!(s, "design: {d}");
            }
        }
        if !self.damping_classes.is_empty() {
            let _ = writeln!(s, "\ndamping classes:");
            for (c, n) in &self.damping_classes {
                let _ = writeln!(s, "  {c:<18} {n:>12}");
            }
        }
        let _ = writeln!(s, "\ncolumns (ranges from the statistics):");
        let _ = writeln!(
            s,
            "  {:<28} {:>14} {:>14} {:>10} {:>10}  unit",
            "name", "min", "max", "nulls", "bytes"
        );
        for c in &self.columns {
            let _ = writeln!(
                s,
                "  {:<28} {:>14} {:>14} {:>10} {:>10}  {}",
                c.name,
                show(&c.min),
                show(&c.max),
                c.nulls,
                si_bytes(c.bytes),
                c.unit
            );
        }
        s
    }
}
