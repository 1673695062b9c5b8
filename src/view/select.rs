//! What a plot draws: the rows a `--where` keeps (numbers matched within a
//! relative tolerance), grouped into curves by `--by` with short legend
//! labels, decimated to the plot's width.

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

/// How close a `--where` number must be to a column's value to match it:
/// relative to the larger magnitude of the two, so `zeta=0.05` matches the
/// 0.049999999999999996 that a computed column holds, and 0 matches only 0.
pub const WHERE_TOLERANCE: f64 = 1e-9;

/// Whether `x` matches the `--where` number `want` (see [`WHERE_TOLERANCE`]).
pub fn matches(x: f64, want: f64) -> bool {
    x == want || (x - want).abs() <= WHERE_TOLERANCE * x.abs().max(want.abs())
}

/// The values nearest `want` on either side, for the message of a number
/// that matches none of `values` (sorted, finite).
fn nearest(values: &[f64], want: f64) -> String {
    let below = values.iter().rev().find(|&&v| v < want);
    let above = values.iter().find(|&&v| v > want);
    match (below, above) {
        (Some(b), Some(a)) => format!(
            "the nearest are {} and {}",
            format_number(*b),
            format_number(*a)
        ),
        (Some(b), None) => format!("the largest is {}", format_number(*b)),
        (None, Some(a)) => format!("the smallest is {}", format_number(*a)),
        (None, None) => "it has no value".into(),
    }
}

/// One column's `--where`: the numbers (or category indices) a row may
/// hold, any of them.
enum Test {
    /// Numbers, matched within [`WHERE_TOLERANCE`].
    Num(Vec<f64>),
    /// Category indices, matched exactly.
    Cat(Vec<f64>),
}

