//! Sensitivity indices of a finished saltelli or morris sweep: the design
//! rebuilt from the grid text in the table's metadata, each output column
//! read in row order and cut into design blocks (one per combination of the
//! grid axes), and SALib's estimators run on each block.
//!
//! Rows are in the order of the sweep: the slow grid axes, then the design
//! point, then `wf` (see [`Grid::design`]). A block is the design's points
//! at one value of every grid axis, so the rows of one combination of the
//! slow axes hold the blocks of every `wf` value, strided. They are read
//! once per pass, holding as many blocks as fit the memory budget; with
//! the default budget one pass does for up to a few million points.

use std::path::Path;

use std::sync::Arc;

use arrow_array::cast::AsArray;
use arrow_array::types::{Float64Type, Int32Type, UInt64Type};
use arrow_array::{Array, ArrayRef, DictionaryArray, Float64Array, RecordBatch};
use arrow_schema::{DataType, Field, Schema};
use rayon::prelude::*;

use super::table::{Table, ViewError};
use crate::design::{Design, DesignKind, normal_quantile};
use crate::grid::{Grid, Sampled};
use crate::sensitivity::{Bootstrap, morris, sobol};

/// Default memory for the design blocks held at once, bytes.
pub const DEFAULT_BUDGET: usize = 256 << 20;

/// What to compute.
#[derive(Clone, Debug)]
pub struct Request {
    /// Output columns; empty: every float metric column without nulls.
    pub columns: Vec<String>,
    /// Bootstrap resamples of the confidence intervals.
    pub resamples: usize,
    /// Confidence level of the intervals.
    pub conf: f64,
    /// Seed of the bootstrap.
    pub seed: u64,
    /// The value that replaces nulls; `None`: a null is an error.
    pub fill: Option<f64>,
    /// Memory for the design blocks held at once, bytes.
    pub budget: usize,
}

impl Default for Request {
    fn default() -> Self {
        Request {
            columns: Vec::new(),
            resamples: 100,
            conf: 0.95,
            seed: 0,
            fill: None,
            budget: DEFAULT_BUDGET,
        }
    }
}

/// The method, from the design.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Method {
    /// Sobol′ indices on a saltelli design.
    Sobol {
        /// Whether S2 is estimated.
        second_order: bool,
    },
    /// Morris elementary effects.
    Morris,
}

impl Method {
    /// The measures of each row, in order.
    pub fn measures(self) -> &'static [&'static str] {
        match self {
            Method::Sobol { .. } => &["S1", "S1_conf", "ST", "ST_conf"],
            Method::Morris => &["mu", "mu_star", "sigma", "mu_star_conf"],
        }
    }
}

/// One row of the result: one parameter's indices for one output at one
/// value of every grid axis.
#[derive(Clone, Debug, PartialEq)]
pub struct Row {
    /// The output column.
    pub output: String,
    /// The grid axes' values (see [`Indices::axes`]); `wf` is NaN (null)
    /// for an output that does not depend on it (the `system` group's).
    pub axes: Vec<f64>,
    /// The sampled parameter.
    pub parameter: String,
    /// The measures, in [`Method::measures`] order.
    pub values: Vec<f64>,
    /// S2 of this parameter with each parameter (NaN with itself), and
    /// their confidence intervals; empty without second order.
    pub s2: Vec<f64>,
    /// The intervals of `s2`.
    pub s2_conf: Vec<f64>,
}

/// The indices of every output at every combination of the grid axes.
#[derive(Clone, Debug, PartialEq)]
pub struct Indices {
    /// Sobol′ or Morris.
    pub method: Method,
    /// The grid axes that vary (each of more than one value), slowest first.
    pub axes: Vec<String>,
    /// Their units.
    pub axis_units: Vec<String>,
    /// The sampled parameters, in the design's order.
    pub parameters: Vec<String>,
    /// Rows, by output, then grid point, then parameter.
    pub rows: Vec<Row>,
    /// Columns left out of the default selection for their nulls, with
    /// the number of null rows.
    pub skipped: Vec<(String, u64)>,
    /// The design's base samples (N) and points.
    pub samples: u64,
    /// Design points per block.
    pub points: u64,
}

