//! The sizes of a grid's output files, without running the sweep.
//!
//! A table of up to [`EXACT_ROWS`] rows is computed and written whole, into
//! a byte counter: its size is exact. A larger one is sampled: a few pieces
//! from across the table are computed and written by the real writers
//! (the output layer's byte counter), each piece its own row group, and what they
//! measure is scaled to the whole table:
//!
//! ```text
//! size ≈ empty file + pieces' pages × rows / sampled rows + footer per row group × row groups
//! ```
//!
//! where the empty file is the magic, schema and key-value metadata of a
//! file without rows, and the footer per row group is what the pieces' files
//! take beyond that and their pages. The compression, the encodings (run
//! columns once per run, `BYTE_STREAM_SPLIT` pages for per-row floats, the
//! trajectory's dictionaries) and the data's own compressibility are thus
//! those of the real file, whatever the codec and the grid. Pieces of the
//! metrics table are whole chunks of the sweep (so their per-row pages are
//! the file's own pages); pieces of the trajectory table are whole points
//! (or, for points of very many times, a slice of one point's times) of a
//! batch's rows at least ([`trajectory::BATCH_ROWS`]), half a data page of
//! each float column: on the grids measured, within 2.5 % of what pieces of
//! whole pages give, at half their cost.

use std::ops::Range;

use rayon::prelude::*;

use crate::engine::kernel::Kernel;
use crate::engine::sweep::{self, Chunks, chunk_rows};
use crate::engine::{layout, trajectory};
use crate::grid::{Grid, Trajectory};
use crate::output::measure::{self, Measured, TrajectoryMeasure};
use crate::output::parquet::file;
use crate::output::row_groups::RowGroups;

/// Tables of at most this many rows are written whole: their estimate is
/// their size.
pub const EXACT_ROWS: u64 = 1 << 18;

/// Pieces sampled from a larger table, spread evenly across it.
pub const PIECES: u64 = 8;

/// Pieces sampled from a larger trajectory table (whose rows cost more).
pub const TRAJECTORY_PIECES: u64 = 4;

/// Rows of a trajectory piece, at least: a batch's.
pub const TRAJECTORY_PIECE_ROWS: u64 = trajectory::BATCH_ROWS as u64;

/// The estimated sizes of a grid's output files, in bytes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SizeEstimate {
    /// The metrics table.
    pub metrics: u64,
    /// The trajectory table, when the grid has one.
    pub trajectory: Option<u64>,
    /// Whether the sizes are exact (every row was written, into a counter)
    /// rather than scaled from a sample.
    pub exact: bool,
}

impl SizeEstimate {
    /// Both files together.
    pub fn total(&self) -> u64 {
        self.metrics + self.trajectory.unwrap_or(0)
    }
}

/// The estimated sizes of `grid`'s output files, from the writers' own
/// output for a sample of its rows (module docs). Uses the current rayon pool.
pub fn estimate(grid: &Grid) -> SizeEstimate {
    let (metrics, exact) = metrics(grid);
    let trajectory = grid.trajectory.as_ref().map(|t| trajectory_size(grid, t));
    SizeEstimate {
        metrics,
        exact: exact && trajectory.is_none_or(|(_, exact)| exact),
        trajectory: trajectory.map(|(size, _)| size),
    }
}

/// The metrics table's size, and whether it is exact.
fn metrics(grid: &Grid) -> (u64, bool) {
    let layout = layout::metrics(grid);
    let props = layout.writer_properties();
    let descr = file::parquet_schema(&layout.schema(), &props).expect("the schema converts");
    if grid.rows <= EXACT_ROWS {
        // Every row, in the sink's row groups.
        let mut groups = RowGroups::new(&layout, &descr);
        let encoder = groups.page_encoder();
        let mut out = Vec::new();
        sweep::for_each_chunk_staged(
            grid,
            0..grid.rows,
            |chunk, pages| encoder.encode(chunk, pages),
            |chunk, pages| {
                out.extend(groups.push(chunk, pages));
                Ok::<(), std::convert::Infallible>(())
            },
        )
        .unwrap_or_else(|never| match never {});
        out.extend(groups.take());
        return (measure::metrics_file(&layout, out).file, true);
    }
    let chunks = Chunks::new(grid.rows, grid.row_group_rows, chunk_rows(grid));
    let pieces: Vec<Range<u64>> = spread(chunks.total(), PIECES)
        .into_iter()
        .map(|i| chunks.get(i).expect("a chunk of the sweep"))
        .collect();
    let kernel = Kernel::new(grid);
    let groups = pieces
        .into_par_iter()
        .map(|r| {
            let chunk = kernel.evaluate(r.start, r.end);
            let mut groups = RowGroups::new(&layout, &descr);
            let mut pages = Vec::new();
            groups.page_encoder().encode(&chunk, &mut pages);
            // A chunk is at most a row group: it fills one, or is taken as one.
            let group = groups.push(&chunk, &mut pages);
            group.or_else(|| groups.take()).expect("the piece has rows")
        })
        .collect();
    let sample = measure::metrics_file(&layout, groups);
    let empty = measure::metrics_file(&layout, Vec::new());
    (scale(sample, empty, grid.rows, grid.row_group_rows), false)
}

