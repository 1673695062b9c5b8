//! The sweep: split the index space `[0, rows)` into chunks and evaluate them
//! in parallel, delivering them in order.
//!
//! Chunks never straddle a row group, and their boundaries depend only on the
//! grid (never on the thread count), so the same grid gives the same rows and
//! the same bytes whatever the parallelism. While the consumer takes the
//! chunks in order, rayon computes the ones after them.

use std::collections::BTreeMap;
use std::ops::Range;
use std::panic::{self, AssertUnwindSafe};
use std::sync::mpsc;
use std::thread;

use crate::columns::Group;
use crate::engine::kernel::{Chunk, Kernel};
use crate::grid::Grid;

/// Rows per chunk: small enough that a window of chunks stays a few tens of MB.
pub const CHUNK_ROWS: usize = 1 << 15;

/// Rows per chunk when a time-domain group (`transient`, `step`) is asked
/// for. A row of those costs microseconds instead of nanoseconds, so a chunk
/// of [`CHUNK_ROWS`] is milliseconds of one thread's work: a sweep of a few
/// thousand systems would be one chunk on one core. Smaller chunks keep both
/// cores busy on such sweeps; their per-chunk overhead is negligible there.
pub const TIME_CHUNK_ROWS: usize = 1 << 12;

/// The chunk size of `grid`'s sweep: [`TIME_CHUNK_ROWS`] with a time-domain
/// group, [`CHUNK_ROWS`] otherwise. It depends on the grid alone, so the rows
/// and bytes of a run stay the same whatever the thread count.
pub fn chunk_rows(grid: &Grid) -> usize {
    if grid
        .groups
        .iter()
        .any(|g| matches!(g, Group::Transient | Group::Step))
    {
        TIME_CHUNK_ROWS
    } else {
        CHUNK_ROWS
    }
}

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

impl Chunks {
    /// Chunks per full row group.
    fn per_group(&self) -> u64 {
        self.row_group_rows.div_ceil(self.chunk_rows)
    }

    /// The number of chunks of the whole sweep (those already taken too),
    /// without walking them.
    pub fn total(&self) -> u64 {
        let full = self.rows / self.row_group_rows;
        let rest = self.rows % self.row_group_rows;
        full * self.per_group() + rest.div_ceil(self.chunk_rows)
    }

