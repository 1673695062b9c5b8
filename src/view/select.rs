//! What a plot draws: the rows a `--where` keeps, resolved to the nearest
//! value each column has, grouped into curves by `--by`, decimated to the
//! plot's width.

use super::table::{Cond, Table, Values, ViewError, format_number};
use crate::grid;

/// One curve: its legend and its points in x order.
#[derive(Clone, Debug, PartialEq)]
pub struct Curve {
    /// The legend: the y column and the `--by` value (`amplitude, c=0.5`).
    pub label: String,
    /// The y column.
    pub y: String,
    /// The `--by` value, if any.
    pub by: Option<String>,
    /// (x, y), in x order; a non-finite y (null, +inf) is a gap.
    pub points: Vec<(f64, f64)>,
}

/// The values a column has, for resolving and for the error of a `--where`
/// that matches nothing: the grid's axis when the table has a grid and the
/// column is one of its parameters, else the distinct values read.
fn column_values(
    table: &Table,
    grid: Option<&grid::Grid>,
    name: &str,
) -> Result<Values, ViewError> {
    if let Some(g) = grid {
        if let Some(i) = g.parameters().iter().position(|p| p.name == name) {
            return Ok(Values::Num(g.axes[i].clone()));
        }
        if let Some(values) = &g.fast_alias
            && g.parameters()
                .iter()
                .any(|p| p.alias.is_some_and(|a| a.name == name))
        {
            return Ok(Values::Num(values.clone()));
        }
    }
    let mut v = table.read(&[name.to_owned()], &[])?.remove(0);
    match &mut v {
        Values::Num(x) => {
            x.retain(|v| !v.is_nan());
            x.sort_by(f64::total_cmp);
            x.dedup();
        }
        Values::Cat(k, names) => {
            k.clear();
            k.extend(0..names.len() as u32);
        }
    }
    Ok(v)
}

/// The table's grid, when msd-sweep wrote it and it still parses.
pub fn table_grid(table: &Table) -> Option<grid::Grid> {
    let text = table.grid_text()?;
    grid::parse(&text, "grid", grid::Limits { max_rows: u64::MAX }).ok()
}

/// A short list of values for a message: all when few, else the first and
/// last ones.
fn list(v: &Values) -> String {
    let n = v.len();
    let show = |i| v.label(i);
    if n <= 12 {
        (0..n).map(show).collect::<Vec<_>>().join(", ")
    } else {
        let head: Vec<String> = (0..5).map(show).collect();
        let tail: Vec<String> = (n - 3..n).map(show).collect();
        format!("{}, … ({n} values) …, {}", head.join(", "), tail.join(", "))
    }
}

/// The rows of columns `wanted` that the conditions keep: a number is
/// resolved to the column's nearest value first (said in the returned
/// conditions), a category must be one of the names. Only the row groups
/// whose statistics hold the resolved values are read.
pub fn select(
    table: &Table,
    wanted: &[String],
    conds: &[Cond],
) -> Result<(Vec<Values>, Vec<Cond>), ViewError> {
    for w in wanted {
        table.index(w)?;
    }
    let grid = table_grid(table);
    let mut resolved = Vec::new();
    let mut bounds = Vec::new();
    let mut available = Vec::new();
    for c in conds {
        table.index(&c.column)?;
        let values = column_values(table, grid.as_ref(), &c.column)?;
        match &values {
            Values::Num(v) => {
                let want: f64 = c.value.parse().map_err(|_| {
                    ViewError::Usage(format!(
                        "--where {}={}: not a number (the column is numeric)",
                        c.column, c.value
                    ))
                })?;
                let nearest = v
                    .iter()
                    .copied()
                    .filter(|x| x.is_finite())
                    .min_by(|a, b| (a - want).abs().total_cmp(&(b - want).abs()));
                let value = nearest.unwrap_or(want);
                bounds.push((c.column.clone(), value, value));
                resolved.push(Cond {
                    column: c.column.clone(),
                    value: format_number(value),
                });
            }
            Values::Cat(..) => resolved.push(c.clone()),
        }
        available.push((c.column.clone(), values));
    }
    let mut names: Vec<String> = wanted.to_vec();
    for c in conds {
        if !names.contains(&c.column) {
            names.push(c.column.clone());
        }
    }
    let columns = table.read(&names, &bounds)?;
    let n = columns.first().map_or(0, Values::len);
    // Each condition as its column and the number (a category's index) a
    // row must hold: the resolved value is one the column has, written in
    // its shortest form, so it parses back to the same bits.
    let tests: Vec<(&Values, Option<f64>)> = resolved
        .iter()
        .map(|c| {
            let col = &columns[names.iter().position(|x| *x == c.column).expect("read")];
            let want = match col {
                Values::Num(_) => c.value.parse::<f64>().ok(),
                Values::Cat(_, cats) => cats.iter().position(|n| *n == c.value).map(|i| i as f64),
            };
            (col, want)
        })
        .collect();
    let keep: Vec<usize> = (0..n)
        .filter(|&r| {
            tests
                .iter()
                .all(|(col, want)| want.is_some_and(|w| col.num(r) == w))
        })
        .collect();
    if keep.is_empty() && !conds.is_empty() {
        let spec: Vec<String> = conds
            .iter()
            .map(|c| format!("{}={}", c.column, c.value))
            .collect();
        let values: Vec<String> = available
            .iter()
            .map(|(name, v)| format!("{name} has {}", list(v)))
            .collect();
        return Err(ViewError::NoMatch {
            spec: spec.join(","),
            values: values.join("; "),
        });
    }
    let picked = columns[..wanted.len()]
        .iter()
        .map(|c| match c {
            Values::Num(v) => Values::Num(keep.iter().map(|&r| v[r]).collect()),
            Values::Cat(k, names) => {
                Values::Cat(keep.iter().map(|&r| k[r]).collect(), names.clone())
            }
        })
        .collect();
    Ok((picked, resolved))
}

