//! The sweep: split the index space `[0, rows)` into chunks and evaluate them
//! in parallel, delivering them in order.
//!
//! Chunks never straddle a row group, and their boundaries depend only on the
//! grid (never on the thread count), so the same grid gives the same rows and
//! the same bytes whatever the parallelism. While the consumer encodes one
//! window of chunks, rayon computes the next.

use std::ops::Range;

use rayon::prelude::*;

use crate::grid::Grid;
use crate::kernel::{Chunk, Kernel};

/// Rows per chunk: small enough that a window of chunks stays a few tens of MB.
pub const CHUNK_ROWS: usize = 1 << 15;

/// The chunk ranges of a sweep of `rows` rows, cut at multiples of
/// `row_group_rows` and then every `chunk_rows` rows within a row group.
#[derive(Clone, Debug)]
pub struct Chunks {
    next: u64,
    rows: u64,
    row_group_rows: u64,
    chunk_rows: u64,
}

impl Chunks {
    /// Chunks of `rows` rows.
    pub fn new(rows: u64, row_group_rows: usize, chunk_rows: usize) -> Self {
        Chunks {
            next: 0,
            rows,
            row_group_rows: row_group_rows as u64,
            chunk_rows: chunk_rows.min(row_group_rows) as u64,
        }
    }
}

impl Iterator for Chunks {
    type Item = Range<u64>;

    fn next(&mut self) -> Option<Range<u64>> {
        if self.next >= self.rows {
            return None;
        }
        let start = self.next;
        let group_end = (start / self.row_group_rows + 1) * self.row_group_rows;
        let end = (start + self.chunk_rows).min(group_end).min(self.rows);
        self.next = end;
        Some(start..end)
    }
}

/// Evaluates every row of `grid` and hands the chunks to `consume` in point
/// order, computing the next window of chunks in parallel while `consume`
/// runs. Chunk buffers are reused from window to window, so memory stays at
/// two windows of chunks whatever the number of rows.
pub fn run<E: Send>(
    grid: &Grid,
    mut consume: impl FnMut(&mut Chunk) -> Result<(), E> + Send,
) -> Result<(), E> {
    run_staged(grid, |_, _: &mut ()| {}, |chunk, _| consume(chunk))
}

/// [`run`] with a `stage` that runs on the worker right after each chunk is
/// computed, in parallel like the kernel, while the chunk is still in cache:
/// its output `S` (a buffer reused from window to window) is handed to
/// `consume` with the chunk. The sink encodes its per-row pages there.
pub fn run_staged<S: Default + Send, E: Send>(
    grid: &Grid,
    stage: impl Fn(&Chunk, &mut S) + Sync,
    mut consume: impl FnMut(&mut Chunk, &mut S) -> Result<(), E> + Send,
) -> Result<(), E> {
    let kernel = Kernel::new(grid);
    let mut chunks = Chunks::new(grid.rows, grid.row_group_rows, CHUNK_ROWS);
    let window = 2 * rayon::current_num_threads();
    let compute = |ranges: Vec<Range<u64>>, bufs: &mut Vec<(Chunk, S)>| {
        bufs.resize_with(window, Default::default);
        bufs.truncate(ranges.len());
        bufs.par_iter_mut().zip(ranges).for_each(|((buf, s), r)| {
            kernel.evaluate_into(r.start, r.end, buf);
            stage(buf, s);
        });
    };
    let (mut ready, mut spare) = (Vec::new(), Vec::new());
    compute(chunks.by_ref().take(window).collect(), &mut ready);
    while !ready.is_empty() {
        let upcoming: Vec<_> = chunks.by_ref().take(window).collect();
        let (done, ()) = rayon::join(
            || ready.iter_mut().try_for_each(|(c, s)| consume(c, s)),
            || compute(upcoming, &mut spare),
        );
        done?;
        std::mem::swap(&mut ready, &mut spare);
    }
    Ok(())
}

/// The same chunks as [`run`], one after another on the calling thread: the
/// reference the parallel path is tested against.
pub fn run_sequential<E>(
    grid: &Grid,
    mut consume: impl FnMut(&mut Chunk) -> Result<(), E>,
) -> Result<(), E> {
    let kernel = Kernel::new(grid);
    let mut buf = Chunk::default();
    for r in Chunks::new(grid.rows, grid.row_group_rows, CHUNK_ROWS) {
        kernel.evaluate_into(r.start, r.end, &mut buf);
        consume(&mut buf)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn chunks_cover_and_respect_row_groups() {
        let all: Vec<_> = Chunks::new(25, 10, 4).collect();
        assert_eq!(
            all,
            vec![0..4, 4..8, 8..10, 10..14, 14..18, 18..20, 20..24, 24..25]
        );
        assert_eq!(Chunks::new(0, 10, 4).count(), 0);
        assert_eq!(
            Chunks::new(7, 3, 100).collect::<Vec<_>>(),
            vec![0..3, 3..6, 6..7]
        );
    }
}
