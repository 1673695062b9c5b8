//! Throughput benches, in rows per second.
//!
//! - `kernel`: the system + response columns into memory, all cores, no Parquet.
//! - `end_to_end`: grid → complete Parquet file on disk (zstd), all cores.
//! - `time_domain`: the `transient` group (rows/s) and the `step` group (systems/s).
//! - `smoke`: kernel and end-to-end on a small grid, sized for CI (`cargo bench --bench sweep -- smoke`).
//!
//! Compare against a saved baseline:
//! `cargo bench --bench sweep -- --save-baseline main`, then after a change
//! `cargo bench --bench sweep -- --baseline main`.

use std::hint::black_box;
use std::time::Duration;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use msd_sweep::RunOptions;
use msd_sweep::engine::sweep;
use msd_sweep::grid::{Grid, Limits, parse};

/// The peers' comparison grid (40 × 40 × 40 systems × 250 frequencies), with
/// the wf axis shortened to `nw` points.
fn bench_grid(nw: usize) -> Grid {
    let text = format!(
        "[parameters]\nm = {{ start = 0.5, stop = 2.0, num = 40 }}\nk = {{ start = 0.5, stop = 2.0, num = 40 }}\n\
         c = {{ start = 0.05, stop = 3.0, num = 40 }}\nwf = {{ start = 0.0, stop = 3.0, num = {nw} }}\nf0 = 0.1\n"
    );
    parse(&text, "bench", Limits::default()).unwrap()
}

fn kernel_rows(grid: &Grid) -> u64 {
    let mut rows = 0u64;
    sweep::run(grid, |cols| {
        rows += black_box(cols).len() as u64;
        Ok::<_, ()>(())
    })
    .unwrap();
    rows
}

fn end_to_end(grid: &Grid, dir: &std::path::Path) {
    let options = RunOptions {
        output: Some(dir.join("bench.parquet")),
        overwrite: true,
        ..Default::default()
    };
    msd_sweep::run(grid, &options, |_, _| {}).unwrap();
}

fn kernel(c: &mut Criterion) {
    let grid = bench_grid(250);
    let mut g = c.benchmark_group("kernel");
    g.throughput(Throughput::Elements(grid.rows));
    g.sample_size(10);
    g.bench_function("system+response 16M", |b| b.iter(|| kernel_rows(&grid)));
    g.finish();
}

fn e2e(c: &mut Criterion) {
    let dir = tempfile::tempdir_in(env!("CARGO_TARGET_TMPDIR")).unwrap();
    let grid = bench_grid(250);
    let mut g = c.benchmark_group("end_to_end");
    g.throughput(Throughput::Elements(grid.rows));
    g.sample_size(10);
    g.measurement_time(Duration::from_secs(30));
    g.bench_function("parquet zstd 16M", |b| {
        b.iter(|| end_to_end(&grid, dir.path()))
    });
    g.finish();
}

/// A grid of 8000 systems of every damping class with the `transient` and
/// `step` groups (and y0 = 0.1 so that free systems have a transient too).
fn time_grid(groups: &str, nw: usize) -> Grid {
    let text = format!(
        "[parameters]\nm = {{ start = 0.5, stop = 2.0, num = 20 }}\nk = {{ start = 0.5, stop = 2.0, num = 20 }}\n\
         c = {{ start = 0.0, stop = 3.0, num = 20 }}\nwf = {{ start = 0.1, stop = 3.0, num = {nw} }}\nf0 = 0.1\ny0 = 0.1\n\
         [metrics]\ngroups = [{groups}]\nhorizon = 30.0\n"
    );
    parse(&text, "bench", Limits::default()).unwrap()
}

fn time_domain(c: &mut Criterion) {
    let mut g = c.benchmark_group("time_domain");
    g.sample_size(10);
    let transient = time_grid("\"transient\"", 10);
    g.throughput(Throughput::Elements(transient.rows));
    g.bench_function("transient 80k rows", |b| b.iter(|| kernel_rows(&transient)));
    // Step metrics are per system: 8000 systems, one wf each.
    let step = time_grid("\"step\"", 1);
    g.throughput(Throughput::Elements(step.rows));
    g.bench_function("step 8k systems", |b| b.iter(|| kernel_rows(&step)));
    g.finish();
}

fn smoke(c: &mut Criterion) {
    let dir = tempfile::tempdir_in(env!("CARGO_TARGET_TMPDIR")).unwrap();
    let grid = bench_grid(10);
    let mut g = c.benchmark_group("smoke");
    g.throughput(Throughput::Elements(grid.rows));
    g.sample_size(10);
    g.warm_up_time(Duration::from_millis(300));
    g.measurement_time(Duration::from_secs(1));
    g.bench_function("kernel 640k", |b| b.iter(|| kernel_rows(&grid)));
    g.bench_function("end_to_end 640k", |b| {
        b.iter(|| end_to_end(&grid, dir.path()))
    });
    g.finish();
}

criterion_group!(benches, kernel, e2e, time_domain, smoke);
criterion_main!(benches);