/// The trajectory table's size, and whether it is exact.
fn trajectory_size(grid: &Grid, traj: &Trajectory) -> (u64, bool) {
    let layout = layout::trajectory(grid);
    let mut table = TrajectoryMeasure::new(&layout);
    if traj.rows <= EXACT_ROWS {
        for points in trajectory::batches(traj, 0..grid.rows) {
            table.write(trajectory::evaluate(grid, traj, points));
        }
        return (table.finish().file, true);
    }
    let nt = traj.t.len() as u64;
    if nt <= TRAJECTORY_PIECE_ROWS {
        // Pieces of whole points, from across the points.
        let per_piece = TRAJECTORY_PIECE_ROWS.div_ceil(nt);
        for window in spread(grid.rows.div_ceil(per_piece), TRAJECTORY_PIECES) {
            let start = window * per_piece;
            table.write(trajectory::evaluate(
                grid,
                traj,
                start..(start + per_piece).min(grid.rows),
            ));
            table.close_row_group();
        }
    } else {
        // Slices of a point's times, from across the points and the times.
        let len = TRAJECTORY_PIECE_ROWS as usize;
        let points = spread(grid.rows, TRAJECTORY_PIECES);
        let slices = spread(nt.div_ceil(TRAJECTORY_PIECE_ROWS), TRAJECTORY_PIECES);
        for (&point, &slice) in points.iter().cycle().zip(&slices) {
            let from = (slice as usize * len).min(traj.t.len() - len);
            let piece = Trajectory {
                t: traj.t[from..from + len].to_vec(),
                output: None,
                rows: len as u64,
            };
            table.write(trajectory::evaluate(grid, &piece, point..point + 1));
            table.close_row_group();
        }
    }
    let empty = TrajectoryMeasure::new(&layout).finish();
    (
        scale(table.finish(), empty, traj.rows, grid.row_group_rows),
        false,
    )
}

/// Up to `k` of the indices `0..n`, spread evenly (the middles of `k` equal
/// parts), ascending and distinct.
fn spread(n: u64, k: u64) -> Vec<u64> {
    let mut picked: Vec<u64> = (0..k.min(n))
        .map(|i| ((2 * i + 1) as u128 * n as u128 / (2 * k.min(n)) as u128) as u64)
        .collect();
    picked.dedup();
    picked
}

/// The size of a table of `rows` rows in row groups of `row_group_rows`,
/// from a `sample` of its rows and the `empty` file (module docs).
fn scale(sample: Measured, empty: Measured, rows: u64, row_group_rows: usize) -> u64 {
    let footer = sample.file.saturating_sub(empty.file + sample.data);
    let per_group = footer as f64 / sample.row_groups.max(1) as f64;
    let pages = sample.data as f64 * rows as f64 / sample.rows.max(1) as f64;
    let groups = rows.div_ceil(row_group_rows as u64) as f64;
    (empty.file as f64 + pages + per_group * groups).round() as u64
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spread_picks_the_middles_of_equal_parts() {
        assert_eq!(spread(80, 8), vec![5, 15, 25, 35, 45, 55, 65, 75]);
        assert_eq!(spread(3, 8), vec![0, 1, 2]);
        assert_eq!(spread(0, 8), Vec::<u64>::new());
        assert_eq!(spread(u64::MAX, 2).len(), 2);
    }
}
