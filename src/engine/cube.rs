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
use crate::engine::kernel::{Chunk, Kernel};
use crate::engine::sweep::chunk_rows;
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
        "the grid's {rows} rows × {columns} columns need {} in memory, above the \
         limit of {}: write them to Parquet instead ({path}, with `msd-sweep GRID`) \
         and read the columns you need, or raise the limit (evaluate_with_limit)",
        crate::columns::si_bytes(*.need),
        crate::columns::si_bytes(*.limit)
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

/// One column of a [`Cube`], owned (see [`Cube::into_columns`]).
#[derive(Clone, Debug)]
pub enum CubeColumn {
    /// A float column (a null is NaN).
    Float(ArrayD<f64>),
    /// The damping class column.
    Class(ArrayD<DampingClass>),
}

/// Every selected metric of a sweep, each an array over the swept axes.
#[derive(Clone, Debug)]
pub struct Cube {
    axes: Vec<Axis>,
    columns: BTreeMap<&'static str, CubeColumn>,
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
            CubeColumn::Float(a) => Ok(a.view()),
            CubeColumn::Class(_) => Err(CubeError::WrongKind {
                name: name.into(),
                what: "a damping class: use Cube::classes",
            }),
        }
    }

    /// The damping class column `name`.
    pub fn classes(&self, name: &str) -> Result<ArrayViewD<'_, DampingClass>, CubeError> {
        match self.get(name)? {
            CubeColumn::Class(a) => Ok(a.view()),
            CubeColumn::Float(_) => Err(CubeError::WrongKind {
                name: name.into(),
                what: "a float column: use Cube::column",
            }),
        }
    }

    /// The axes and every column, in the file's order, moved out of the
    /// cube without a copy (for a caller that hands the arrays on, as the
    /// Python package does to numpy).
    ///
    /// ```
    /// let grid = msd_sweep::Grid::from_toml_str("[parameters]\nm = 1.0\nk = 4.0\nc = 0.2\nwf = [1.0, 2.0]\n")?;
    /// let (axes, columns) = msd_sweep::evaluate(&grid).unwrap().into_columns();
    /// assert_eq!(axes[0].name, "wf");
    /// assert!(matches!(columns[0], ("wn", msd_sweep::CubeColumn::Float(_))));
    /// # Ok::<(), msd_sweep::GridErrors>(())
    /// ```
    pub fn into_columns(mut self) -> (Vec<Axis>, Vec<(&'static str, CubeColumn)>) {
        let columns = self
            .order
            .iter()
            .map(|&name| (name, self.columns.remove(name).expect("a listed column")))
            .collect();
        (self.axes, columns)
    }

    fn get(&self, name: &str) -> Result<&CubeColumn, CubeError> {
        self.columns
            .get(name)
            .ok_or_else(|| CubeError::UnknownColumn {
                name: name.into(),
                known: self.order.join(", "),
            })
    }
}

/// Evaluates every row of `grid` into a [`Cube`], in parallel, refusing
/// grids whose arrays exceed 1 GiB (`DEFAULT_LIMIT`; see
/// [`evaluate_with_limit`]).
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
    let axes = axes(grid);
    let shape: Vec<usize> = axes.iter().map(|a| a.values.len()).collect();
    let (floats, classes) = fill(grid, &specs, grid.rows as usize);
    let (mut floats, mut classes) = (floats.into_iter(), classes.into_iter());
    let mut columns = BTreeMap::new();
    for spec in &specs {
        let data = if spec.kind == Kind::Category {
            CubeColumn::Class(array_of(&shape, classes.next().expect("a class column")))
        } else {
            CubeColumn::Float(array_of(&shape, floats.next().expect("a float column")))
        };
        columns.insert(spec.name, data);
    }
    Ok(Cube {
        axes,
        columns,
        order: specs.iter().map(|s| s.name).collect(),
    })
}

fn array_of<T>(shape: &[usize], v: Vec<T>) -> ArrayD<T> {
    ArrayD::from_shape_vec(IxDyn(shape), v).expect("rows = product of axes")
}

/// One chunk's share of the work: its first row and its slice of every
/// float and class column.
type Task<'a> = (usize, Vec<&'a mut [f64]>, Vec<&'a mut [DampingClass]>);