    /// The range of chunk `i` of the whole sweep (counting from the first,
    /// whatever was taken), without walking the chunks before it.
    pub fn get(&self, i: u64) -> Option<Range<u64>> {
        let (group, j) = (i / self.per_group(), i % self.per_group());
        let group_start = group.checked_mul(self.row_group_rows)?;
        let start = group_start + j * self.chunk_rows;
        let end = (start + self.chunk_rows)
            .min(group_start.saturating_add(self.row_group_rows))
            .min(self.rows);
        (start < self.rows).then_some(start..end)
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

/// Chunk buffers in flight per worker thread: while the consumer takes one,
/// each worker has the next to compute. More (8 was measured) is no faster,
/// as the file thread, not the consumer, is what waits for the disk.
pub const WINDOW_PER_THREAD: usize = 2;

/// Evaluates every row of `grid` and hands the chunks to `consume` in point
/// order, computing the chunks ahead in parallel while `consume` runs. Chunk
/// buffers are reused, so memory stays at a fixed window of chunks whatever
/// the number of rows. (The benches' entry point; the writers stage their
/// own work through [`for_each_chunk_staged`].)
#[cfg(feature = "internals")]
pub fn for_each_chunk<E>(
    grid: &Grid,
    mut consume: impl FnMut(&mut Chunk) -> Result<(), E>,
) -> Result<(), E> {
    for_each_chunk_staged(
        grid,
        0..grid.rows,
        |_, _: &mut ()| {},
        |chunk, _| consume(chunk),
    )
}

/// [`for_each_chunk`] over the points `points` (all of them, or a shard's),
/// with a `stage` that runs on the worker right after each chunk is
/// computed, in parallel like the kernel, while the chunk is still in cache:
/// its output `S` (a buffer reused like the chunk) is handed to `consume` with
/// the chunk. The sink encodes its per-row pages there.
///
/// `consume` runs on the calling thread. Called from outside the rayon pool
/// (as the command line does), the consumer never holds a worker: when it
/// waits for the disk, the workers go on filling the window of
/// [`WINDOW_PER_THREAD`] chunks per thread. Called from a worker (inside
/// `ThreadPool::install`), the waits run pending chunks on that worker.
///
/// Chunks and row groups are cut from `points.start`, so they depend only
/// on the grid and the range; `point` stays the global row index.
pub fn for_each_chunk_staged<S: Default + Send, E>(
    grid: &Grid,
    points: Range<u64>,
    stage: impl Fn(&Chunk, &mut S) + Sync,
    mut consume: impl FnMut(&mut Chunk, &mut S) -> Result<(), E>,
) -> Result<(), E> {
    let kernel = Kernel::new(grid);
    let offset = points.start;
    let mut chunks = Chunks::new(
        points.end - points.start,
        grid.row_group_rows,
        chunk_rows(grid),
    )
    .map(|r| r.start + offset..r.end + offset);
    let window = WINDOW_PER_THREAD * rayon::current_num_threads();
    let (done_tx, done_rx) = mpsc::channel::<Done<S>>();
    let (kernel, stage) = (&kernel, &stage);
    rayon::in_place_scope(|scope| {
        let mut free: Vec<Box<(Chunk, S)>> = Vec::new();
        // Results that arrived ahead of their turn, by sequence number.
        let mut early: BTreeMap<usize, Box<(Chunk, S)>> = BTreeMap::new();
        let (mut spawned, mut consumed) = (0usize, 0usize);
        loop {
            while spawned - consumed < window {
                let Some(range) = chunks.next() else { break };
                let mut buf = free.pop().unwrap_or_default();
                let tx = done_tx.clone();
                let seq = spawned;
                scope.spawn(move |_| {
                    let result = panic::catch_unwind(AssertUnwindSafe(|| {
                        kernel.evaluate_into(range.start, range.end, &mut buf.0);
                        stage(&buf.0, &mut buf.1);
                        buf
                    }));
                    // The receiver is gone only if the consumer already failed.
                    let _ = tx.send((seq, result));
                });
                spawned += 1;
            }
            if spawned == consumed {
                return Ok(());
            }
            let mut buf = loop {
                if let Some(buf) = early.remove(&consumed) {
                    break buf;
                }
                let (seq, result) = receive(&done_rx);
                let buf = result.unwrap_or_else(|payload| panic::resume_unwind(payload));
                early.insert(seq, buf);
            };
            consumed += 1;
            let (chunk, staged) = &mut *buf;
            consume(chunk, staged)?;
            free.push(buf);
        }
    })
}

/// A computed chunk with its sequence number, or the panic that stopped it.
type Done<S> = (usize, thread::Result<Box<(Chunk, S)>>);

/// The next finished chunk. On a worker of the pool, waiting runs the jobs
/// queued on that worker (with one thread, the chunks waited for are there);
/// only local ones, so an unrelated job is never nested inside the consumer.
fn receive<T>(rx: &mpsc::Receiver<T>) -> T {
    loop {
        match rx.try_recv() {
            Ok(v) => return v,
            Err(mpsc::TryRecvError::Disconnected) => unreachable!("the sender is held"),
            Err(mpsc::TryRecvError::Empty) => {}
        }
        match rayon::yield_local() {
            Some(rayon::Yield::Executed) => continue,
            // Outside the pool, or nothing left to run here: the chunks
            // waited for are running elsewhere.
            _ => return rx.recv().expect("the sender is held"),
        }
    }
}

/// The same chunks as [`for_each_chunk`], one after another on the calling thread: the
/// reference the parallel path is tested against.
#[cfg(feature = "internals")]
pub fn for_each_chunk_sequential<E>(
    grid: &Grid,
    mut consume: impl FnMut(&mut Chunk) -> Result<(), E>,
) -> Result<(), E> {
    let kernel = Kernel::new(grid);
    let mut buf = Chunk::default();
    for r in Chunks::new(grid.rows, grid.row_group_rows, chunk_rows(grid)) {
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
        // Counted and found without walking them, as walked.
        for (rows, group, chunk) in [
            (25, 10, 4),
            (0, 10, 4),
            (7, 3, 100),
            (1 << 20, 5000, 1 << 15),
        ] {
            let c = Chunks::new(rows, group, chunk);
            let walked: Vec<_> = c.clone().collect();
            assert_eq!(c.total(), walked.len() as u64);
            for (i, r) in walked.iter().enumerate() {
                assert_eq!(c.get(i as u64).as_ref(), Some(r));
            }
            assert_eq!(c.get(walked.len() as u64), None);
        }
        let huge = Chunks::new(1 << 60, 1 << 20, 1 << 15);
        assert_eq!(huge.total(), 1 << 45);
        assert_eq!(
            huge.get((1 << 45) - 1),
            Some((1 << 60) - (1 << 15)..1 << 60)
        );
        assert_eq!(
            Chunks::new(7, 3, 100).collect::<Vec<_>>(),
            vec![0..3, 3..6, 6..7]
        );
    }

    fn test_grid() -> Grid {
        // 3 x 2 x 5 runs of 40001 wf values: 1200030 rows in row groups of
        // 200000, so chunks are cut at row groups too, and there are more
        // chunks than fit in a window.
        crate::grid::parse(
            "[parameters]\nm = [1.0, 2.0, 3.0]\nk = [1.0, 4.0]\n\
             c = { start = 0.0, stop = 2.0, num = 5 }\nwf = { start = 0.0, stop = 3.0, num = 40001 }\n\
             [output]\nrow_group_rows = 200000\n",
            "g",
            crate::grid::Limits::default(),
        )
        .unwrap()
    }

    /// (start, len, a per-row metric's values) of a chunk.
    type Fingerprint = (u64, usize, Vec<f64>);

    fn fingerprint(c: &Chunk) -> Fingerprint {
        let per_row = c.metrics.iter().find(|m| m.len() == c.len);
        (c.start, c.len, per_row.cloned().unwrap_or_default())
    }

    /// The fingerprints of every chunk [`for_each_chunk`] delivers, in delivery order.
    fn delivered(g: &Grid) -> Vec<Fingerprint> {
        let mut out = Vec::new();
        for_each_chunk(g, |c| -> Result<(), ()> {
            out.push(fingerprint(c));
            Ok(())
        })
        .unwrap();
        out
    }

    #[test]
    fn chunks_arrive_in_order_from_any_thread() {
        let g = test_grid();
        let mut reference = Vec::new();
        for_each_chunk_sequential(&g, |c| -> Result<(), ()> {
            reference.push(fingerprint(c));
            Ok(())
        })
        .unwrap();
        let expected = Chunks::new(g.rows, g.row_group_rows, chunk_rows(&g)).count();
        assert_eq!(reference.len(), expected);
        assert!(
            expected > WINDOW_PER_THREAD * 3,
            "more chunks than a window"
        );
        assert!(reference.iter().all(|(_, _, m)| !m.is_empty()));
        // From outside any pool (the global one), and from a worker of
        // pools of one thread (where waiting must run the chunks itself) and
        // of three.
        assert!(delivered(&g) == reference, "outside a pool");
        for threads in [1, 3] {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            let inside = pool.install(|| delivered(&g));
            assert!(inside == reference, "inside a pool of {threads}");
        }
    }

    #[test]
    fn consumer_error_stops_the_sweep() {
        let g = test_grid();
        let mut seen = 0;
        let result = for_each_chunk(&g, |_| {
            seen += 1;
            if seen == 3 { Err("stop") } else { Ok(()) }
        });
        assert_eq!(result, Err("stop"));
        assert_eq!(seen, 3);
    }

    #[test]
    fn a_panicking_stage_panics_the_caller_instead_of_hanging() {
        let g = test_grid();
        let third = 2 * chunk_rows(&g) as u64;
        let caught = panic::catch_unwind(AssertUnwindSafe(|| {
            for_each_chunk_staged(
                &g,
                0..g.rows,
                |c, _: &mut ()| assert!(c.start < third || g.rows <= third, "stage failed"),
                |_, _| Ok::<(), ()>(()),
            )
        }));
        let payload = caught.expect_err("the stage's panic reaches the caller");
        let message = payload
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| payload.downcast_ref::<String>().cloned())
            .unwrap_or_default();
        assert!(message.contains("stage failed"), "{message}");
    }
}
