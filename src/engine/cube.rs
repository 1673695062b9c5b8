//! The results in memory: every metric column of a sweep as an
//! [`ndarray`] array shaped by the swept axes, for programs that embed the
//! engine (an optimiser's loop, a notebook) and want arrays, not a file.
//!
//! ```
//! use ndarray::s;
//!
//! let grid = msd_sweep::Grid::from_toml_str(
//!     "[parameters]\nm = 1.0\nk = [1.0, 4.0]\nc = [0.1, 0.2, 0.5]\n\
//!      wf = { start = 0.0, stop = 3.0, num = 31 }\n",
//! )?;
//! let cube = msd_sweep::evaluate(&grid)?;
//! // m has one value, so its axis is dropped: the arrays are k × c × wf.
//! let names: Vec<&str> = cube.axes().iter().map(|a| a.name).collect();
//! assert_eq!(names, ["k", "c", "wf"]);
//! let amp = cube.column("amplitude")?;
//! assert_eq!(amp.shape(), [2, 3, 31]);
//! // The resonance curve of k = 4, c = 0.1, as a 1-D array.
//! let curve = amp.slice(s![1, 0, ..]).into_dimensionality::<ndarray::Ix1>()?;
//! assert_eq!(curve[0], 1.0 / 4.0); // the static deflection f0/k
//! let classes = cube.classes("damping_class")?;
//! assert_eq!(classes[[0, 2, 0]], msd_sweep::DampingClass::Underdamped);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! The arrays hold exactly what the Parquet file of the same grid holds, row
//! for row: the rows' mixed-radix order is the arrays' row-major (C) order,
//! with the axes in the grid's parameter order and those of length 1 left
//! out. A null is NaN; a damping class is a [`DampingClass`].

use std::collections::BTreeMap;
use std::path::PathBuf;

use ndarray::{ArrayD, ArrayViewD, IxDyn};
use rayon::prelude::*;

use crate::columns::{Kind, MetricSpec};
use crate::engine::kernel::{Kernel, Rows};
use crate::engine::sweep::CHUNK_ROWS;
use crate::grid::Grid;
use crate::physics::sdof::DampingClass;

/// The default memory limit of [`evaluate`]: 1 GiB of arrays.
pub const DEFAULT_LIMIT: u64 = 1 << 30;

/// One swept axis of a [`Cube`].
#[derive(Clone, Debug, PartialEq)]
pub struct Axis {
    /// The parameter's name as the grid gives it (`f_hz` when the grid gives
    /// the frequency in Hz).
    pub name: &'static str,
    /// Its values, in the grid's order.
    pub values: Vec<f64>,
}

/// What [`evaluate`] and the [`Cube`] refuse.
#[derive(Debug, thiserror::Error)]
pub enum CubeError {
    /// The arrays would not fit the memory limit.
    #[error(
        "the grid's {rows} rows × {columns} columns need {need} bytes in memory, above the \
         limit of {limit} bytes: write them to Parquet instead ({path}, with `msd-sweep GRID`) \
         and read the columns you need, or raise the limit (evaluate_with_limit)"
    )]
    TooLarge {
        /// Rows of the grid.
        rows: u64,
        /// Metric columns selected.
        columns: usize,
        /// Bytes the arrays would take.
        need: u64,
        /// The limit.
        limit: u64,
        /// Where `msd-sweep` would write the file.
        path: PathBuf,
    },
    /// No such metric column.
    #[error("no column `{name}` in this cube; its columns are {known}")]
    UnknownColumn {
        /// The name asked for.
        name: String,
        /// The cube's columns, comma separated.
        known: String,
    },
    /// A damping class column asked for as floats, or a float one as classes.
    #[error("column `{name}` is {what}")]
    WrongKind {
        /// The name asked for.
        name: String,
        /// What it is and how to get it.
        what: &'static str,
    },
}

#[derive(Clone, Debug)]
enum Data {
    Float(ArrayD<f64>),
    Class(ArrayD<DampingClass>),
}

/// Every selected metric of a sweep, each an array over the swept axes.
#[derive(Clone, Debug)]
pub struct Cube {
    axes: Vec<Axis>,
    columns: BTreeMap<&'static str, Data>,
    order: Vec<&'static str>,
}

impl Cube {
    /// The swept axes (length > 1), in the grid's order: the arrays' axes.
    pub fn axes(&self) -> &[Axis] {
        &self.axes
    }

    /// The metric columns, in the file's order.
    pub fn names(&self) -> &[&'static str] {
        &self.order
    }

