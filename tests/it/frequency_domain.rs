//! The `system` and `response` columns against the seed's worked numbers,
//! identities between columns, a brute-force frequency scan, an independent
//! time integration of the ODE, and properties over seeded random systems.

mod common;

use msd_sweep::internals::columns::Metric;
use msd_sweep::internals::engine::kernel::{Kernel, Rows};
use msd_sweep::grid::{Limits, parse};
use msd_sweep::physics::sdof::{DampingClass, System};
use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed};

fn sweep(text: &str) -> Rows {
    let g = parse(text, "t", Limits::default()).unwrap();
    Kernel::new(&g).rows(0, g.rows)
}

use crate::common::rel;

#[test]
fn seed_resonance_curves() {
    let cols = sweep(&std::fs::read_to_string("sweeps/seed-resonance.toml").unwrap());
    let n = 301;
    assert_eq!(cols.len(), 5 * n);
    for (i, &c) in [0.0, 0.3, 0.5, 0.7, 1.0].iter().enumerate() {
        let rows = i * n..(i + 1) * n;
        assert_eq!(cols.params[2][rows.start], c);
        let zeta = c / 2.0;
        let amp = &cols.metric(Metric::Amplitude)[rows.clone()];
        let wf = &cols.params[6][rows.clone()];
        let (imax, &amax) = amp
            .iter()
            .enumerate()
            .max_by(|a, b| a.1.total_cmp(b.1))
            .unwrap();
        let wr = cols.metric(Metric::ResonanceFrequency)[rows.start];
        let peak = cols.metric(Metric::PeakAmplitude)[rows.start];
        if c == 0.0 {
            // Undamped: the grid hits wf = wn = 1 exactly, where the amplitude is infinite.
            assert_eq!(amax, f64::INFINITY);
            assert_eq!(wf[imax], 1.0);
            assert_eq!(
                cols.metric(Metric::Phase)[rows.start + imax],
                std::f64::consts::FRAC_PI_2
            );
            assert_eq!(peak, f64::INFINITY);
            continue;
        }
        // Each curve peaks at wn sqrt(1 - 2 zeta^2), within the 0.01 rad/s grid spacing.
        let expected = (1.0 - 2.0 * zeta * zeta).sqrt();
        assert!((wr - expected).abs() < 1e-15, "c = {c}: {wr} vs {expected}");
        assert!(
            (wf[imax] - expected).abs() <= 0.005 + 1e-12,
            "c = {c}: scan peak at {}",
            wf[imax]
        );
        assert!(amax <= peak * (1.0 + 1e-12));
        assert!(peak - amax < 1e-3 * peak);
    }
    // The seed: c = 1 peaks at 0.11547 m at wf = 1/sqrt(2).
    let c1 = 4 * n;
    let peak = cols.metric(Metric::PeakAmplitude)[c1];
    assert!((peak - 0.11547).abs() < 5e-6, "{peak}");
    assert!((cols.metric(Metric::ResonanceFrequency)[c1] - 0.5f64.sqrt()).abs() < 1e-15);
    assert_eq!(cols.class[c1], DampingClass::Underdamped as i8);
    assert_eq!(cols.class[0], DampingClass::Undamped as i8);
}

#[test]
fn peak_amplitude_is_the_maximum_of_a_fine_scan() {
    for (m, k, c) in [
        (1.0, 1.0, 0.3),
        (2.5, 40.0, 1.7),
        (350.0, 30_000.0, 900.0),
        (1.0, 4.0, 2.0),
    ] {
        let s = System::new(m, k, c, 2.0, 1e-9);
        let top = 3.0 * s.wn;
        let scan = (0..=300_000)
            .map(|i| s.response(top * i as f64 / 300_000.0).amplitude)
            .fold(0.0, f64::max);
        assert!(scan <= s.peak_amplitude * (1.0 + 1e-12), "{m} {k} {c}");
        assert!(
            rel(scan, s.peak_amplitude) < 1e-8,
            "{m} {k} {c}: scan {scan} vs {}",
            s.peak_amplitude
        );
    }
}

