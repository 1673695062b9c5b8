//! The `transient` and `step` groups and the trajectory table through the
//! whole pipeline: the seed's worked closed forms, an independent RK4
//! integration, dense scans of the exact response, and the files written.

use crate::common;

use arrow_array::RecordBatch;
use arrow_array::cast::AsArray;
use arrow_array::types::Float64Type;
use msd_sweep::WriteOptions;
use msd_sweep::grid::{Grid, Limits, parse};
use msd_sweep::internals::columns::Metric;
use msd_sweep::internals::columns::Metric::{PeakDisplacement, PeakTime, SettlingTime};
use msd_sweep::internals::engine::kernel::{Kernel, Rows};
use msd_sweep::internals::engine::{layout, trajectory};
use msd_sweep::physics::time;

fn load(path: &str) -> Grid {
    parse(
        &std::fs::read_to_string(path).unwrap(),
        "t",
        Limits::default(),
    )
    .unwrap()
}

fn rows(g: &Grid) -> Rows {
    Kernel::new(g).rows(0, g.rows)
}

fn traj(g: &Grid) -> RecordBatch {
    let t = g.trajectory.as_ref().unwrap();
    trajectory::evaluate(g, t, 0..g.rows).into_record_batch(&layout::trajectory(g).schema())
}

fn col<'a>(b: &'a RecordBatch, name: &str) -> &'a [f64] {
    b.column_by_name(name)
        .unwrap()
        .as_primitive::<Float64Type>()
        .values()
}

/// Checks every trajectory row of parameter value `c` (or `k`, `wf`) against `exact(t)`.
fn check(b: &RecordBatch, key: &str, value: f64, exact: impl Fn(f64) -> (f64, f64), tol: f64) {
    let (sel, t, y, v) = (col(b, key), col(b, "t"), col(b, "y"), col(b, "v"));
    let mut n = 0;
    for i in (0..b.num_rows()).filter(|&i| sel[i] == value) {
        let (ye, ve) = exact(t[i]);
        assert!(
            (y[i] - ye).abs() <= tol,
            "{key} = {value}, t = {}: y {} vs {ye}",
            t[i],
            y[i]
        );
        assert!(
            (v[i] - ve).abs() <= tol,
            "{key} = {value}, t = {}: v {} vs {ve}",
            t[i],
            v[i]
        );
        n += 1;
    }
    assert!(n > 100, "{key} = {value}: only {n} rows");
}

#[test]
fn seed_cases_a_b_c() {
    let b = traj(&load("sweeps/seed-damping-cases.toml"));
    let s5 = 5f64.sqrt();
    let (r1, r2) = (-1.5 + s5 / 2.0, -1.5 - s5 / 2.0);
    check(
        &b,
        "c",
        3.0,
        |t| {
            let y = ((3.0 + s5) * (r1 * t).exp() + (-3.0 + s5) * (r2 * t).exp()) / (10.0 * s5);
            (y, -((r1 * t).exp() - (r2 * t).exp()) / (5.0 * s5))
        },
        1e-15,
    );
    // Case B with the double root -1 (the seed's e^(-t/2) is a misprint).
    check(
        &b,
        "c",
        2.0,
        |t| (0.2 * (1.0 + t) * (-t).exp(), -0.2 * t * (-t).exp()),
        1e-15,
    );
    let w = 3f64.sqrt() / 2.0;
    check(
        &b,
        "c",
        1.0,
        |t| {
            let e = (-t / 2.0).exp();
            (
                0.2 * e * ((w * t).cos() + (w * t).sin() / 3f64.sqrt()),
                -0.4 / 3f64.sqrt() * e * (w * t).sin(),
            )
        },
        1e-15,
    );
}

#[test]
fn seed_free_and_undamped_forced_responses() {
    let b = traj(&load("sweeps/seed-free-undamped.toml"));
    for k in [1.0f64, 4.0, 9.0] {
        let w = k.sqrt();
        check(
            &b,
            "k",
            k,
            |t| (0.2 * (w * t).cos(), -0.2 * w * (w * t).sin()),
            1e-14,
        );
    }
    let b = traj(&load("sweeps/seed-undamped-forced.toml"));
    for wf in [0.3f64, 0.6, 0.9] {
        let a = 0.1 / (1.0 - wf * wf);
        check(
            &b,
            "wf",
            wf,
            |t| {
                (
                    a * ((wf * t).sin() - wf * t.sin()),
                    a * wf * ((wf * t).cos() - t.cos()),
                )
            },
            1e-13,
        );
    }
}