impl Indices {
    /// The indices as one Arrow record batch: `output`, the grid axes,
    /// `parameter` (both dictionary-encoded strings), the measures, and
    /// with second order `S2_<parameter>` and `S2_<parameter>_conf` for
    /// each parameter (null with itself). NaN is null.
    pub fn record_batch(&self) -> RecordBatch {
        use std::collections::HashMap;
        let mut fields = Vec::new();
        let mut arrays: Vec<ArrayRef> = Vec::new();
        let dict = |values: Vec<&str>| -> ArrayRef {
            Arc::new(values.into_iter().collect::<DictionaryArray<Int32Type>>())
        };
        let floats = |values: Vec<f64>| -> ArrayRef {
            Arc::new(Float64Array::from_iter(
                values.into_iter().map(|v| (!v.is_nan()).then_some(v)),
            ))
        };
        let unit = |u: &str| HashMap::from([("unit".to_owned(), u.to_owned())]);
        let dict_type = DataType::Dictionary(Box::new(DataType::Int32), Box::new(DataType::Utf8));
        fields.push(Field::new("output", dict_type.clone(), false));
        arrays.push(dict(self.rows.iter().map(|r| r.output.as_str()).collect()));
        for (a, (name, u)) in self.axes.iter().zip(&self.axis_units).enumerate() {
            fields.push(Field::new(name, DataType::Float64, true).with_metadata(unit(u)));
            arrays.push(floats(self.rows.iter().map(|r| r.axes[a]).collect()));
        }
        fields.push(Field::new("parameter", dict_type, false));
        arrays.push(dict(
            self.rows.iter().map(|r| r.parameter.as_str()).collect(),
        ));
        for (m, name) in self.method.measures().iter().enumerate() {
            fields.push(Field::new(*name, DataType::Float64, true));
            arrays.push(floats(self.rows.iter().map(|r| r.values[m]).collect()));
        }
        if matches!(self.method, Method::Sobol { second_order: true }) {
            for (k, p) in self.parameters.iter().enumerate() {
                fields.push(Field::new(format!("S2_{p}"), DataType::Float64, true));
                arrays.push(floats(self.rows.iter().map(|r| r.s2[k]).collect()));
                fields.push(Field::new(format!("S2_{p}_conf"), DataType::Float64, true));
                arrays.push(floats(self.rows.iter().map(|r| r.s2_conf[k]).collect()));
            }
        }
        RecordBatch::try_new(Arc::new(Schema::new(fields)), arrays).expect("columns match")
    }
}

