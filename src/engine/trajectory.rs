//! The trajectory table's rows: y(t) and v(t) of every combination at the
//! grid's sample times, from the exact closed forms (never a numerical
//! integration), in the model's columns.
//!
//! Rows run point by point in the metrics table's order, and within a point
//! by time. The points of a batch are evaluated in parallel.

use std::ops::Range;

use rayon::prelude::*;

use crate::columns::Twin;
use crate::grid::{Grid, Trajectory};
use crate::physics::time::{Oscillator, Response};
use crate::table::TableBatch;

/// Rows per batch (whole points only).
pub const BATCH_ROWS: usize = 1 << 16;

/// The point ranges of the batches of `grid`'s trajectory table over its
/// points `points` (all of them, `0..grid.rows`, but for a shard).
pub fn batches(traj: &Trajectory, points: Range<u64>) -> impl Iterator<Item = Range<u64>> {
    let per_batch = (BATCH_ROWS / traj.t.len()).max(1) as u64;
    let Range { start, end } = points;
    let n = end - start;
    (0..n.div_ceil(per_batch))
        .map(move |b| start + b * per_batch..start + ((b + 1) * per_batch).min(n))
}

/// The rows of points `points` at every sample time, in the columns of
/// [`super::layout::trajectory`].
pub fn evaluate(grid: &Grid, traj: &Trajectory, points: Range<u64>) -> TableBatch {
    let def = grid.def();
    let twin = def
        .twin
        .expect("a trajectory table only for oscillator models");
    let nt = traj.t.len();
    let slow_len = grid.slow_len();
    // Per point: its parameters, then each time-domain column at every time.
    let per_point: Vec<(Vec<f64>, Vec<Vec<f64>>)> = points
        .clone()
        .into_par_iter()
        .map(|p| {
            let v = grid.parameters_at(p);
            let slow = &v[..slow_len];
            let Twin {
                m,
                k,
                c,
                f0,
                y0,
                v0,
            } = twin(slow);
            let osc = Oscillator {
                m,
                k,
                c,
                f0,
                wf: v[slow_len],
                y0,
                v0,
            };
            let resp = Response::new(&osc, grid.critical_tolerance);
            let samples: Vec<(f64, f64)> = traj.t.iter().map(|&t| resp.eval(t)).collect();
            let columns = def
                .trajectory
                .iter()
                .map(|col| {
                    samples
                        .iter()
                        .map(|&(y, v)| (col.value)(slow, y, v))
                        .collect()
                })
                .collect();
            (v, columns)
        })
        .collect();
    let n = per_point.len() * nt;
    let repeat = |i: usize| -> Vec<f64> {
        per_point
            .iter()
            .flat_map(|(v, _)| std::iter::repeat_n(v[i], nt))
            .collect()
    };
    let mut floats = Vec::new();
    for i in 0..grid.axes.len() {
        floats.push(repeat(i));
        if let Some(alias) = grid
            .fast_alias
            .as_ref()
            .filter(|_| grid.has_alias_column(i))
        {
            // The values as the grid gave them, not converted back.
            let nw = alias.len() as u64;
            let col = points
                .clone()
                .flat_map(|p| std::iter::repeat_n(alias[(p % nw) as usize], nt));
            floats.push(col.collect());
        }
    }
    floats.push(traj.t.iter().copied().cycle().take(n).collect());
    for j in 0..def.trajectory.len() {
        floats.push(
            per_point
                .iter()
                .flat_map(|(_, c)| c[j].iter().copied())
                .collect(),
        );
    }
    TableBatch {
        point: points.flat_map(|p| std::iter::repeat_n(p, nt)).collect(),
        floats,
    }
}
