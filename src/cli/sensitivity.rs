//! `msd-sweep sensitivity`: Sobol′ or Morris indices of a finished
//! saltelli or morris sweep, printed as a table, as JSON, or written to
//! Parquet.

use std::path::PathBuf;

use clap::Args;
use serde_json::{Map, Value, json};

use super::view::view_exit;
use super::{fail, out};
use crate::error::exit;
use crate::view::indices::{self, Indices, Method, Request};

/// The arguments of `sensitivity`.
#[derive(Args, Debug)]
pub(super) struct SensitivityArgs {
    /// The Parquet file or dataset directory of a saltelli or morris sweep.
    input: PathBuf,
    /// An output column to analyse (repeat for several); default: every
    /// float output column without nulls.
    #[arg(long = "y", value_name = "COL")]
    y: Vec<String>,
    /// Bootstrap resamples of the confidence intervals.
    #[arg(long, default_value_t = 100)]
    resamples: usize,
    /// Confidence level of the intervals.
    #[arg(long, default_value_t = 0.95, value_parser = level)]
    conf: f64,
    /// Seed of the bootstrap resamples.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Replace nulls with this value (a null is an error without it).
    #[arg(long, value_name = "VALUE", allow_hyphen_values = true)]
    fill: Option<f64>,
    /// Print JSON instead of text.
    #[arg(long)]
    json: bool,
    /// Write the indices to this Parquet file.
    #[arg(short, long, value_name = "FILE")]
    output: Option<PathBuf>,
    /// Replace an existing output file.
    #[arg(long)]
    overwrite: bool,
}

fn level(s: &str) -> Result<f64, String> {
    match s.parse::<f64>() {
        Ok(c) if c > 0.0 && c < 1.0 => Ok(c),
        _ => Err(format!(
            "{s}: the confidence level is a number between 0 and 1, as 0.95"
        )),
    }
}

/// The most rows the text table prints.
const TEXT_ROWS: usize = 60;

/// Computes and reports the indices; returns the exit code.
pub(super) fn sensitivity(a: SensitivityArgs) -> i32 {
    if let Some(p) = &a.output
        && !a.overwrite
        && std::fs::symlink_metadata(p).is_ok()
    {
        let (code, msg) = out::file_error(p, &std::io::ErrorKind::AlreadyExists.into());
        return fail(code, msg);
    }
    let req = Request {
        columns: a.y.clone(),
        resamples: a.resamples,
        conf: a.conf,
        seed: a.seed,
        fill: a.fill,
        ..Request::default()
    };
    let ix = match indices::indices(&a.input, &req) {
        Ok(ix) => ix,
        Err(e) => return fail(view_exit(&e), &e),
    };
    for (c, n) in &ix.skipped {
        eprintln!(
            "msd-sweep: left out {c}: {n} null rows (a null breaks the estimator's pairing; --y {c} --fill VALUE analyses it)"
        );
    }
    if let Some(p) = &a.output {
        let batch = ix.record_batch();
        let written = out::write_new(p, a.overwrite, |temp| {
            let file = std::fs::File::create(temp).map_err(|e| out::file_error(p, &e))?;
            let props = parquet::file::properties::WriterProperties::default();
            let mut w = crate::ArrowFileWriter::try_new(file, &batch.schema(), props)
                .map_err(|e| (exit::IO_ERR, format!("cannot write {}: {e}", p.display())))?;
            w.write(&batch)
                .and_then(|()| w.finish().map(|_| ()))
                .map_err(|e| (exit::IO_ERR, format!("cannot write {}: {e}", p.display())))
        });
        if let Err((code, msg)) = written {
            return fail(code, msg);
        }
        eprintln!(
            "msd-sweep: wrote {} rows of indices to {}",
            ix.rows.len(),
            p.display()
        );
    }
    if a.json {
        out::print_json(&to_json(&ix));
    } else if a.output.is_none() {
        out::print(&text(&ix));
    }
    exit::OK
}