/// The curves of `ys` against `x`, one per y column and `by` value (in
/// ascending order of the value), each in x order and decimated to `width`
/// pixel columns (each column keeps its first, lowest, highest and last
/// point, so peaks survive).
pub fn curves(
    table: &Table,
    x: &str,
    ys: &[String],
    by: Option<&str>,
    conds: &[Cond],
    width: usize,
) -> Result<(Vec<Curve>, Vec<Cond>), ViewError> {
    let mut wanted = vec![x.to_owned()];
    wanted.extend(ys.iter().cloned());
    if let Some(b) = by {
        wanted.push(b.to_owned());
    }
    let (cols, resolved) = select(table, &wanted, conds)?;
    let n = cols[0].len();
    // Groups by the `by` value, ascending.
    let mut groups: Vec<(f64, String, Vec<usize>)> = Vec::new();
    match by {
        None => groups.push((0.0, String::new(), (0..n).collect())),
        Some(_) => {
            let b = &cols[wanted.len() - 1];
            for r in 0..n {
                let key = b.num(r);
                match groups.iter_mut().find(|g| g.0.to_bits() == key.to_bits()) {
                    Some(g) => g.2.push(r),
                    None => groups.push((key, b.label(r), vec![r])),
                }
            }
            groups.sort_by(|a, b| a.0.total_cmp(&b.0));
        }
    }
    let mut out = Vec::new();
    for (yi, y) in ys.iter().enumerate() {
        for (_, label, rows) in &groups {
            let mut pts: Vec<(f64, f64)> = rows
                .iter()
                .map(|&r| (cols[0].num(r), cols[1 + yi].num(r)))
                .filter(|p| !p.0.is_nan())
                .collect();
            pts.sort_by(|a, b| a.0.total_cmp(&b.0));
            let curve_label = match by {
                Some(b) => format!("{y}, {b}={label}"),
                None => y.clone(),
            };
            out.push(Curve {
                label: curve_label,
                y: y.clone(),
                by: by.map(|_| label.clone()),
                points: decimate(&pts, width),
            });
        }
    }
    Ok((out, resolved))
}

/// Keeps at most about four points per pixel column of `width`: the first,
/// the lowest, the highest and the last of each (in x order). A non-finite y
/// is kept wherever it is, so gaps stay gaps.
pub fn decimate(points: &[(f64, f64)], width: usize) -> Vec<(f64, f64)> {
    if points.len() <= 4 * width.max(1) {
        return points.to_vec();
    }
    let (x0, x1) = (points[0].0, points[points.len() - 1].0);
    let span = x1 - x0;
    if span.is_nan() || span <= 0.0 {
        return points.to_vec();
    }
    let bucket = |x: f64| {
        (((x - x0) / span) * width as f64)
            .floor()
            .min(width as f64 - 1.0) as usize
    };
    let mut out = Vec::with_capacity(4 * width);
    let mut i = 0;
    while i < points.len() {
        let b = bucket(points[i].0);
        let mut j = i;
        while j < points.len() && bucket(points[j].0) == b {
            j += 1;
        }
        let run = &points[i..j];
        let mut keep: Vec<usize> = vec![0, run.len() - 1];
        let finite = |k: &usize| run[*k].1.is_finite();
        if let Some(lo) = (0..run.len())
            .filter(finite)
            .min_by(|a, b| run[*a].1.total_cmp(&run[*b].1))
        {
            keep.push(lo);
        }
        if let Some(hi) = (0..run.len())
            .filter(finite)
            .max_by(|a, b| run[*a].1.total_cmp(&run[*b].1))
        {
            keep.push(hi);
        }
        keep.extend((0..run.len()).filter(|k| !run[*k].1.is_finite()));
        keep.sort_unstable();
        keep.dedup();
        out.extend(keep.into_iter().map(|k| run[k]));
        i = j;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn decimation_keeps_the_peaks_and_the_gaps() {
        // A sharp peak of one sample among 10 000, and a gap.
        let mut pts: Vec<(f64, f64)> = (0..10_000).map(|i| (i as f64, (i % 7) as f64)).collect();
        pts[4321].1 = 100.0;
        pts[777].1 = f64::INFINITY;
        let d = decimate(&pts, 100);
        assert!(d.len() <= 4 * 100 + 1, "{}", d.len());
        assert!(d.contains(&(4321.0, 100.0)));
        assert!(d.contains(&(777.0, f64::INFINITY)));
        assert_eq!(d.first(), pts.first());
        assert_eq!(d.last(), pts.last());
        assert!(d.windows(2).all(|w| w[0].0 < w[1].0), "x order kept");
        // Short curves are left alone.
        assert_eq!(decimate(&pts[..300], 100), pts[..300].to_vec());
    }
}
