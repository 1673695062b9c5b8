//! The `transient` group's throughput by damping class, on one thread:
//! `cargo run --release --example transient_by_class [REPS]`.
//!
//! The systems are those of the criterion `time_domain` bench grid (m, k in
//! [0.5, 2], c in [0, 3], 20 points each; wf in [0.1, 3], 10 points; f0 =
//! 0.1, y0 = 0.1, horizon 30), split by damping class. Each run's responses
//! are built as the sweep's kernel builds them (one `Response::new` a run,
//! `Response::at_frequency` for its wf values) and share its shift caches;
//! each class prints its rows and the best rows/s of REPS passes (7 by
//! default). The peak and settling metrics are the kernel's, without its
//! columns and threads.

use std::time::Instant;

use msd_sweep::physics::time::{
    BasisShifts, DEFAULT_CRITICAL_TOL, DEFAULT_SETTLING_THRESHOLD, DriveShifts, Oscillator,
    SettlingGuide, transient_metrics_guided,
};

/// `n` evenly spaced points from `a` to `b`.
fn linspace(a: f64, b: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| a + (b - a) * i as f64 / (n - 1) as f64)
        .collect()
}

/// The classes reported, by damping ratio.
const CLASSES: [&str; 4] = [
    "undamped (c = 0)",
    "zeta < 0.2",
    "0.2 <= zeta < 1",
    "zeta >= 1",
];

fn class_of(m: f64, k: f64, c: f64) -> usize {
    let zeta = c / (2.0 * (m * k).sqrt());
    if c == 0.0 {
        0
    } else if zeta < 0.2 {
        1
    } else if zeta < 1.0 {
        2
    } else {
        3
    }
}

fn main() {
    let reps: usize = std::env::args()
        .nth(1)
        .map_or(7, |r| r.parse().expect("REPS is a count of passes"));
    let axis = linspace(0.5, 2.0, 20);
    let damping = linspace(0.0, 3.0, 20);
    let wfs = linspace(0.1, 3.0, 10);
    let horizon = 30.0;
    // The runs of each class: a run is one (m, k, c), its rows the wf axis.
    let mut runs: Vec<Vec<Oscillator>> = vec![Vec::new(); CLASSES.len()];
    for &m in &axis {
        for &k in &axis {
            for &c in &damping {
                runs[class_of(m, k, c)].push(Oscillator {
                    m,
                    k,
                    c,
                    f0: 0.1,
                    wf: wfs[0],
                    y0: 0.1,
                    v0: 0.0,
                });
            }
        }
    }
    let guide = SettlingGuide::new(DEFAULT_SETTLING_THRESHOLD);
    for (name, class) in CLASSES.iter().zip(&runs) {
        let rows = class.len() * wfs.len();
        let mut best = f64::INFINITY;
        for _ in 0..reps.max(1) {
            let start = Instant::now();
            let mut sum = 0.0;
            let mut drives = vec![DriveShifts::new(); wfs.len()];
            for osc in class {
                let run = osc.response(DEFAULT_CRITICAL_TOL);
                let mut basis = BasisShifts::new();
                for (&wf, drive) in wfs.iter().zip(drives.iter_mut()) {
                    let r = run.at_frequency(wf);
                    let t = transient_metrics_guided(&r, horizon, &guide, &mut basis, drive);
                    sum += t.peak_displacement + t.settling_time.unwrap_or(0.0);
                }
            }
            std::hint::black_box(sum);
            best = best.min(start.elapsed().as_secs_f64());
        }
        println!(
            "{name:18} {rows:6} rows  {:.2} M rows/s on one thread (best of {})",
            rows as f64 / best / 1e6,
            reps.max(1)
        );
    }
}