/// The indices as JSON: the design, and one object per row.
fn to_json(ix: &Indices) -> Value {
    let rows: Vec<Value> = ix
        .rows
        .iter()
        .map(|r| {
            let mut o = Map::new();
            o.insert("output".into(), json!(r.output));
            for (name, v) in ix.axes.iter().zip(&r.axes) {
                o.insert(name.clone(), number(*v));
            }
            o.insert("parameter".into(), json!(r.parameter));
            for (name, v) in ix.method.measures().iter().zip(&r.values) {
                o.insert((*name).into(), number(*v));
            }
            if !r.s2.is_empty() {
                let pairs = |m: &[f64]| -> Map<String, Value> {
                    ix.parameters
                        .iter()
                        .zip(m)
                        .filter(|(p, _)| **p != r.parameter)
                        .map(|(p, v)| (p.clone(), number(*v)))
                        .collect()
                };
                o.insert("S2".into(), Value::Object(pairs(&r.s2)));
                o.insert("S2_conf".into(), Value::Object(pairs(&r.s2_conf)));
            }
            Value::Object(o)
        })
        .collect();
    json!({
        "method": method_name(ix.method),
        "samples": ix.samples,
        "points": ix.points,
        "parameters": ix.parameters,
        "axes": ix.axes,
        "skipped": ix.skipped.iter().map(|(c, n)| json!({"column": c, "nulls": n})).collect::<Vec<_>>(),
        "rows": rows,
    })
}

/// An axis value in the text table: `-` where the output does not depend
/// on the axis.
fn axis_text(v: f64) -> String {
    if v.is_nan() {
        "-".into()
    } else {
        crate::view::plot::short(v)
    }
}

fn number(v: f64) -> Value {
    if v.is_finite() { json!(v) } else { Value::Null }
}

fn method_name(m: Method) -> &'static str {
    match m {
        Method::Sobol { .. } => "sobol",
        Method::Morris => "morris",
    }
}

/// The indices as an aligned text table (the first [`TEXT_ROWS`] rows).
fn text(ix: &Indices) -> String {
    let mut head: Vec<String> = vec!["output".into()];
    head.extend(ix.axes.iter().cloned());
    head.push("parameter".into());
    let measures = ix.method.measures();
    head.extend(measures.iter().map(|m| (*m).to_owned()));
    let mut lines = vec![head];
    for r in ix.rows.iter().take(TEXT_ROWS) {
        let mut l = vec![r.output.clone()];
        l.extend(r.axes.iter().map(|&v| axis_text(v)));
        l.push(r.parameter.clone());
        l.extend(r.values.iter().map(|v| format!("{v:.4}")));
        lines.push(l);
    }
    let widths: Vec<usize> = (0..lines[0].len())
        .map(|c| {
            lines
                .iter()
                .map(|l| l[c].chars().count())
                .max()
                .unwrap_or(0)
        })
        .collect();
    let mut s = format!(
        "{} indices: {} base samples, {} design points per combination of the grid axes\n",
        match ix.method {
            Method::Sobol { .. } => "Sobol′",
            Method::Morris => "Morris",
        },
        ix.samples,
        ix.points
    );
    let numeric = ix.axes.len() + 2;
    for l in &lines {
        let cells: Vec<String> = l
            .iter()
            .zip(&widths)
            .enumerate()
            .map(|(c, (v, &w))| {
                if c >= numeric || (c > 0 && c <= ix.axes.len()) {
                    format!("{v:>w$}")
                } else {
                    format!("{v:<w$}")
                }
            })
            .collect();
        s.push_str(cells.join("  ").trim_end());
        s.push('\n');
    }
    if ix.rows.len() > TEXT_ROWS {
        s.push_str(&format!(
            "… {} more rows: -o FILE.parquet or --json has them all\n",
            ix.rows.len() - TEXT_ROWS
        ));
    }
    if matches!(ix.method, Method::Sobol { second_order: true }) && ix.rows.len() <= TEXT_ROWS {
        s.push_str("S2 (second order, ± conf):\n");
        for r in &ix.rows {
            // Each pair once: this row's parameter with each after it.
            let j = ix.parameters.iter().position(|q| *q == r.parameter);
            let at: Vec<String> = r
                .axes
                .iter()
                .filter(|v| !v.is_nan())
                .map(|&v| axis_text(v))
                .collect();
            let at = if at.is_empty() {
                String::new()
            } else {
                format!("[{}] ", at.join(", "))
            };
            for (k, p) in ix
                .parameters
                .iter()
                .enumerate()
                .skip(j.map_or(usize::MAX, |j| j + 1))
            {
                s.push_str(&format!(
                    "  {} {at}{} × {p}: {:.4} ± {:.4}\n",
                    r.output, r.parameter, r.s2[k], r.s2_conf[k]
                ));
            }
        }
    }
    s
}