/// Steady-state amplitude and phase by integrating the ODE (classic RK4) long
/// enough for the transient to die, then fitting y = a sin(wt) + b cos(wt) over
/// whole periods: an independent formulation of the frequency response.
fn integrated_response(m: f64, k: f64, c: f64, f0: f64, wf: f64) -> (f64, f64) {
    let zeta = c / (2.0 * (k * m).sqrt());
    let wn = (k / m).sqrt();
    let settle = 30.0 / (zeta * wn);
    let period = std::f64::consts::TAU / wf;
    let steps_per_period = 4000;
    let h = period / steps_per_period as f64;
    let total = ((settle / period).ceil() as usize + 4) * steps_per_period;
    let fit_from = total - 4 * steps_per_period;
    let (mut sa, mut sb) = (0.0, 0.0);
    for &(t, y, _) in &common::rk4(m, k, c, f0, wf, h, total)[fit_from..total] {
        sa += y * (wf * t).sin();
        sb += y * (wf * t).cos();
    }
    // Rectangle rule over whole periods is exact for trigonometric polynomials.
    let n = (4 * steps_per_period) as f64;
    let (a, b) = (2.0 * sa / n, 2.0 * sb / n); // y ≈ a sin + b cos = A sin(wt − φ)
    ((a * a + b * b).sqrt(), (-b).atan2(a))
}

#[test]
fn response_matches_an_integrated_ode() {
    for (m, k, c, f0, wf) in [
        (1.0, 1.0, 1.0, 0.1, 0.7),
        (2.0, 5.0, 3.0, -1.5, 2.5),
        (0.5, 2.0, 0.8, 1.0, 0.4),
    ] {
        let (amp, phase) = integrated_response(m, k, c, f0, wf);
        let r = System::new(m, k, c, f0, 1e-9).response(wf);
        assert!(
            rel(amp, r.amplitude) < 1e-6,
            "amplitude {amp} vs {}",
            r.amplitude
        );
        // A negative f0 flips the sign of y, which is a phase shift of π.
        let expected = if f0 < 0.0 {
            r.phase - std::f64::consts::PI
        } else {
            r.phase
        };
        assert!(
            (phase - expected).abs() < 1e-6,
            "phase {phase} vs {expected}"
        );
    }
}