/// The indices of the table at `input` (a file or a dataset directory).
pub fn indices(input: &Path, req: &Request) -> Result<Indices, ViewError> {
    let table = Table::open(input)?;
    let text = table.grid_text().ok_or_else(|| {
        ViewError::Data(format!(
            "{} has no msd-sweep grid text in its metadata, so its design cannot be rebuilt",
            input.display()
        ))
    })?;
    let grid = Grid::from_toml_str(&text).map_err(|e| {
        ViewError::Data(format!(
            "the grid text in {}'s metadata is not a valid grid for this msd-sweep ({e})",
            input.display()
        ))
    })?;
    let design = grid.design.as_ref().ok_or_else(|| {
        ViewError::Data(format!(
            "{} is a full grid; sensitivity indices need a saltelli or morris design ([design] kind = \"saltelli\")",
            input.display()
        ))
    })?;
    let method = match design.design.kind {
        DesignKind::Saltelli { second_order, .. } => Method::Sobol { second_order },
        DesignKind::Morris { .. } => Method::Morris,
        _ => {
            return Err(ViewError::Data(format!(
                "{} is a {} design; sensitivity indices need a saltelli or morris design",
                input.display(),
                design.kind_name()
            )));
        }
    };
    if table.rows() != grid.rows {
        return Err(ViewError::Data(format!(
            "{} holds {} of the sweep's {} rows: give the whole table (a dataset directory with every part)",
            input.display(),
            table.rows(),
            grid.rows
        )));
    }
    let (columns, defaulted) = select(&table, &grid, &req.columns)?;
    if columns.is_empty() {
        return Err(ViewError::Data(format!(
            "{} has no float output column to analyse",
            input.display()
        )));
    }
    let boot = Bootstrap {
        resamples: req.resamples,
        z: normal_quantile(0.5 + req.conf / 2.0),
        seed: req.seed,
    };
    let reader = Blocks::new(&grid, design);
    let mut rows = Vec::new();
    let mut skipped = Vec::new();
    // A column of the system or step groups is the same at every wf: it
    // has one block per combination of the slow axes, its wf left null.
    let metrics = grid.selected_metrics();
    let along_wf: Vec<bool> = columns
        .iter()
        .map(|c| {
            metrics
                .iter()
                .find(|m| m.name == c.as_str())
                .is_none_or(|m| !m.constant_along_wf())
        })
        .collect();
    // Slots: (column, wf index); as many per pass as the budget holds.
    let slots: Vec<(usize, usize)> = (0..columns.len())
        .flat_map(|c| (0..if along_wf[c] { reader.nw } else { 1 }).map(move |j| (c, j)))
        .collect();
    let per_pass = (req.budget / (8 * reader.points as usize).max(1)).max(1);
    let mut nulls = vec![0u64; columns.len()];
    for pass in slots.chunks(per_pass) {
        let mut results = Vec::new();
        reader.read(&table, &columns, pass, req.fill, |g, blocks| {
            let computed: Vec<_> = pass
                .par_iter()
                .zip(blocks.par_iter())
                .map(|(&(c, j), y)| {
                    let n = y.iter().filter(|v| v.is_nan()).count() as u64;
                    if n > 0 {
                        return Ok((c, j, Err(n)));
                    }
                    estimate(method, &reader, y, &boot).map(|r| (c, j, Ok(r)))
                })
                .collect::<Result<_, ViewError>>()?;
            results.extend(computed.into_iter().map(|(c, j, r)| (c, g, j, r)));
            Ok(())
        })?;
        for (c, g, j, r) in results {
            match r {
                Err(n) => nulls[c] += n,
                Ok(measures) => rows.push(((c, g, j), measures)),
            }
        }
    }
    for (c, &n) in nulls.iter().enumerate() {
        if n == 0 {
            continue;
        }
        if defaulted {
            skipped.push((columns[c].clone(), n));
        } else {
            return Err(ViewError::Data(format!(
                "{} has {n} null rows among the design's; a null breaks the estimator's pairing of samples: analyse a column without nulls (peak_amplitude rather than resonance_frequency), or give --fill VALUE",
                columns[c]
            )));
        }
    }
    let skipped_cols: Vec<usize> = (0..columns.len()).filter(|&c| nulls[c] > 0).collect();
    rows.retain(|((c, ..), _)| !skipped_cols.contains(c));
    rows.sort_by_key(|(key, _)| *key);
    let names: Vec<String> = design
        .parameters
        .iter()
        .map(|&p| grid.parameters()[p].name.to_owned())
        .collect();
    let mut out = Vec::new();
    for ((c, g, j), m) in rows {
        let mut axes = reader.axis_values(g, j);
        if !along_wf[c] && reader.fast_is_axis() {
            *axes.last_mut().expect("the fastest axis") = f64::NAN;
        }
        for (d, name) in names.iter().enumerate() {
            out.push(Row {
                output: columns[c].clone(),
                axes: axes.clone(),
                parameter: name.clone(),
                values: m.values[d].clone(),
                s2: m.s2.get(d).cloned().unwrap_or_default(),
                s2_conf: m.s2_conf.get(d).cloned().unwrap_or_default(),
            });
        }
    }
    Ok(Indices {
        method,
        axes: reader.axis_names.clone(),
        axis_units: reader
            .axis_params
            .iter()
            .map(|&i| grid.parameters()[i].unit.to_owned())
            .collect(),
        parameters: names,
        rows: out,
        skipped,
        samples: design.design.samples,
        points: reader.points,
    })
}

