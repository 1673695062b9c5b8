//! msd-sweep: parameter sweeps of damped oscillators (the mass-spring-damper,
//! the series RLC circuit, chains of masses, the tuned mass damper and the
//! quarter car) by exact closed forms, into Parquet, Arrow or ndarray.
//!
//! The API fits on this page:
//!
//! - a grid: [`Grid::from_toml_str`], or [`grid::load`] from a file;
//! - into memory: [`evaluate`] gives an ndarray [`Cube`] shaped by the
//!   swept axes; [`record_batches`] streams Arrow [`RecordBatches`] in row
//!   order, in bounded memory;
//! - into files: [`write()`] with [`WriteOptions`] (a whole run, or one
//!   shard of a job array), [`estimated_size`] beforehand;
//! - sharded datasets: [`shard::Shard`] and [`dataset_status`];
//! - the registry, for introspection: [`models::Model`] and each model's
//!   parameters and columns ([`models::Model::def`]);
//! - what can go wrong: [`Error`] (with [`Error::exit_code`]), [`GridError`];
//! - sampled designs (random, LHS, Sobol', Saltelli, Morris) and the
//!   distributions of sampled parameters: [`Design`], [`Dist`];
//! - the closed forms of one oscillator: [`physics::sdof`], with
//!   [`DampingClass`];
//! - sensitivity indices of a sample's outputs: [`sobol`] and [`morris`]
//!   (SALib's estimators, pure functions on slices), with [`Bootstrap`];
//!   of a saltelli or morris sweep's file or dataset directory: [`indices`]
//!   (the `sensitivity` command).
//!
//! ```
//! let grid = msd_sweep::Grid::from_toml_str(
//!     "[parameters]\nm = 1.0\nk = 4.0\nc = [0.2, 0.4]\nwf = { start = 0.5, stop = 3.0, num = 26 }\n",
//! )?;
//! let cube = msd_sweep::evaluate(&grid).expect("fits in memory");
//! let amplitude = cube.column("amplitude").expect("a response column");
//! assert_eq!(amplitude.shape(), &[2, 26]); // the swept axes: c, wf
//! # Ok::<(), msd_sweep::GridErrors>(())
//! ```
//!
//! The data flows one way: grid → engine → physics and models; the engine
//! hands chunks to the writer through the neutral table module, and the
//! writer computes nothing (ARCHITECTURE.md in the repository).

#![deny(missing_docs)]

#[cfg(feature = "cli")]
#[doc(hidden)]
pub mod cli;
pub mod grid;
#[cfg(feature = "internals")]
#[doc(hidden)]
pub mod internals;
pub mod models;
pub mod physics;
pub mod shard;

mod batches;
mod columns;
mod design;
mod engine;
mod error;
mod output;
mod sensitivity;
mod table;
mod verify;
mod view;
mod write;

pub use batches::{RecordBatches, record_batches};
pub use columns::{ColumnInfo, Group};
pub use design::{Design, DesignKind, Dist, MAX_SOBOL_DIMS, normal_cdf, normal_quantile};
pub use engine::cube::{Axis, Cube, CubeColumn, CubeError, evaluate, evaluate_with_limit};
pub use error::{Error, GridError, GridErrors, LoadError, TargetError, exit};
pub use grid::Grid;
pub use output::SinkError;
pub use output::arrow_file::ArrowFileWriter;
pub use output::commit::remove_temp_files_on_signals;
pub use physics::sdof::DampingClass;
pub use sensitivity::{Bootstrap, MorrisIndices, SensitivityError, SobolIndices, morris, sobol};
pub use shard::status::{DatasetStatus, dataset_status};
pub use shard::verify::{Verified, verify_path};
pub use verify::{Damage, FileReport, PageHeader, page_header, verify_file};
pub use view::indices::{
    Indices, Method as IndexMethod, Request as IndicesRequest, Row as IndicesRow, indices,
};
pub use view::table::ViewError;
pub use write::estimate::SizeEstimate;
pub use write::{
    Phase, Summary, WriteOptions, check_options, check_outputs, estimated_size, output_path,
    trajectory_path, write,
};