    /// The float column `name` (a null is NaN).
    pub fn column(&self, name: &str) -> Result<ArrayViewD<'_, f64>, CubeError> {
        match self.get(name)? {
            Data::Float(a) => Ok(a.view()),
            Data::Class(_) => Err(CubeError::WrongKind {
                name: name.into(),
                what: "a damping class: use Cube::classes",
            }),
        }
    }

    /// The damping class column `name`.
    pub fn classes(&self, name: &str) -> Result<ArrayViewD<'_, DampingClass>, CubeError> {
        match self.get(name)? {
            Data::Class(a) => Ok(a.view()),
            Data::Float(_) => Err(CubeError::WrongKind {
                name: name.into(),
                what: "a float column: use Cube::column",
            }),
        }
    }

    fn get(&self, name: &str) -> Result<&Data, CubeError> {
        self.columns
            .get(name)
            .ok_or_else(|| CubeError::UnknownColumn {
                name: name.into(),
                known: self.order.join(", "),
            })
    }
}

/// Evaluates every row of `grid` into a [`Cube`], in parallel, refusing
/// grids whose arrays exceed [`DEFAULT_LIMIT`].
pub fn evaluate(grid: &Grid) -> Result<Cube, CubeError> {
    evaluate_with_limit(grid, DEFAULT_LIMIT)
}

/// [`evaluate`] with a memory limit of `limit` bytes for the arrays.
pub fn evaluate_with_limit(grid: &Grid, limit: u64) -> Result<Cube, CubeError> {
    let specs = grid.selected_metrics();
    let width: u64 = specs
        .iter()
        .map(|s| if s.kind == Kind::Category { 1 } else { 8 })
        .sum();
    let need = grid.rows.saturating_mul(width);
    if need > limit {
        return Err(CubeError::TooLarge {
            rows: grid.rows,
            columns: specs.len(),
            need,
            limit,
            path: grid.output.clone(),
        });
    }
    let kernel = Kernel::new(grid);
    // Chunks of whole runs where possible, evaluated in parallel.
    let step = (CHUNK_ROWS as u64).max(grid.inner_len() as u64);
    let starts: Vec<u64> = (0..grid.rows).step_by(step as usize).collect();
    let parts: Vec<Rows> = starts
        .par_iter()
        .map(|&s| kernel.rows(s, (s + step).min(grid.rows)))
        .collect();
    let shape: Vec<usize> = grid.axes.iter().map(Vec::len).filter(|&n| n > 1).collect();
    let mut columns = BTreeMap::new();
    let mut order = Vec::with_capacity(specs.len());
    for spec in &specs {
        columns.insert(spec.name, gather(spec, &parts, &shape, grid.rows as usize));
        order.push(spec.name);
    }
    Ok(Cube {
        axes: axes(grid),
        columns,
        order,
    })
}

/// One column of every part, as an array of `shape`.
fn gather(spec: &MetricSpec, parts: &[Rows], shape: &[usize], rows: usize) -> Data {
    let shape = IxDyn(shape);
    let array = |v| ArrayD::from_shape_vec(shape.clone(), v).expect("rows = product of axes");
    // The single oscillator's class is a code per row; a chain's a float code.
    let from_code = |c: i8| DampingClass::ALL[c as usize];
    if spec.kind == Kind::Category {
        let mut v = Vec::with_capacity(rows);
        for p in parts {
            if p.class.len() == p.len() && p.metrics[spec.slot].is_empty() {
                v.extend(p.class.iter().map(|&c| from_code(c)));
            } else {
                v.extend(p.metrics[spec.slot].iter().map(|&c| from_code(c as i8)));
            }
        }
        return Data::Class(ArrayD::from_shape_vec(shape, v).expect("rows = product of axes"));
    }
    let mut v = Vec::with_capacity(rows);
    for p in parts {
        v.extend_from_slice(&p.metrics[spec.slot]);
    }
    Data::Float(array(v))
}

/// The swept axes of `grid`, under the names the grid gives them.
fn axes(grid: &Grid) -> Vec<Axis> {
    let def = grid.def();
    let last = grid.axes.len() - 1;
    grid.axes
        .iter()
        .enumerate()
        .filter(|(_, a)| a.len() > 1)
        .map(|(i, a)| match (&grid.fast_alias, def.parameters[i].alias) {
            (Some(values), Some(alias)) if i == last => Axis {
                name: alias.name,
                values: values.clone(),
            },
            _ => Axis {
                name: def.parameters[i].name,
                values: a.clone(),
            },
        })
        .collect()
}