#[test]
fn columns_satisfy_their_identities() {
    let cols = sweep(
        "[parameters]\nm = [0.5, 3.0]\nk = [1.0, 9.0]\nc = [0.0, 0.4, 1.0, 3.4641016151377544, 8.0]\n\
         f0 = [-2.0, 0.0, 0.7]\nwf = { start = 0.0, stop = 6.0, num = 121 }\n",
    );
    for i in 0..cols.len() {
        let (m, k, c, f0, wf) = (
            cols.params[0][i],
            cols.params[1][i],
            cols.params[2][i],
            cols.params[3][i],
            cols.params[6][i],
        );
        let get = |metric: Metric| cols.metric(metric)[i];
        let wn = get(Metric::Wn);
        let zeta = get(Metric::Zeta);
        assert!(rel(wn * wn, k / m) < 1e-14);
        assert!(rel(get(Metric::FnHz) * get(Metric::Period), 1.0) < 1e-14);
        assert!(rel(get(Metric::Bandwidth), 2.0 * zeta * wn) < 1e-14);
        if c > 0.0 {
            assert!(rel(get(Metric::QFactor) * 2.0 * zeta, 1.0) < 1e-14);
        }
        let amp = get(Metric::Amplitude);
        if amp.is_finite() {
            assert!(rel(get(Metric::VelocityAmplitude), wf * amp) < 1e-14 || amp == 0.0);
            assert!(rel(get(Metric::AccelerationAmplitude), wf * wf * amp) < 1e-14 || amp == 0.0);
            if f0 != 0.0 {
                // amplitude = |f0| / k · amplification.
                assert!(rel(amp * k / f0.abs(), get(Metric::Amplification)) < 1e-13);
                assert!(amp <= get(Metric::PeakAmplitude) * (1.0 + 1e-12));
            } else {
                assert_eq!(amp, 0.0);
            }
        }
        let r = wf / wn;
        let ampl = get(Metric::Amplification);
        let expected = 1.0 / ((1.0 - r * r).powi(2) + (2.0 * zeta * r).powi(2)).sqrt();
        if expected.is_finite() {
            assert!(rel(ampl, expected) < 1e-9, "row {i}: {ampl} vs {expected}");
            let t = (1.0 + (2.0 * zeta * r).powi(2)).sqrt() * expected;
            assert!(rel(get(Metric::Transmissibility), t) < 1e-9);
        }
        let phase = get(Metric::Phase);
        assert!((0.0..=std::f64::consts::PI).contains(&phase));
        let class = DampingClass::ALL[cols.class[i] as usize];
        let wd = get(Metric::Wd);
        match class {
            DampingClass::Undamped => assert_eq!(wd, wn),
            DampingClass::Underdamped => {
                assert!(rel(wd * wd, wn * wn * (1.0 - zeta * zeta)) < 1e-12)
            }
            _ => assert!(wd.is_nan()),
        }
        let wr = get(Metric::ResonanceFrequency);
        assert_eq!(wr.is_nan(), zeta * zeta >= 0.5, "row {i}");
    }
    // c = 2 sqrt(k m) for m = 3, k = 1 is critical up to rounding.
    assert!(cols.class.contains(&(DampingClass::CriticallyDamped as i8)));
}

proptest! {
    #![proptest_config(Config { cases: 2000, rng_seed: RngSeed::Fixed(0x5eed), failure_persistence: None, ..Config::default() })]

    /// Over random systems: the class agrees with ζ, the peak is a maximum of the
    /// curve, the amplitude at the resonance frequency equals the peak, and the
    /// response at wf = 0 is the static one.
    #[test]
    fn random_systems(
        lm in -3.0f64..3.0, lk in -3.0f64..5.0, zeta in 0.0f64..3.0,
        f0 in -10.0f64..10.0, r in 0.0f64..4.0,
    ) {
        let (m, k) = (10f64.powf(lm), 10f64.powf(lk));
        let c = 2.0 * zeta * (k * m).sqrt();
        let s = System::new(m, k, c, f0, 1e-9);
        prop_assert!(rel(s.zeta, zeta) < 1e-12 || zeta == 0.0);
        let class = s.class;
        let expect = if c == 0.0 { DampingClass::Undamped } else if (s.zeta - 1.0).abs() <= 1e-9 { DampingClass::CriticallyDamped } else if s.zeta < 1.0 { DampingClass::Underdamped } else { DampingClass::Overdamped };
        prop_assert_eq!(class, expect);
        let wf = r * s.wn;
        let resp = s.response(wf);
        prop_assert!(resp.amplitude <= s.peak_amplitude * (1.0 + 1e-12));
        if let Some(wr) = s.resonance_frequency {
            prop_assert!(rel(s.response(wr).amplitude, s.peak_amplitude) < 1e-9 || f0 == 0.0);
            prop_assert!(wr < s.wn);
        }
        let stat = s.response(0.0);
        prop_assert!(rel(stat.amplitude, f0.abs() / k) < 1e-14 || f0 == 0.0);
        prop_assert_eq!(stat.phase, 0.0);
        // The phase grows monotonically through π/2 at wf = wn when damped.
        if c > 0.0 {
            prop_assert!(rel(s.response(s.wn).phase, std::f64::consts::FRAC_PI_2) < 1e-12);
        }
    }
}