/// The output columns: those asked for, or every float metric column
/// (then `true`).
fn select(table: &Table, grid: &Grid, asked: &[String]) -> Result<(Vec<String>, bool), ViewError> {
    let is_float = |name: &str| {
        table
            .schema
            .field_with_name(name)
            .is_ok_and(|f| f.data_type() == &DataType::Float64)
    };
    if !asked.is_empty() {
        for name in asked {
            table.index(name)?;
            if !is_float(name) {
                return Err(ViewError::Usage(format!(
                    "{name} is not a float column; sensitivity indices are of numeric outputs"
                )));
            }
        }
        return Ok((asked.to_vec(), false));
    }
    let mut inputs = vec!["point", "sample"];
    for p in grid.parameters() {
        inputs.push(p.name);
        inputs.extend(p.alias.map(|a| a.name));
    }
    let columns = table
        .names()
        .into_iter()
        .filter(|n| !inputs.contains(&n.as_str()) && is_float(n))
        .collect();
    Ok((columns, true))
}

/// One block's estimates, per parameter.
struct Measures {
    /// Per parameter, the measures in [`Method::measures`] order.
    values: Vec<Vec<f64>>,
    /// Per parameter, S2 with every parameter (empty without).
    s2: Vec<Vec<f64>>,
    s2_conf: Vec<Vec<f64>>,
}

fn estimate(
    method: Method,
    reader: &Blocks,
    y: &[f64],
    boot: &Bootstrap,
) -> Result<Measures, ViewError> {
    let dims = reader.dims;
    let err = |e: crate::sensitivity::SensitivityError| ViewError::Data(e.to_string());
    match method {
        Method::Sobol { second_order } => {
            let s = sobol(y, dims, second_order, boot).map_err(err)?;
            let values = (0..dims)
                .map(|d| vec![s.s1[d], s.s1_conf[d], s.st[d], s.st_conf[d]])
                .collect();
            // S2 is estimated for j < k; each row gets its pairs both ways.
            let pairs = |m: &Option<Vec<f64>>| -> Vec<Vec<f64>> {
                let Some(m) = m else { return Vec::new() };
                (0..dims)
                    .map(|j| {
                        (0..dims)
                            .map(|k| match j.cmp(&k) {
                                std::cmp::Ordering::Less => m[j * dims + k],
                                std::cmp::Ordering::Greater => m[k * dims + j],
                                std::cmp::Ordering::Equal => f64::NAN,
                            })
                            .collect()
                    })
                    .collect()
            };
            Ok(Measures {
                values,
                s2: pairs(&s.s2),
                s2_conf: pairs(&s.s2_conf),
            })
        }
        Method::Morris => {
            let delta = match reader.kind {
                DesignKind::Morris { levels } => Design::morris_delta(levels),
                _ => unreachable!("a morris method has a morris design"),
            };
            let m = morris(&reader.unit, y, dims, delta, boot).map_err(err)?;
            let values = (0..dims)
                .map(|d| vec![m.mu[d], m.mu_star[d], m.sigma[d], m.mu_star_conf[d]])
                .collect();
            Ok(Measures {
                values,
                s2: Vec::new(),
                s2_conf: Vec::new(),
            })
        }
    }
}

/// The sweep's rows cut into design blocks.
struct Blocks<'g> {
    grid: &'g Grid,
    kind: DesignKind,
    dims: usize,
    /// Design points per block, and values of the fastest axis.
    points: u64,
    nw: usize,
    /// The design's unit-cube points, row-major (Morris's steps need them).
    unit: Vec<f64>,
    /// The grid axes that vary: names, and indices in the model's order.
    axis_names: Vec<String>,
    axis_params: Vec<usize>,
}

