//! Checks the exact step metrics of `msd_sweep::physics::time::step_metrics`
//! against python-control's `step_info`, whose definitions they follow in
//! continuous time.
//!
//! The reference is `tests/fixtures/step_info.csv`, made with python-control
//! 0.10.2 (numpy 2.4.6, scipy 1.17.1) by
//! `python3 tests/fixtures/make_step_info.py`: for each system (m, k, c, f0)
//! it samples the step response of `f0 / (m s² + c s + k)` on a uniform grid of
//! 200001 points (spacing `dt`, recorded per row) long enough to settle, and
//! records `step_info`'s metrics. python-control's samples are exact up to
//! rounding (matrix-exponential discretisation of a constant input), so the
//! only differences expected are those of reading metrics off a grid; every
//! tolerance below is that grid error, derived in the comments, not a fit.
//!
//! The systems cover underdamped (zeta 0.05 to 0.9), critically damped
//! (`c = 2 sqrt(k m)` exactly), overdamped (zeta 1.5, 3, 10), m from 0.01 to
//! 100, k from 0.1 to 1e4, and negative f0.

use msd_sweep::physics::time::{Step, step_metrics};

/// Damping regime of a fixture system, decided here from `zeta` so that the
/// expectations do not depend on msd-sweep's own classification.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Class {
    Underdamped,
    Critical,
    Overdamped,
}

fn class_of(m: f64, k: f64, c: f64) -> Class {
    let zeta = c / (2.0 * (k * m).sqrt());
    assert!(c > 0.0, "fixture system m={m} k={k} c={c} must settle");
    if (zeta - 1.0).abs() <= CRITICAL_TOL {
        Class::Critical
    } else if zeta < 1.0 {
        Class::Underdamped
    } else {
        Class::Overdamped
    }
}

/// Tolerance on `|zeta - 1|` for the critical class, as in msd-sweep's default.
const CRITICAL_TOL: f64 = 1e-9;

/// Relative allowance for rounding in python-control's samples: 200000
/// matrix-vector steps accumulate far less than this (observed ~1e-13).
const ROUNDING: f64 = 1e-9;

/// One fixture row.
struct Row {
    m: f64,
    k: f64,
    c: f64,
    f0: f64,
    dt: f64,
    rise_time: f64,
    settling_time: f64,
    peak: f64,
    peak_time: f64,
    overshoot: f64,
    steady_state: f64,
}

fn load() -> Vec<Row> {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/fixtures/step_info.csv");
    let text = std::fs::read_to_string(path).expect("read tests/fixtures/step_info.csv");
    let mut lines = text
        .lines()
        .filter(|l| !l.starts_with('#') && !l.trim().is_empty());
    let header: Vec<&str> = lines.next().expect("header line").split(',').collect();
    let col = |name: &str| {
        header
            .iter()
            .position(|h| h.trim() == name)
            .unwrap_or_else(|| panic!("column {name} missing from fixture header"))
    };
    let idx = [
        "m",
        "k",
        "c",
        "f0",
        "dt",
        "RiseTime",
        "SettlingTime",
        "Peak",
        "PeakTime",
        "Overshoot",
        "SteadyStateValue",
    ]
    .map(col);
    lines
        .map(|line| {
            let cells: Vec<&str> = line.split(',').collect();
            assert_eq!(cells.len(), header.len(), "ragged fixture line: {line}");
            let v = idx.map(|i| {
                cells[i]
                    .trim()
                    .parse::<f64>()
                    .unwrap_or_else(|e| panic!("bad number {:?} in {line}: {e}", cells[i]))
            });
            Row {
                m: v[0],
                k: v[1],
                c: v[2],
                f0: v[3],
                dt: v[4],
                rise_time: v[5],
                settling_time: v[6],
                peak: v[7],
                peak_time: v[8],
                overshoot: v[9],
                steady_state: v[10],
            }
        })
        .collect()
}

