//! Looking at a result: `msd-sweep plot` and `msd-sweep inspect`.
//!
//! The reading side, beside the pipeline: [`table`] opens a file or a
//! dataset directory and reads only the columns and row groups asked for,
//! [`select`] turns a `--where` and a `--by` into the points a figure draws
//! (its data layer, tested against the Parquet values), [`mod@plot`] lays them
//! out (ranges, limits, ticks) and draws them with plotters and resvg (with
//! the `plot` feature), and [`inspect`] reports a file from its footers.

// The figures and `inspect` serve the command; `table` and `indices` (the
// reading side of `sensitivity`) are the library's too.
#[cfg(all(feature = "cli", feature = "plot"))]
mod draw;
#[cfg(feature = "cli")]
mod figure;
pub mod indices;
#[cfg(feature = "cli")]
pub mod inspect;
#[cfg(feature = "cli")]
pub mod plot;
#[cfg(feature = "cli")]
pub mod select;
pub mod table;

#[cfg(all(feature = "cli", feature = "internals"))]
pub use figure::{Drawn, heat_cells};
#[cfg(feature = "cli")]
pub use figure::{PlotRequest, plot, points_csv};