impl<'g> Blocks<'g> {
    fn new(grid: &'g Grid, design: &Sampled) -> Self {
        let d = &design.design;
        let unit = match d.kind {
            DesignKind::Morris { .. } => {
                let mut u = vec![0.0; design.points as usize * d.dims];
                d.unit_points(0, &mut u);
                u
            }
            _ => Vec::new(),
        };
        let (axis_params, axis_names) = grid
            .given_axes()
            .iter()
            .enumerate()
            .filter(|(i, a)| a.values.len() > 1 && !design.parameters.contains(i))
            .map(|(i, _)| (i, grid.parameters()[i].name.to_owned()))
            .unzip();
        Blocks {
            grid,
            kind: d.kind,
            dims: d.dims,
            points: design.points,
            nw: grid.inner_len(),
            unit,
            axis_names,
            axis_params,
        }
    }

    /// Whether the fastest axis is among the grid axes that vary (the last).
    fn fast_is_axis(&self) -> bool {
        self.axis_params.last() == Some(&(self.grid.axes.len() - 1))
    }

    /// The grid axes' values of block (`g`, `j`): slow combination `g`,
    /// fastest-axis value `j`.
    fn axis_values(&self, g: u64, j: usize) -> Vec<f64> {
        let mut all = vec![0.0; self.grid.axes.len()];
        let row = (g * self.points) * self.nw as u64 + j as u64;
        self.grid.parameters_into(row, &mut all);
        self.axis_params.iter().map(|&i| all[i]).collect()
    }

    /// Streams the table once, handing `done(g, blocks)` the blocks of
    /// `slots` ((column, wf index) pairs) of each slow combination `g` as
    /// soon as its rows are read.
    fn read(
        &self,
        table: &Table,
        columns: &[String],
        slots: &[(usize, usize)],
        fill: Option<f64>,
        mut done: impl FnMut(u64, &[Vec<f64>]) -> Result<(), ViewError>,
    ) -> Result<(), ViewError> {
        let mut wanted: Vec<usize> = slots.iter().map(|&(c, _)| c).collect();
        wanted.dedup();
        let mut names = vec!["point".to_owned()];
        names.extend(wanted.iter().map(|&c| columns[c].clone()));
        // The slot of each (column, j), if this pass holds it.
        let mut slot_of = vec![vec![None; self.nw]; columns.len()];
        for (i, &(c, j)) in slots.iter().enumerate() {
            slot_of[c][j] = Some(i);
        }
        let s_points = self.points;
        let per_g = s_points * self.nw as u64;
        let mut blocks: Vec<Vec<f64>> = slots
            .iter()
            .map(|_| vec![f64::NAN; s_points as usize])
            .collect();
        let mut next = 0u64;
        table.stream(&names, |batch| {
            let points = batch
                .column_by_name("point")
                .and_then(|c| c.as_primitive_opt::<UInt64Type>())
                .ok_or_else(|| ViewError::Data("the table's point column is not uint64".into()))?;
            let cols: Vec<_> = wanted
                .iter()
                .map(|&c| {
                    let a = batch
                        .column_by_name(&columns[c])
                        .expect("a projected column");
                    (c, a.as_primitive::<Float64Type>().clone())
                })
                .collect();
            for r in 0..batch.num_rows() {
                let p = points.value(r);
                if p != next {
                    return Err(ViewError::Data(format!(
                        "the table's rows are not the sweep's in order: point {p} where {next} was due (a dataset with a missing or repeated part?)"
                    )));
                }
                let (g, within) = (p / per_g, p % per_g);
                let (s, j) = (within / self.nw as u64, (within % self.nw as u64) as usize);
                for (c, a) in &cols {
                    if let Some(slot) = slot_of[*c][j] {
                        let v = if a.is_null(r) {
                            fill.unwrap_or(f64::NAN)
                        } else {
                            a.value(r)
                        };
                        blocks[slot][s as usize] = v;
                    }
                }
                next += 1;
                if next.is_multiple_of(per_g) {
                    done(g, &blocks)?;
                }
            }
            Ok(())
        })
    }
}