fn check(r: &Row) {
    let name = format!("system m={} k={} c={} f0={}", r.m, r.k, r.c, r.f0);
    let class = class_of(r.m, r.k, r.c);
    let st: Step = step_metrics(r.m, r.k, r.c, r.f0, CRITICAL_TOL, (0.1, 0.9), 0.02);
    let yf = r.f0 / r.k;
    let ayf = yf.abs();
    let dt = r.dt;

    // Same final value on both sides (python-control uses sys.dcgain()).
    assert!(
        (r.steady_state - yf).abs() <= 1e-14 * ayf,
        "{name}: SteadyStateValue {} vs f0/k {yf}",
        r.steady_state
    );

    // Rise time: python-control takes, for each level, the first grid point
    // at or after the exact first crossing, i.e. each end is late by [0, dt);
    // their difference is therefore within dt of the exact rise time. 2 dt
    // leaves room for a crossing landing on a grid point within rounding.
    let rise = st
        .rise_time
        .unwrap_or_else(|| panic!("{name}: no rise time"));
    assert!(
        (rise - r.rise_time).abs() <= 2.0 * dt,
        "{name}: rise time {rise} vs python-control {} (dt {dt})",
        r.rise_time
    );

    // Settling time: python-control reports the grid point after the last
    // sample outside the band, i.e. the exact last exit rounded up to the
    // grid, late by (0, dt]. (It would be early by up to a half period if the
    // grid stepped over an excursion outside the band narrower than dt; none
    // of the fixture's systems does, and such a miss would fail here rather
    // than be tolerated.)
    let settle = st
        .settling_time
        .unwrap_or_else(|| panic!("{name}: no settling time"));
    assert!(
        (settle - r.settling_time).abs() <= 2.0 * dt,
        "{name}: settling time {settle} vs python-control {} (dt {dt})",
        r.settling_time
    );

    let peak = st.peak.unwrap_or_else(|| panic!("{name}: no peak"));
    let overshoot = st
        .overshoot
        .unwrap_or_else(|| panic!("{name}: no overshoot"));
    // A grid maximum can never exceed the true supremum (up to rounding).
    assert!(
        r.peak <= peak * (1.0 + ROUNDING),
        "{name}: python-control peak {} above exact supremum {peak}",
        r.peak
    );
    let peak_tol = if class == Class::Underdamped {
        // The exact peak is the maximum at tp = pi/wd, where y' = 0; the
        // nearest sample is within dt/2 of it, so by Taylor's theorem the grid
        // maximum is below it by at most (dt/2)² / 2 · sup|y''|. With
        // y' = yf (wn²/wd) e^(-a t) sin(wd t), |y''| <= |yf| wn³/wd.
        let wn = (r.k / r.m).sqrt();
        let zeta = r.c / (2.0 * (r.k * r.m).sqrt());
        let wd = wn * (1.0 - zeta * zeta).sqrt();
        let tol = dt * dt / 8.0 * ayf * wn.powi(3) / wd + ROUNDING * ayf;
        // The exact peak is attained, and python-control's PeakTime is the
        // sample nearest it: within dt/2, doubled for rounding ties between
        // neighbouring samples on the flat top.
        let tp = st
            .peak_time
            .unwrap_or_else(|| panic!("{name}: underdamped but no peak time"));
        assert!(
            (tp - r.peak_time).abs() <= 2.0 * dt,
            "{name}: peak time {tp} vs python-control {} (dt {dt})",
            r.peak_time
        );
        tol
    } else {
        // Monotone approach: the supremum |yf| is never attained, msd-sweep
        // reports no peak time and python-control's PeakTime is merely the
        // end of its grid. Its grid maximum is |yf| (1 - u(tfinal)) with the
        // residual u(tfinal) <= 21 e^-20 ≈ 4.3e-8 for the fixture's tfinal
        // (20 / (zeta wn) critical, 20 / slow pole overdamped).
        assert_eq!(
            st.peak_time, None,
            "{name}: monotone response must have no peak time (python-control: {})",
            r.peak_time
        );
        assert_eq!(overshoot, 0.0, "{name}: monotone response overshoots");
        1e-6 * ayf
    };
    assert!(
        peak - r.peak <= peak_tol,
        "{name}: peak {peak} vs python-control {} (tolerance {peak_tol:e})",
        r.peak
    );
    // Overshoot = 100 (peak - |yf|) / |yf| on both sides, so the peak
    // tolerance carries over scaled by 100 / |yf| (overshoot in percent).
    let os_tol = 100.0 * peak_tol / ayf + 1e-9;
    assert!(
        (overshoot - r.overshoot).abs() <= os_tol,
        "{name}: overshoot {overshoot} % vs python-control {} % (tolerance {os_tol:e})",
        r.overshoot
    );
}

#[test]
fn step_metrics_match_python_control_step_info() {
    let rows = load();
    assert!(rows.len() >= 15, "fixture has only {} systems", rows.len());
    let classes: Vec<Class> = rows.iter().map(|r| class_of(r.m, r.k, r.c)).collect();
    for class in [Class::Underdamped, Class::Critical, Class::Overdamped] {
        assert!(classes.contains(&class), "fixture lacks a {class:?} system");
    }
    assert!(rows.iter().any(|r| r.f0 < 0.0), "fixture lacks negative f0");
    for r in &rows {
        check(r);
    }
}