#[test]
fn seed_damped_forced_response_matches_the_seed_and_an_integration() {
    let g = load("sweeps/seed-damped-forced.toml");
    let b = traj(&g);
    let wf: f64 = 0.5;
    let d = (1.0 - wf * wf).powi(2) + wf * wf;
    let w = 3f64.sqrt() / 2.0;
    // The seed's yp + yh for k = m = c = 1, A = 0.1.
    let yp = |t: f64| 0.1 / d * ((1.0 - wf * wf) * (wf * t).sin() - wf * (wf * t).cos());
    let yh = |t: f64| {
        0.1 * wf * (-t / 2.0).exp() / d
            * ((w * t).cos() - (1.0 - 2.0 * wf * wf) / 3f64.sqrt() * (w * t).sin())
    };
    let (wsel, t, y, v) = (col(&b, "wf"), col(&b, "t"), col(&b, "y"), col(&b, "v"));
    let ode = common::rk4(1.0, 1.0, 1.0, 0.1, wf, 1e-3, 30_000);
    let mut checked = 0;
    for i in (0..b.num_rows()).filter(|&i| wsel[i] == wf) {
        assert!((y[i] - (yp(t[i]) + yh(t[i]))).abs() < 1e-15, "t = {}", t[i]);
        // Sample times are multiples of 0.01 = 10 RK4 steps.
        let (te, ye, ve) = ode[(t[i] / 1e-3).round() as usize];
        assert!((te - t[i]).abs() < 1e-9);
        assert!(
            (y[i] - ye).abs() < 1e-11 && (v[i] - ve).abs() < 1e-11,
            "t = {}: {} vs {ye}",
            t[i],
            y[i]
        );
        checked += 1;
    }
    assert_eq!(checked, 3001);

    // The transient columns against a dense scan of the same exact response.
    let r = rows(&g);
    let peak = r.metric(Metric::PeakDisplacement)[0];
    let peak_time = r.metric(Metric::PeakTime)[0];
    let scan = (0..=300_000)
        .map(|i| {
            let t = 30.0 * i as f64 / 300_000.0;
            ((yp(t) + yh(t)).abs(), t)
        })
        .fold((0.0, 0.0), |a, b| if b.0 > a.0 { b } else { a });
    assert!(
        peak >= scan.0 - 1e-16 && peak - scan.0 < 1e-9,
        "peak {peak} vs scan {}",
        scan.0
    );
    assert!(
        (peak_time - scan.1).abs() < 2e-4,
        "peak time {peak_time} vs {}",
        scan.1
    );
    // Settling: |yh| ends within 2 % of the steady amplitude 0.1/sqrt(d) at T.
    let settle = r.metric(Metric::SettlingTime)[0];
    let band = 0.02 * 0.1 / d.sqrt();
    assert!((yh(settle).abs() - band).abs() < 1e-12, "settling {settle}");
    assert!((0..20_000).all(|i| yh(settle + 1e-3 * (i + 1) as f64).abs() <= band * (1.0 + 1e-9)));
}

#[test]
fn step_columns_match_the_second_order_formulas() {
    let g = parse(
        "[parameters]\nm = 2.0\nk = 8.0\nc = [0.0, 1.6, 8.0, 20.0]\nf0 = 3.0\n[metrics]\ngroups = [\"system\", \"step\"]\n",
        "t",
        Limits::default(),
    )
    .unwrap();
    let r = rows(&g);
    let yf = 3.0 / 8.0;
    let get = |m: Metric, i: usize| r.metric(m)[i];
    // Undamped: peak 2 yf at pi/wn, 100 % overshoot, never settles.
    assert!((get(Metric::StepPeak, 0) - 2.0 * yf).abs() < 1e-15);
    assert!((get(Metric::StepPeakTime, 0) - std::f64::consts::PI / 2.0).abs() < 1e-15);
    assert!((get(Metric::StepOvershoot, 0) - 100.0).abs() < 1e-12);
    assert!(get(Metric::StepSettlingTime, 0).is_nan());
    // Underdamped zeta = 0.2: overshoot exp(-zeta pi / sqrt(1 - zeta^2)).
    let z: f64 = 0.2;
    let os = (-z * std::f64::consts::PI / (1.0 - z * z).sqrt()).exp();
    assert!((get(Metric::StepPeak, 1) - yf * (1.0 + os)).abs() < 1e-15);
    assert!((get(Metric::StepOvershoot, 1) - 100.0 * os).abs() < 1e-12);
    assert!(
        (get(Metric::StepPeakTime, 1) - std::f64::consts::PI / (2.0 * (1.0 - z * z).sqrt())).abs()
            < 1e-14
    );
    // Critical (c = 8 = 2 sqrt(16)) and overdamped: monotone, no peak time, no overshoot.
    for i in [2, 3] {
        assert!(get(Metric::StepPeakTime, i).is_nan());
        assert_eq!(get(Metric::StepOvershoot, i), 0.0);
        assert!((get(Metric::StepPeak, i) - yf).abs() < 1e-15);
        assert!(get(Metric::StepRiseTime, i) > get(Metric::StepRiseTime, 1));
    }
    // Critical: y = yf (1 - (1 + wn t) e^(-wn t)); the rise time runs between its 10 % and 90 % crossings.
    let wn = 2.0;
    let frac = |t: f64| 1.0 - (1.0 + wn * t) * (-wn * t).exp();
    let cross = |level: f64| {
        let (mut lo, mut hi) = (0.0, 20.0);
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if frac(mid) < level {
                lo = mid
            } else {
                hi = mid
            }
        }
        lo
    };
    assert!((get(Metric::StepRiseTime, 2) - (cross(0.9) - cross(0.1))).abs() < 1e-12);
}

