//! msd-sweep: parameter sweeps of the mass-spring-damper oscillator into Parquet.
//!
//! The data flows one way:
//!
//! ```text
//! grid.toml ─► grid     parse (unknown keys refused) → validate → Grid
//!           ─► sweep    [0, rows) in chunks, evaluated in parallel, delivered in order
//!           ─► kernel   chunk of points → one Vec per column (system metrics hoisted)
//!           ─► physics  pure closed forms
//!           ─► pages    on the same worker: per-row columns → compressed Parquet pages
//!           ─► sink     row groups: run columns encoded directly, pages collected
//!                       → file thread → direct   aligned buffers, O_DIRECT writer thread
//!                       → hidden temp file → fsync → rename
//! ```
//!
//! [`write()`] reads top-down as that pipeline.
//!
//! The library's API: [`Grid`] and its parsing ([`grid`]), [`write()`] with
//! [`WriteOptions`] and [`Summary`], [`Error`], the column registry
//! ([`columns`], [`models`]), the closed forms ([`physics`]) and the engine's
//! in-memory evaluation ([`engine`]), and sharded runs ([`shard`]). The
//! tables the engine hands the writer are in [`table`]; the Parquet writer is
//! internal: [`output`] shows only the write error and the output targets.

#![deny(missing_docs)]

pub mod columns;
pub mod engine;
pub mod error;
pub mod grid;
pub mod models;
pub mod output;
pub mod physics;
pub mod shard;
pub mod table;
pub mod view;
pub mod write;

pub use engine::cube::{Axis, Cube, CubeError, evaluate, evaluate_with_limit};
pub use error::{Error, GridError, GridErrors};
pub use grid::Grid;
pub use output::commit::remove_temp_files_on_signals;
pub use physics::sdof::DampingClass;
pub use shard::status::{DatasetStatus, dataset_status};
pub use write::estimate::SizeEstimate;
pub use write::{
    Phase, Summary, WriteOptions, check_outputs, estimated_size, output_path, trajectory_path,
    write,
};