/// Every row of the float and the class columns of `specs` (each kind in
/// `specs` order), evaluated in parallel chunks straight into the columns:
/// a chunk's per-run values are repeated over its runs' rows in place.
fn fill(grid: &Grid, specs: &[MetricSpec], rows: usize) -> (Vec<Vec<f64>>, Vec<Vec<DampingClass>>) {
    let kernel = Kernel::new(grid);
    let step = chunk_rows(grid).max(grid.inner_len());
    let (class_specs, float_specs): (Vec<&MetricSpec>, Vec<&MetricSpec>) =
        specs.iter().partition(|s| s.kind == Kind::Category);
    let mut floats: Vec<Vec<f64>> = float_specs
        .iter()
        .map(|_| huge_pages(vec![0.0; rows]))
        .collect();
    let mut classes: Vec<Vec<DampingClass>> = class_specs
        .iter()
        .map(|_| vec![DampingClass::Undamped; rows])
        .collect();
    let mut tasks: Vec<Task> = (0..rows.div_ceil(step))
        .map(|t| (t * step, Vec::new(), Vec::new()))
        .collect();
    for column in &mut floats {
        for (task, slice) in tasks.iter_mut().zip(column.chunks_mut(step)) {
            task.1.push(slice);
        }
    }
    for column in &mut classes {
        for (task, slice) in tasks.iter_mut().zip(column.chunks_mut(step)) {
            task.2.push(slice);
        }
    }
    tasks
        .into_par_iter()
        .for_each_init(Chunk::default, |chunk, (start, mut fs, mut cs)| {
            let len = (start + step).min(rows) - start;
            kernel.evaluate_into(start as u64, (start + len) as u64, chunk);
            for (spec, out) in float_specs.iter().zip(&mut fs) {
                spread(&chunk.metrics[spec.slot], &chunk.run_len, out, |&x| x);
            }
            // The single oscillator's class is a code per run in `class`; a
            // chain's a float code in its metric buffer.
            let code = |c: usize| DampingClass::ALL[c];
            for (spec, out) in class_specs.iter().zip(&mut cs) {
                let buf = &chunk.metrics[spec.slot];
                if buf.is_empty() {
                    spread(&chunk.class, &chunk.run_len, out, |&c| code(c as usize));
                } else {
                    spread(buf, &chunk.run_len, out, |&c| code(c as usize));
                }
            }
        });
    (floats, classes)
}

/// `v`, a zeroed column (fresh from the OS for a large one, so untouched:
/// the advice then applies to its first faults), with the kernel asked to
/// back it with transparent huge pages where it allows them: a column of 16 M rows
/// then faults in 64 pages of 2 MiB instead of 32 768 of 4 KiB, which was
/// half of a cube's time. Only advice: the values are the same either way.
fn huge_pages<T>(v: Vec<T>) -> Vec<T> {
    #[cfg(target_os = "linux")]
    {
        const PAGE: usize = 4096;
        let bytes = std::mem::size_of_val(v.as_slice());
        let start = v.as_ptr() as usize;
        let first = start.next_multiple_of(PAGE);
        let end = (start + bytes) / PAGE * PAGE;
        if end > first + (2 << 20) {
            // SAFETY: [first, end) is page-aligned and lies inside `v`'s
            // allocation, which outlives the call; MADV_HUGEPAGE changes how
            // the kernel backs those pages, never their contents, and its
            // failure (a kernel without THP) is harmless, so it is ignored.
            unsafe {
                libc::madvise(first as *mut libc::c_void, end - first, libc::MADV_HUGEPAGE);
            }
        }
    }
    v
}

/// `out` (a chunk's rows) from `buf`: one value per row, or one per run
/// repeated over its `run_len` rows.
fn spread<S, T: Copy>(buf: &[S], run_len: &[u64], out: &mut [T], f: impl Fn(&S) -> T) {
    if buf.len() == out.len() {
        for (o, x) in out.iter_mut().zip(buf) {
            *o = f(x);
        }
        return;
    }
    let mut at = 0;
    for (x, &n) in buf.iter().zip(run_len) {
        let n = n as usize;
        out[at..at + n].fill(f(x));
        at += n;
    }
}

/// The swept axes of `grid`, under the names the grid gives them; a
/// design's points are the axis `sample` (0, 1, …), just before the
/// fastest, as in the rows' order.
fn axes(grid: &Grid) -> Vec<Axis> {
    let mut axes = grid_axes(grid);
    if let Some(d) = grid.design.as_ref().filter(|d| d.points > 1) {
        let at = axes.len() - usize::from(grid.inner_len() > 1);
        let values = (0..d.points).map(|i| i as f64).collect();
        axes.insert(
            at,
            Axis {
                name: crate::columns::SAMPLE.name,
                values,
            },
        );
    }
    axes
}

/// The grid axes of `grid` of more than one value.
fn grid_axes(grid: &Grid) -> Vec<Axis> {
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