#[test]
fn trajectory_file_is_written_beside_the_metrics_table() {
    let dir = tempfile::tempdir().unwrap();
    let g = load("sweeps/seed-damping-cases.toml");
    let out = dir.path().join("cases.parquet");
    let options = WriteOptions {
        output: Some(out.clone()),
        overwrite: false,
        ..Default::default()
    };
    let summary = msd_sweep::write(&g, &options, |_, _| {}).unwrap();
    let (path, rows) = summary.trajectory.unwrap();
    assert_eq!(path, dir.path().join("cases-trajectory.parquet"));
    assert_eq!(rows, 3 * 1001);
    let bytes = bytes::Bytes::from(std::fs::read(&path).unwrap());
    let reader =
        parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder::try_new(bytes).unwrap();
    let schema = reader.schema().clone();
    let names: Vec<_> = schema.fields().iter().map(|f| f.name().clone()).collect();
    assert_eq!(
        names,
        [
            "point", "m", "k", "c", "f0", "y0", "v0", "wf", "t", "y", "v"
        ]
    );
    assert_eq!(
        schema.field_with_name("v").unwrap().metadata()["unit"],
        "m/s"
    );
    let read: usize = reader.build().unwrap().map(|b| b.unwrap().num_rows()).sum();
    assert_eq!(read, 3003);
    // A second run refuses to replace either table without --overwrite.
    assert!(matches!(
        msd_sweep::write(&g, &options, |_, _| {}),
        Err(msd_sweep::Error::OutputExists(_))
    ));
    std::fs::remove_file(&out).unwrap();
    let err = msd_sweep::write(&g, &options, |_, _| {}).unwrap_err();
    assert!(
        matches!(&err, msd_sweep::Error::OutputExists(p) if *p == path),
        "{err}"
    );
}

#[test]
fn transient_columns_equal_the_per_row_metrics_in_any_chunking() {
    // The kernel shares the peak searches' shift caches between the rows of
    // a run and between the runs of a chunk (one per wf index); every row
    // must still be what the physics gives it alone, bit for bit, however the
    // rows are cut into chunks (here also ranges shorter than the wf axis and
    // starting mid-run).
    let g = parse(
        "[parameters]\nm = [0.5, 1.3]\nk = 2.0\nc = [0.0, 0.2, 2.9, 6.0]\nwf = { start = 0.2, stop = 3.0, num = 7 }\n\
         f0 = 0.4\ny0 = 0.1\nv0 = -0.3\n[metrics]\ngroups = [\"transient\"]\nhorizon = 25.0\n",
        "t",
        Limits::default(),
    )
    .unwrap();
    let kernel = Kernel::new(&g);
    let guide = time::SettlingGuide::new(g.settling_threshold);
    for (start, end) in [(0, g.rows), (3, 5), (5, 40), (13, 14), (20, 56)] {
        let r = kernel.rows(start, end);
        for (i, point) in (start..end).enumerate() {
            // Parameter columns in row order: m, k, c, f0, y0, v0, wf.
            let p: Vec<f64> = r.params.iter().map(|col| col[i]).collect();
            let (run, j) = ((point / 7) as usize, (point % 7) as usize);
            assert_eq!(
                (p[0], p[2], p[6]),
                (g.axes[0][run / 4], g.axes[2][run % 4], g.axes[6][j])
            );
            let o = time::Oscillator {
                m: p[0],
                k: p[1],
                c: p[2],
                f0: p[3],
                wf: p[6],
                y0: p[4],
                v0: p[5],
            };
            // With the sweep's settling guide, as the kernel computes them.
            let want = time::transient_metrics_guided(
                &o.response(g.critical_tolerance),
                25.0,
                &guide,
                &mut time::BasisShifts::new(),
                &mut time::DriveShifts::new(),
            );
            let got = [PeakDisplacement, PeakTime, SettlingTime].map(|k| r.metric(k)[i]);
            let want = [
                want.peak_displacement,
                want.peak_time,
                want.settling_time.unwrap_or(f64::NAN),
            ];
            for (a, b) in got.iter().zip(&want) {
                assert_eq!(
                    a.to_bits(),
                    b.to_bits(),
                    "rows {start}..{end}, point {point}: {got:?} vs {want:?}"
                );
            }
        }
    }
}