/// The rows of columns `wanted` that the conditions keep. Conditions on
/// one column are alternatives (`c=0.1,0.3`: c is 0.1 or 0.3), conditions
/// on different columns all hold. A number matches the column's values
/// within [`WHERE_TOLERANCE`]; one that matches none of them is an error
/// that names the nearest ones, as is a category that is not one of the
/// names. The returned conditions say which values matched. Only the row
/// groups whose statistics can hold a matched value are read.
pub fn select(
    table: &Table,
    wanted: &[String],
    conds: &[Cond],
) -> Result<(Vec<Values>, Vec<Cond>), ViewError> {
    for w in wanted {
        table.index(w)?;
    }
    let grid = table_grid(table);
    // The columns in the order of their first condition, each with its values.
    let mut columns_asked: Vec<(&str, Vec<&str>)> = Vec::new();
    for c in conds {
        table.index(&c.column)?;
        match columns_asked.iter_mut().find(|(n, _)| *n == c.column) {
            Some((_, v)) if !v.contains(&c.value.as_str()) => v.push(&c.value),
            Some(_) => {}
            None => columns_asked.push((&c.column, vec![&c.value])),
        }
    }
    let spec = |name: &str, values: &[&str]| format!("{name}={}", values.join(","));
    let mut resolved = Vec::new();
    let mut bounds = Vec::new();
    let mut available = Vec::new();
    let mut tests = Vec::new();
    for (name, asked) in &columns_asked {
        let values = column_values(table, grid.as_ref(), name)?;
        match &values {
            Values::Num(v) => {
                let finite: Vec<f64> = v.iter().copied().filter(|x| x.is_finite()).collect();
                let mut wants = Vec::new();
                let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
                for text in asked {
                    let want: f64 = text.parse().map_err(|_| {
                        ViewError::Usage(format!(
                            "--where {name}={text}: not a number (the column is numeric)"
                        ))
                    })?;
                    let hits: Vec<f64> = finite
                        .iter()
                        .copied()
                        .filter(|&x| matches(x, want))
                        .collect();
                    if hits.is_empty() {
                        return Err(ViewError::NoMatch {
                            spec: format!("{name}={text}"),
                            values: format!(
                                "{name} has no value within {WHERE_TOLERANCE:e} (relative) of \
                                 {text}: {} ({name} has {})",
                                nearest(&finite, want),
                                list(&values)
                            ),
                        });
                    }
                    for &h in &hits {
                        lo = lo.min(h);
                        hi = hi.max(h);
                    }
                    let shown = if hits.len() == 1 { hits[0] } else { want };
                    resolved.push(Cond {
                        column: (*name).to_owned(),
                        value: format_number(shown),
                    });
                    wants.push(want);
                }
                bounds.push(((*name).to_owned(), lo, hi));
                tests.push(Test::Num(wants));
            }
            Values::Cat(_, names) => {
                let mut idx = Vec::new();
                for text in asked {
                    match names.iter().position(|n| n == text) {
                        Some(i) => idx.push(i as f64),
                        None => {
                            return Err(ViewError::NoMatch {
                                spec: format!("{name}={text}"),
                                values: format!("{name} has {}", list(&values)),
                            });
                        }
                    }
                    resolved.push(Cond {
                        column: (*name).to_owned(),
                        value: (*text).to_owned(),
                    });
                }
                tests.push(Test::Cat(idx));
            }
        }
        available.push((*name, values));
    }
    let mut names: Vec<String> = wanted.to_vec();
    for (c, _) in &columns_asked {
        if !names.iter().any(|n| n == c) {
            names.push((*c).to_owned());
        }
    }
    let columns = table.read(&names, &bounds)?;
    let n = columns.first().map_or(0, Values::len);
    let tested: Vec<(&Values, &Test)> = columns_asked
        .iter()
        .zip(&tests)
        .map(|((c, _), t)| {
            (
                &columns[names.iter().position(|x| x == c).expect("read")],
                t,
            )
        })
        .collect();
    let keep: Vec<usize> = (0..n)
        .filter(|&r| {
            tested.iter().all(|(col, test)| {
                let x = col.num(r);
                match test {
                    Test::Num(w) => w.iter().any(|&w| matches(x, w)),
                    Test::Cat(w) => w.contains(&x),
                }
            })
        })
        .collect();
    if keep.is_empty() && !conds.is_empty() {
        let spec: Vec<String> = columns_asked.iter().map(|(n, v)| spec(n, v)).collect();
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

/// The resolved conditions as one `--where`: `c=0.1,0.3,k=1`.
pub fn describe(conds: &[Cond]) -> String {
    let mut out = String::new();
    let mut last: Option<&str> = None;
    for c in conds {
        if !out.is_empty() {
            out.push(',');
        }
        if last != Some(c.column.as_str()) {
            out.push_str(&c.column);
            out.push('=');
        }
        out.push_str(&c.value);
        last = Some(&c.column);
    }
    out
}

/// `v` rounded to `digits` significant digits, as short text (`0.02`,
/// `1.5e-5`).
fn round_sig(v: f64, digits: usize) -> String {
    if v == 0.0 || !v.is_finite() {
        return format_number(v);
    }
    let e = format!("{:.*e}", digits.saturating_sub(1), v);
    // Through f64 and back, so trailing zeros go and the form is the shortest.
    format_number(e.parse().expect("a formatted number parses"))
}

/// Legend labels of the numbers `values`: each in the fewest significant
/// digits (at most 6) that keep float noise out (`0.019999999999993932`
/// reads `0.02`: it is within 1e-9, relative, of that), with more digits
/// where two values would otherwise read the same.
pub fn legend_labels(values: &[f64]) -> Vec<String> {
    let noise_free = |v: f64| -> usize {
        (1..=6)
            .find(|&d| {
                let r: f64 = round_sig(v, d).parse().unwrap_or(f64::NAN);
                matches(r, v)
            })
            .unwrap_or(6)
    };
    let mut digits: Vec<usize> = values.iter().map(|&v| noise_free(v)).collect();
    loop {
        let labels: Vec<String> = values
            .iter()
            .zip(&digits)
            .map(|(&v, &d)| round_sig(v, d))
            .collect();
        let mut grew = false;
        for i in 0..values.len() {
            let clash = (0..values.len())
                .any(|j| j != i && labels[j] == labels[i] && values[j] != values[i]);
            if clash && digits[i] < 17 {
                digits[i] += 1;
                grew = true;
            }
        }
        if !grew {
            return labels;
        }
    }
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
            if let Values::Num(_) = b {
                let keys: Vec<f64> = groups.iter().map(|g| g.0).collect();
                for (g, l) in groups.iter_mut().zip(legend_labels(&keys)) {
                    g.1 = l;
                }
            }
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

#[cfg(test)]
mod label_tests {
    use super::*;

    /// Float noise goes, distinct values stay distinct, a value that needs
    /// its digits keeps up to 6 of them.
    #[test]
    fn legend_labels_are_short_and_distinct() {
        assert_eq!(
            legend_labels(&[0.0, 0.019999999999993932, 0.04, 0.06000000000000001]),
            ["0", "0.02", "0.04", "0.06"]
        );
        assert_eq!(legend_labels(&[1.0, 1.0000001]), ["1", "1.0000001"]);
        assert_eq!(legend_labels(&[1.23456789, 2.0]), ["1.23457", "2"]);
        assert_eq!(
            legend_labels(&[1e-5, 2.5e-5, 1e6]),
            ["1e-5", "2.5e-5", "1e6"]
        );
        assert!(matches(0.049999999999999996, 0.05));
        assert!(!matches(0.0500001, 0.05));
        assert!(matches(0.0, 0.0) && !matches(1e-300, 0.0));
    }
}
