//! Tests of the closed forms and metrics against integrations, scans and the seed.

use super::basis::{Modes, Oscillator, classify, damping_ratio};
use super::guide::{Pieces, SettlingGuide, StepGuide};
use super::halley::halley_bracketed;
use super::hermite::{Ends, end_verdict};
use super::metrics::{Step, Transient, step_metrics, transient_metrics};
use super::response::VELOCITY_EVALS;
use super::response::{OwnShift, Response, Verdict, half_width, shift_error};
use super::shifts::{BasisShifts, DriveShifts};
use super::{
    DEFAULT_CRITICAL_TOL, DEFAULT_RISE_LIMITS, DEFAULT_SETTLING_THRESHOLD, ROOT_NOISE, SLACK, TIE,
};
use super::{guide, metrics};
use crate::physics::sdof::DampingClass;
use std::f64::consts::PI;

use super::metrics::step_metrics_by;

const TOL: f64 = DEFAULT_CRITICAL_TOL;

fn osc(m: f64, k: f64, c: f64, f0: f64, wf: f64, y0: f64, v0: f64) -> Oscillator {
    Oscillator {
        m,
        k,
        c,
        f0,
        wf,
        y0,
        v0,
    }
}

fn assert_close(got: f64, want: f64, tol: f64, what: &str) {
    assert!(
        (got - want).abs() <= tol,
        "{what}: got {got:e}, want {want:e}, diff {:e} > {tol:e}",
        (got - want).abs()
    );
}

/// SplitMix64: small, seedable, good enough for drawing test systems.
struct Rng(u64);

impl Rng {
    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        let u = (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
        lo + (hi - lo) * u
    }
}

/// Adaptive Dormand–Prince 5(4) integration of the oscillator ODE,
/// returning `(y, v)` at each requested (increasing) time.
fn ode(o: &Oscillator, times: &[f64], rtol: f64) -> Vec<(f64, f64)> {
    let rhs = |t: f64, y: [f64; 2]| {
        [
            y[1],
            (o.f0 * (o.wf * t).sin() - o.c * y[1] - o.k * y[0]) / o.m,
        ]
    };
    const A: [[f64; 6]; 7] = [
        [0.0; 6],
        [1.0 / 5.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        [3.0 / 40.0, 9.0 / 40.0, 0.0, 0.0, 0.0, 0.0],
        [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0, 0.0, 0.0, 0.0],
        [
            19372.0 / 6561.0,
            -25360.0 / 2187.0,
            64448.0 / 6561.0,
            -212.0 / 729.0,
            0.0,
            0.0,
        ],
        [
            9017.0 / 3168.0,
            -355.0 / 33.0,
            46732.0 / 5247.0,
            49.0 / 176.0,
            -5103.0 / 18656.0,
            0.0,
        ],
        [
            35.0 / 384.0,
            0.0,
            500.0 / 1113.0,
            125.0 / 192.0,
            -2187.0 / 6784.0,
            11.0 / 84.0,
        ],
    ];
    const C: [f64; 7] = [0.0, 0.2, 0.3, 0.8, 8.0 / 9.0, 1.0, 1.0];
    const ERR: [f64; 7] = [
        71.0 / 57600.0,
        0.0,
        -71.0 / 16695.0,
        71.0 / 1920.0,
        -17253.0 / 339200.0,
        22.0 / 525.0,
        -1.0 / 40.0,
    ];
    let scale = o.y0.abs() + o.v0.abs() + o.f0.abs() / o.k + 1e-3;
    let atol = rtol * scale;
    let mut t = 0.0;
    let mut y = [o.y0, o.v0];
    let mut h = 1e-3 / (o.k / o.m).sqrt().max(o.c / o.m).max(o.wf).max(1.0);
    let mut out = Vec::with_capacity(times.len());
    for &target in times {
        while t < target {
            let step = h.min(target - t);
            let mut k = [[0.0; 2]; 7];
            k[0] = rhs(t, y);
            for s in 1..7 {
                let mut ys = y;
                for (j, kj) in k.iter().enumerate().take(s) {
                    ys[0] += step * A[s][j] * kj[0];
                    ys[1] += step * A[s][j] * kj[1];
                }
                k[s] = rhs(t + C[s] * step, ys);
                if s == 6 {
                    // Row 6 of A is the 5th-order solution (FSAL).
                    let mut err: f64 = 0.0;
                    for i in 0..2 {
                        let e: f64 = (0..7).map(|j| ERR[j] * k[j][i]).sum::<f64>() * step;
                        let sc = atol + rtol * ys[i].abs().max(y[i].abs());
                        err = err.max((e / sc).abs());
                    }
                    if err <= 1.0 {
                        t += step;
                        y = ys;
                    }
                    let fac = if err > 0.0 { 0.9 * err.powf(-0.2) } else { 5.0 };
                    h = step * fac.clamp(0.2, 5.0);
                }
            }
        }
        out.push((y[0], y[1]));
    }
    out
}

fn grid(t_end: f64, n: usize) -> Vec<f64> {
    (0..=n).map(|i| t_end * i as f64 / n as f64).collect()
}

#[test]
fn classification() {
    assert_eq!(classify(1.0, 1.0, 0.0, TOL), DampingClass::Undamped);
    assert_eq!(classify(1.0, 1.0, 1.0, TOL), DampingClass::Underdamped);
    assert_eq!(classify(1.0, 1.0, 2.0, TOL), DampingClass::CriticallyDamped);
    assert_eq!(classify(1.0, 1.0, 3.0, TOL), DampingClass::Overdamped);
    let c = |z: f64| 2.0 * z;
    assert_eq!(
        classify(1.0, 1.0, c(1.0 + 1e-12), TOL),
        DampingClass::CriticallyDamped
    );
    assert_eq!(
        classify(1.0, 1.0, c(1.0 - 1e-7), TOL),
        DampingClass::Underdamped
    );
    assert_eq!(
        classify(1.0, 1.0, c(1.0 + 1e-7), TOL),
        DampingClass::Overdamped
    );
    assert_eq!(
        classify(1.0, 1.0, c(1.0 + 1e-12), 0.0),
        DampingClass::Overdamped
    );
}

#[test]
fn worked_case_a_overdamped() {
    let r = osc(1.0, 1.0, 3.0, 0.0, 0.0, 0.2, 0.0).response(TOL);
    assert_eq!(r.class(), DampingClass::Overdamped);
    let s5 = 5f64.sqrt();
    let (p1, p2) = (-1.5 + s5 / 2.0, -1.5 - s5 / 2.0);
    for t in grid(20.0, 200) {
        let y = ((3.0 + s5) * (p1 * t).exp() + (-3.0 + s5) * (p2 * t).exp()) / (10.0 * s5);
        let v = -((p1 * t).exp() - (p2 * t).exp()) / (5.0 * s5);
        let (yc, vc) = r.eval(t);
        assert_close(yc, y, 1e-15, "case A y");
        assert_close(vc, v, 1e-15, "case A v");
    }
}

#[test]
fn worked_case_b_critical() {
    let r = osc(1.0, 1.0, 2.0, 0.0, 0.0, 0.2, 0.0).response(TOL);
    assert_eq!(r.class(), DampingClass::CriticallyDamped);
    for t in grid(30.0, 300) {
        let (yc, vc) = r.eval(t);
        assert_close(yc, 0.2 * (1.0 + t) * (-t).exp(), 1e-15, "case B y");
        assert_close(vc, -0.2 * t * (-t).exp(), 1e-15, "case B v");
    }
}

#[test]
fn worked_case_c_underdamped() {
    let r = osc(1.0, 1.0, 1.0, 0.0, 0.0, 0.2, 0.0).response(TOL);
    assert_eq!(r.class(), DampingClass::Underdamped);
    let s3 = 3f64.sqrt();
    for t in grid(30.0, 300) {
        let e = (-t / 2.0).exp();
        let (s, c) = (s3 / 2.0 * t).sin_cos();
        let (yc, vc) = r.eval(t);
        assert_close(yc, 0.2 * e * (c + s / s3), 1e-15, "case C y");
        assert_close(vc, -(0.4 / s3) * e * s, 1e-15, "case C v");
    }
}

#[test]
fn free_undamped_is_cosine() {
    for k in [1.0, 4.0, 9.0] {
        let r = osc(1.0, k, 0.0, 0.0, 0.0, 0.2, 0.0).response(TOL);
        assert_eq!(r.class(), DampingClass::Undamped);
        let w = k.sqrt();
        for t in grid(50.0, 500) {
            let (y, v) = r.eval(t);
            assert_close(y, 0.2 * (w * t).cos(), 1e-14, "undamped y");
            assert_close(v, -0.2 * w * (w * t).sin(), 1e-13, "undamped v");
        }
    }
}

#[test]
fn undamped_forced_from_rest() {
    for wf in [0.3, 0.6, 0.9] {
        let r = osc(1.0, 1.0, 0.0, 0.1, wf, 0.0, 0.0).response(TOL);
        let g = 0.1 / (1.0 - wf * wf);
        for t in grid(40.0, 400) {
            let (y, v) = r.eval(t);
            assert_close(y, g * ((wf * t).sin() - wf * t.sin()), 1e-14, "y");
            assert_close(v, g * wf * ((wf * t).cos() - t.cos()), 1e-14, "v");
            let (yp, vp) = r.particular(t);
            assert_close(yp, g * (wf * t).sin(), 1e-15, "yp");
            assert_close(vp, g * wf * (wf * t).cos(), 1e-15, "vp");
            let (h, dh) = r.homogeneous(t);
            assert_close(h, -g * wf * t.sin(), 1e-15, "h");
            assert_close(dh, -g * wf * t.cos(), 1e-15, "h'");
        }
        assert_close(r.steady_state_amplitude(), g, 1e-16, "amplitude");
        assert_eq!(r.steady_state_phase(), 0.0);
    }
    // Above resonance the steady state is in antiphase.
    let r = osc(1.0, 1.0, 0.0, 0.1, 2.0, 0.0, 0.0).response(TOL);
    assert_close(r.steady_state_amplitude(), 0.1 / 3.0, 1e-16, "amplitude");
    assert_eq!(r.steady_state_phase(), PI);
}

#[test]
fn damped_forced_from_rest_splits_into_parts() {
    let s3 = 3f64.sqrt();
    for wf in [0.3, 0.6, 0.9, 1.0, 1.7] {
        let r = osc(1.0, 1.0, 1.0, 0.1, wf, 0.0, 0.0).response(TOL);
        let dd = (1.0 - wf * wf).powi(2) + wf * wf;
        let amp = 0.1 / dd.sqrt();
        assert_close(r.steady_state_amplitude(), amp, 1e-16, "amplitude");
        assert_close(
            r.steady_state_phase(),
            wf.atan2(1.0 - wf * wf),
            1e-15,
            "phase",
        );
        for t in grid(30.0, 300) {
            let (s, c) = (wf * t).sin_cos();
            let yp = 0.1 / dd * ((1.0 - wf * wf) * s - wf * c);
            let vp = 0.1 * wf / dd * ((1.0 - wf * wf) * c + wf * s);
            let (sd, cd) = (s3 / 2.0 * t).sin_cos();
            let yh = 0.1 * wf * (-t / 2.0).exp() / dd * (cd - (1.0 - 2.0 * wf * wf) / s3 * sd);
            let (ypc, vpc) = r.particular(t);
            let (yhc, _) = r.homogeneous(t);
            assert_close(ypc, yp, 1e-15, "yp");
            assert_close(vpc, vp, 1e-15, "vp");
            assert_close(yhc, yh, 1e-15, "yh");
            assert_close(r.eval(t).0, yp + yh, 2e-15, "y");
            // Steady state as amplitude and phase.
            let alt = amp * (wf * t - r.steady_state_phase()).sin();
            assert_close(ypc, alt, 1e-14, "yp polar");
        }
    }
}

#[test]
fn unforced_has_zero_particular() {
    for (f0, wf) in [(0.0, 1.3), (0.7, 0.0)] {
        let r = osc(2.0, 3.0, 0.4, f0, wf, 0.1, -0.2).response(TOL);
        assert_eq!(r.particular(1.7), (0.0, 0.0));
        assert_eq!(r.steady_state_amplitude(), 0.0);
        assert_eq!(r.eval(1.7), r.homogeneous(1.7));
    }
}

#[test]
fn undamped_resonance_is_secular() {
    let r = osc(1.0, 1.0, 0.0, 0.1, 1.0, 0.0, 0.0).response(TOL);
    assert!(r.steady_state_amplitude().is_infinite());
    for t in grid(100.0, 500) {
        let (s, c) = t.sin_cos();
        let (y, v) = r.eval(t);
        assert_close(y, 0.05 * (s - t * c), 1e-14 * (1.0 + t), "y");
        assert_close(v, 0.05 * t * s, 1e-14 * (1.0 + t), "v");
        let (yp, vp) = r.particular(t);
        assert_close(yp, -0.05 * t * c, 1e-14 * (1.0 + t), "yp");
        assert_close(vp, -0.05 * (c - t * s), 1e-14 * (1.0 + t), "vp");
        assert_close(r.homogeneous(t).0, 0.05 * s, 1e-15, "h");
    }
}

#[test]
fn near_resonance_is_continuous() {
    let (m, k) = (1.5_f64, 6.0_f64);
    let wn = (k / m).sqrt();
    let base = osc(m, k, 0.0, 0.8, wn, 0.1, 0.3).response(TOL);
    // So close to resonance that `1/(wn² - wf²)` would lose ~3 digits per
    // evaluation; the exact difference from resonance is O(delta t²).
    for delta in [1e-13, -1e-13] {
        let r = osc(m, k, 0.0, 0.8, wn * (1.0 + delta), 0.1, 0.3).response(TOL);
        for t in grid(60.0, 300) {
            let (y, v) = r.eval(t);
            let (yb, vb) = base.eval(t);
            let sc = 1.0 + t * t;
            assert_close(y, yb, 1e-12 * sc, "near-resonant y");
            assert_close(v, vb, 1e-12 * sc, "near-resonant v");
        }
    }
    for delta in [1e-9, -1e-9] {
        let o = osc(m, k, 0.0, 0.8, wn * (1.0 + delta), 0.1, 0.3);
        let r = o.response(TOL);
        let times = grid(30.0, 60);
        let reference = ode(&o, &times, 1e-13);
        for (&t, &(yo, vo)) in times.iter().zip(&reference) {
            let (y, v) = r.eval(t);
            let (yb, _) = base.eval(t);
            let sc = 1.0 + t;
            assert_close(y, yo, 1e-9 * sc, "near-resonant y vs ODE");
            assert_close(v, vo, 2e-9 * sc, "near-resonant v vs ODE");
            assert_close(y, yb, 1e-7 * sc, "near-resonant y vs resonance");
        }
    }
}

#[test]
fn critical_boundary_both_sides() {
    let (m, k) = (1.3_f64, 2.1_f64);
    let cc = 2.0 * (k * m).sqrt();
    for eps in [1e-7, -1e-7, 1e-12, -1e-12] {
        let o = osc(m, k, cc * (1.0 + eps), 0.7, 1.1, 0.3, -0.4);
        // tol = 0 forces the under/overdamped forms right at the boundary.
        let exact = o.response(0.0);
        let want = if eps > 0.0 {
            DampingClass::Overdamped
        } else {
            DampingClass::Underdamped
        };
        assert_eq!(exact.class(), want);
        // The critical formula for the same system (class by a wide tol).
        let crit = o.response(1e-6);
        assert_eq!(crit.class(), DampingClass::CriticallyDamped);
        let times = grid(25.0, 100);
        let reference = ode(&o, &times, 1e-13);
        for (&t, &(yo, vo)) in times.iter().zip(&reference) {
            let (y, v) = exact.eval(t);
            let (yc, vc) = crit.eval(t);
            assert_close(y, yo, 1e-11, "boundary y vs ODE");
            assert_close(v, vo, 1e-11, "boundary v vs ODE");
            // The critical formula differs by O(|zeta - 1| (wn t)²).
            let slack = 10.0 * eps.abs() * (1.0 + t * t) + 1e-14;
            assert_close(y, yc, slack, "boundary y vs critical");
            assert_close(v, vc, slack, "boundary v vs critical");
            let (h, _) = exact.homogeneous(t);
            let (hc, _) = crit.homogeneous(t);
            assert_close(h, hc, slack, "boundary h vs critical");
        }
        // Default tolerance: 1e-12 is critical, 1e-7 is not.
        let r = o.response(TOL);
        let want = if eps.abs() < TOL {
            DampingClass::CriticallyDamped
        } else {
            want
        };
        assert_eq!(r.class(), want);
    }
}

#[test]
fn overdamped_long_times_do_not_overflow() {
    let r = osc(1.0, 1.0, 3.0, 0.0, 0.0, 0.2, 0.0).response(TOL);
    let (y, v) = r.eval(800.0);
    let rate = 1.5 - 5f64.sqrt() / 2.0;
    let want = (3.0 + 5f64.sqrt()) / (10.0 * 5f64.sqrt()) * (-rate * 800.0).exp();
    assert!(y.is_finite() && v.is_finite());
    assert_close(y / want, 1.0, 1e-12, "tail ratio");
    // Strongly overdamped (zeta = 1e4): slow mode accurate in y and v.
    let r = osc(1.0, 1.0, 2e4, 0.0, 0.0, 1.0, 0.0).response(TOL);
    let a = 1e4;
    let g = (a * a - 1.0f64).sqrt();
    let (r1, r2) = (1.0 / (a + g), a + g);
    for t in [1.0, 1e3, 1e5, 1e6] {
        let d1 = r2 / (2.0 * g);
        let d2 = -r1 / (2.0 * g);
        let y = d1 * (-r1 * t).exp() + d2 * (-r2 * t).exp();
        let v = -r1 * d1 * (-r1 * t).exp() - r2 * d2 * (-r2 * t).exp();
        let (yc, vc) = r.eval(t);
        assert_close(yc / y, 1.0, 1e-12, "strong overdamped y");
        assert_close(vc / v, 1.0, 1e-10, "strong overdamped v");
    }
}

#[test]
fn mild_overdamping_far_tail() {
    // Here `e^(-a t)` underflows while `cosh(g t)` is still finite, so
    // only the combined exponent keeps the ~1e-195 tail.
    let (m, k, zeta) = (1.0_f64, 1.0_f64, 1.1_f64);
    let r = osc(m, k, 2.0 * zeta, 0.0, 0.0, 1.0, 0.5).response(TOL);
    let g = (zeta * zeta - 1.0).sqrt();
    let (r1, r2) = (1.0 / (zeta + g), zeta + g);
    let (d1, d2) = ((r2 + 0.5) / (2.0 * g), -(r1 + 0.5) / (2.0 * g));
    for t in [100.0, 400.0, 700.0] {
        let y = d1 * (-r1 * t).exp() + d2 * (-r2 * t).exp();
        let v = -r1 * d1 * (-r1 * t).exp() - r2 * d2 * (-r2 * t).exp();
        let (yc, vc) = r.eval(t);
        assert_close(yc / y, 1.0, 1e-12, "far tail y");
        assert_close(vc / v, 1.0, 1e-12, "far tail v");
    }
}

/// `(hi, lo)` with `hi + lo = x y` exactly.
fn two_prod(x: f64, y: f64) -> (f64, f64) {
    let p = x * y;
    (p, x.mul_add(y, -p))
}

#[test]
fn damped_frequency_is_accurate_near_critical() {
    // wd = sqrt(4 k m - c²) / (2 m) loses ~6 digits to cancellation here
    // unless `c² - 4 k m` is formed with error-free products.
    let (m, k) = (1.1_f64, 1.3_f64);
    let c = 2.0 * (1.0 - 1e-10) * (k * m).sqrt();
    let (p, pe) = two_prod(c, c);
    let (q, qe) = two_prod(k, m);
    let gap = (4.0 * q - p) + (4.0 * qe - pe);
    let wd = gap.sqrt() / (2.0 * m);
    let st = step_metrics(m, k, c, 1.0, 1e-12, DEFAULT_RISE_LIMITS, 0.02);
    let tp = st.peak_time.expect("underdamped at tol 1e-12");
    assert_close(tp, PI / wd, 1e-14 * tp, "near-critical peak time");
}

/// A random system of class 0 (undamped), 1 (underdamped), 2 (critical)
/// or 3 (overdamped), forced in 70 % of draws, sometimes near resonance.
fn random_system(rng: &mut Rng, class: usize) -> Oscillator {
    let m = rng.uniform(0.5, 2.0);
    let k = rng.uniform(0.5, 5.0);
    let zeta = match class {
        0 => 0.0,
        1 => rng.uniform(0.02, 0.95),
        2 => 1.0,
        _ => rng.uniform(1.05, 12.0),
    };
    let c = 2.0 * zeta * (k * m).sqrt();
    let wn = (k / m).sqrt();
    let forced = rng.uniform(0.0, 1.0) < 0.7;
    let (f0, wf) = if forced {
        let wf = if rng.uniform(0.0, 1.0) < 0.2 {
            wn * (1.0 + rng.uniform(-1e-3, 1e-3))
        } else {
            rng.uniform(0.05, 3.0)
        };
        (rng.uniform(-2.0, 2.0), wf)
    } else {
        (0.0, 0.0)
    };
    osc(
        m,
        k,
        c,
        f0,
        wf,
        rng.uniform(-1.0, 1.0),
        rng.uniform(-1.0, 1.0),
    )
}

#[test]
fn random_systems_match_ode() {
    let mut rng = Rng(0x5EED_0001);
    for i in 0..48 {
        let o = random_system(&mut rng, i % 4);
        let r = o.response(TOL);
        let times = grid(12.0, 48);
        let reference = ode(&o, &times, 1e-13);
        let scale = reference
            .iter()
            .fold(1e-3_f64, |s, &(y, v)| s.max(y.abs()).max(v.abs()));
        for (&t, &(yo, vo)) in times.iter().zip(&reference) {
            let (y, v) = r.eval(t);
            assert_close(y, yo, 1e-10 * scale, &format!("system {i} {o:?} y({t})"));
            assert_close(v, vo, 1e-10 * scale, &format!("system {i} {o:?} v({t})"));
            let (yp, vp) = r.particular(t);
            let (h, dh) = r.homogeneous(t);
            assert_close(yp + h, y, 1e-12 * scale, "y = yp + h");
            assert_close(vp + dh, v, 1e-12 * scale, "v = vp + h'");
        }
    }
}

/// `max |y|` on a dense grid, then refined by golden-section search
/// around the best sample.
fn scan_peak(r: &Response, horizon: f64, n: usize) -> (f64, f64) {
    let dt = horizon / n as f64;
    let (mut best, mut idx) = (0.0, 0);
    for i in 0..=n {
        let y = r.eval(i as f64 * dt).0.abs();
        if y > best {
            best = y;
            idx = i;
        }
    }
    let (mut lo, mut hi) = (
        (idx as f64 - 1.0).max(0.0) * dt,
        ((idx + 1) as f64 * dt).min(horizon),
    );
    let phi = 0.5 * (5f64.sqrt() - 1.0);
    for _ in 0..80 {
        let x1 = hi - phi * (hi - lo);
        let x2 = lo + phi * (hi - lo);
        if r.eval(x1).0.abs() >= r.eval(x2).0.abs() {
            hi = x2;
        } else {
            lo = x1;
        }
    }
    let refined = r.eval(0.5 * (lo + hi)).0.abs().max(best);
    (best, refined)
}

#[test]
fn peak_matches_dense_scan() {
    let mut rng = Rng(0x5EED_0002);
    for i in 0..40 {
        let o = random_system(&mut rng, i % 4);
        let r = o.response(TOL);
        let horizon = rng.uniform(2.0, 25.0);
        let tr = transient_metrics(&r, horizon, DEFAULT_SETTLING_THRESHOLD);
        let (scan, refined) = scan_peak(&r, horizon, 100_000);
        let what = format!("system {i} {o:?} horizon {horizon}");
        let sc = refined.max(1e-300);
        assert!(
            tr.peak_displacement >= scan - 4.0 * f64::EPSILON * sc,
            "{what}: below scan"
        );
        assert_close(tr.peak_displacement, refined, 1e-12 * sc, &what);
        assert_eq!(r.eval(tr.peak_time).0.abs(), tr.peak_displacement, "{what}");
        assert!((0.0..=horizon).contains(&tr.peak_time), "{what}");
        if tr.peak_time > 0.0 && tr.peak_time < horizon {
            let [_, m1, ..] = r.bounds(0.0, horizon);
            assert!(
                r.eval(tr.peak_time).1.abs() <= 1e-12 * m1,
                "{what}: v != 0 at peak"
            );
        }
    }
}

#[test]
fn near_static_drive_peak_ends_at_the_horizon() {
    // wf = 1e-9 against wn = 1: y ≈ wf (t − sin t) rises to the horizon.
    // The derivative bounds scale with f0/k, 1e9 times the motion, so no
    // exclusion test decided and the search did not finish before the
    // value at the horizon bounded it.
    for c in [0.0, 1e-12] {
        let r = osc(1.0, 1.0, c, 1.0, 1e-9, 0.0, 0.0).response(TOL);
        let tr = transient_metrics(&r, 5.0, 0.02);
        assert_eq!(tr.peak_time, 5.0, "c = {c}");
        let want = 1e-9 * (5.0 - 5f64.sin());
        assert_close(tr.peak_displacement, want, 1e-6, "near-static peak");
    }
}

#[test]
fn peak_special_cases() {
    // Equal undamped peaks: the earliest one (t = 0) is reported.
    let r = osc(1.0, 4.0, 0.0, 0.0, 0.0, 0.2, 0.0).response(TOL);
    let tr = transient_metrics(&r, 100.0, 0.02);
    assert_eq!((tr.peak_displacement, tr.peak_time), (0.2, 0.0));
    assert_eq!(tr.settling_time, None);
    // Free undamped with v0: first maximum at t = (atan2(v0/wn, y0))/wn.
    let r = osc(1.0, 4.0, 0.0, 0.0, 0.0, 0.2, 0.6).response(TOL);
    let tr = transient_metrics(&r, 100.0, 0.02);
    assert_close(
        tr.peak_displacement,
        0.2f64.hypot(0.3),
        1e-15,
        "undamped peak",
    );
    assert_close(
        tr.peak_time,
        0.3f64.atan2(0.2) / 2.0,
        1e-14,
        "undamped peak time",
    );
    // Case C: peak at t = 0 since the free response decays.
    let r = osc(1.0, 1.0, 1.0, 0.0, 0.0, 0.2, 0.0).response(TOL);
    let tr = transient_metrics(&r, 50.0, 0.02);
    assert_eq!((tr.peak_displacement, tr.peak_time), (0.2, 0.0));
    // Identically zero response.
    let r = osc(1.0, 1.0, 0.5, 0.0, 0.0, 0.0, 0.0).response(TOL);
    let tr = transient_metrics(&r, 10.0, 0.02);
    assert_eq!(
        tr,
        Transient {
            peak_displacement: 0.0,
            peak_time: 0.0,
            settling_time: Some(0.0)
        }
    );
    // Resonance grows without bound: the peak is the last maximum.
    let r = osc(1.0, 1.0, 0.0, 0.1, 1.0, 0.0, 0.0).response(TOL);
    let tr = transient_metrics(&r, 20.0, 0.02);
    let (_, refined) = scan_peak(&r, 20.0, 100_000);
    assert_close(tr.peak_displacement, refined, 1e-13, "resonant peak");
    assert!(tr.peak_time > 6.0 * PI - 0.5 && tr.peak_time < 20.0);
    assert_eq!(tr.settling_time, None);
    // Zero horizon.
    let r = osc(1.0, 1.0, 0.5, 1.0, 1.0, -0.3, 2.0).response(TOL);
    let (p, t) = r.peak(0.0);
    assert_close(p, 0.3, 1e-16, "zero-horizon peak");
    assert_eq!(t, 0.0);
    assert_eq!(r.peak(f64::NAN), (p, 0.0));
}

/// Reference settling time from a dense scan of `|h|`, refined by
/// bisection on the last crossing.
fn scan_settling(r: &Response, level: f64, t_end: f64, n: usize) -> f64 {
    let h = |t: f64| r.homogeneous(t).0.abs();
    let dt = t_end / n as f64;
    let last = (0..=n).rev().find(|&i| h(i as f64 * dt) > level);
    let Some(i) = last else { return 0.0 };
    let (mut lo, mut hi) = (i as f64 * dt, (i + 1) as f64 * dt);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        if h(mid) > level {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    hi
}

#[test]
fn settling_matches_scan() {
    let mut rng = Rng(0x5EED_0003);
    let mut checked = 0;
    for i in 0..60 {
        let o = random_system(&mut rng, 1 + i % 3);
        let r = o.response(TOL);
        let thr = [0.02, 0.05, 0.005][i % 3];
        let t = r.settling_time(thr).expect("damped systems settle");
        let forced = o.f0 != 0.0 && o.wf > 0.0;
        let scale = if forced {
            r.steady_state_amplitude().abs()
        } else {
            o.y0.hypot(o.v0 / r.natural_frequency())
        };
        let level = thr * scale;
        let a = o.c / (2.0 * o.m);
        // Beyond 40/a every envelope here is far below the band.
        let t_end = t + 40.0 / a.min(r.natural_frequency() / (2.0 * r.damping_ratio()));
        let reference = scan_settling(&r, level, t_end, 400_000);
        let what = format!("system {i} {o:?}");
        assert_close(t, reference, 1e-12 * (1.0 + t), &what);
        if t > 0.0 {
            checked += 1;
            assert_close(
                r.homogeneous(t).0.abs(),
                level,
                1e-12 * level.max(1e-300),
                &what,
            );
            let before = r.homogeneous(t * (1.0 - 1e-7)).0.abs();
            assert!(before > level, "{what}: not above band just before T");
        }
        // Dense check of the whole tail after T.
        for j in 0..=20_000 {
            let s = t + (t_end - t) * j as f64 / 20_000.0;
            let h = r.homogeneous(s).0.abs();
            assert!(
                h <= level * (1.0 + 1e-12),
                "{what}: |h({s})| = {h} > {level}"
            );
        }
    }
    assert!(checked > 40);
}

#[test]
fn settling_closed_forms() {
    // Case B: |h| = 0.2 (1 + t) e^{-t} is monotone, S = 0.2, so T solves
    // (1 + T) e^{-T} = thr.
    let r = osc(1.0, 1.0, 2.0, 0.0, 0.0, 0.2, 0.0).response(TOL);
    let t = r.settling_time(0.02).unwrap();
    assert_close((1.0 + t) * (-t).exp(), 0.02, 1e-16, "case B settling");
    // Case A: monotone too, h(T) = 0.2 * thr.
    let r = osc(1.0, 1.0, 3.0, 0.0, 0.0, 0.2, 0.0).response(TOL);
    let t = r.settling_time(0.02).unwrap();
    assert_close(r.eval(t).0, 0.004, 1e-17, "case A settling");
    // Transient zero from the start: settled at once.
    let probe = osc(1.0, 2.0, 0.3, 0.5, 1.2, 0.0, 0.0).response(TOL);
    let (yp0, vp0) = probe.particular(0.0);
    let r = osc(1.0, 2.0, 0.3, 0.5, 1.2, yp0, vp0).response(TOL);
    assert_eq!(r.settling_time(0.02), Some(0.0));
    // Start inside the band: settled at once.
    let r = osc(1.0, 1.0, 0.5, 0.0, 0.0, 0.2, 0.0).response(TOL);
    assert_eq!(r.settling_time(1.5), Some(0.0));
    // Never settles.
    let r = osc(1.0, 1.0, 0.0, 0.3, 0.5, 0.2, 0.0).response(TOL);
    assert_eq!(r.settling_time(0.02), None);
    let r = osc(1.0, 1.0, 0.5, 0.0, 0.0, 0.2, 0.0).response(TOL);
    assert_eq!(r.settling_time(0.0), None);
    assert_eq!(r.settling_time(-1.0), None);
}

/// First time the normalised step response reaches `level`, by scan plus
/// bisection on an independent closed form.
fn first_reach(y: &dyn Fn(f64) -> f64, level: f64, t_end: f64, n: usize) -> f64 {
    let dt = t_end / n as f64;
    let i = (0..=n)
        .find(|&i| y(i as f64 * dt) >= level)
        .expect("level reached");
    let (mut lo, mut hi) = ((i as f64 - 1.0).max(0.0) * dt, i as f64 * dt);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if y(mid) >= level {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    hi
}

fn last_outside(y: &dyn Fn(f64) -> f64, thr: f64, t_end: f64, n: usize) -> f64 {
    let dt = t_end / n as f64;
    let out = |t: f64| (y(t) - 1.0).abs() > thr;
    let i = (0..=n)
        .rev()
        .find(|&i| out(i as f64 * dt))
        .expect("starts outside");
    let (mut lo, mut hi) = (i as f64 * dt, (i + 1) as f64 * dt);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if out(mid) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    hi
}

fn check_rise_settle(st: &Step, y: &dyn Fn(f64) -> f64, t_end: f64) {
    let n = 200_000;
    let rise = first_reach(y, 0.9, t_end, n) - first_reach(y, 0.1, t_end, n);
    assert_close(st.rise_time.unwrap(), rise, 1e-12 * rise, "rise time");
    let settle = last_outside(y, 0.02, t_end, n);
    assert_close(
        st.settling_time.unwrap(),
        settle,
        1e-12 * settle,
        "settling time",
    );
}

#[test]
fn step_underdamped() {
    for (zeta, f0) in [(0.2, 2.0), (0.05, -1.0), (0.7, 3.0), (1.0 - 1e-7, 1.0)] {
        let (m, k) = (1.0_f64, 4.0_f64);
        let c = 2.0 * zeta * (k * m).sqrt();
        let st = step_metrics(m, k, c, f0, TOL, DEFAULT_RISE_LIMITS, 0.02);
        let yf = (f0 / k).abs();
        let wn = 2.0;
        let wd = wn * (1.0 - zeta * zeta).sqrt();
        let os = (-zeta * PI / (1.0 - zeta * zeta).sqrt()).exp();
        assert_close(st.peak.unwrap(), yf * (1.0 + os), 1e-15, "peak");
        // The reference wd itself is only as accurate as 1 - zeta² allows.
        let cond = 1e-15 / (1.0 - zeta * zeta) + 1e-13;
        assert_close(st.peak_time.unwrap(), PI / wd, cond * PI / wd, "peak time");
        assert_close(st.overshoot.unwrap(), 100.0 * os, 1e-12, "overshoot");
        let a = zeta * wn;
        let y = move |t: f64| 1.0 - (-a * t).exp() * ((wd * t).cos() + a / wd * (wd * t).sin());
        check_rise_settle(&st, &y, 60.0 / a.max(0.5));
    }
}

#[test]
fn step_critical_and_overdamped_are_monotone() {
    let (m, k) = (2.0_f64, 8.0_f64);
    let wn = 2.0;
    for zeta in [1.0, 1.0 + 1e-12, 1.0 + 1e-7, 3.0, 40.0] {
        let c = 2.0 * zeta * (k * m).sqrt();
        let f0 = -1.5;
        let st = step_metrics(m, k, c, f0, TOL, DEFAULT_RISE_LIMITS, 0.02);
        let yf = 1.5 / k;
        assert_eq!(st.peak, Some(yf));
        assert_eq!(st.peak_time, None);
        assert_eq!(st.overshoot, Some(0.0));
        let y: Box<dyn Fn(f64) -> f64> = if zeta - 1.0 < 1e-9 {
            // Critical by tolerance: double root at -c/(2m).
            let a = zeta * wn;
            Box::new(move |t: f64| 1.0 - (1.0 + a * t) * (-a * t).exp())
        } else if zeta < 2.0 {
            // cosh/sinh form (well conditioned near critical for moderate t).
            let a = zeta * wn;
            let g = wn * (zeta * zeta - 1.0).sqrt();
            Box::new(move |t: f64| {
                1.0 - (-a * t).exp()
                    * ((g * t).cosh() + a * t * (g * t).sinh() / (g * t).max(1e-300))
            })
        } else {
            let a = zeta * wn;
            let g = wn * (zeta * zeta - 1.0).sqrt();
            let (r1, r2) = (wn * wn / (a + g), a + g);
            Box::new(move |t: f64| 1.0 - (r2 * (-r1 * t).exp() - r1 * (-r2 * t).exp()) / (r2 - r1))
        };
        let t_end = 60.0 * zeta / wn;
        check_rise_settle(&st, &*y, t_end);
    }
}

#[test]
fn step_undamped_and_degenerate() {
    let st = step_metrics(1.0, 9.0, 0.0, 0.9, TOL, DEFAULT_RISE_LIMITS, 0.02);
    assert_close(st.peak.unwrap(), 0.2, 1e-16, "undamped peak");
    assert_close(st.peak_time.unwrap(), PI / 3.0, 1e-15, "undamped peak time");
    assert_eq!(st.overshoot, Some(100.0));
    assert_eq!(st.settling_time, None);
    let rise = (0.1f64.acos() - 0.9f64.acos()) / 3.0;
    assert_close(st.rise_time.unwrap(), rise, 1e-14, "undamped rise");
    assert_eq!(
        step_metrics(1.0, 1.0, 0.5, 0.0, TOL, DEFAULT_RISE_LIMITS, 0.02),
        Step::default()
    );
    // Levels beyond the peak are never reached; inverted limits are invalid.
    let st = step_metrics(1.0, 1.0, 3.0, 1.0, TOL, (0.1, 1.0), 0.02);
    assert_eq!(st.rise_time, None);
    let st = step_metrics(1.0, 1.0, 0.5, 1.0, TOL, (0.9, 0.1), 0.02);
    assert_eq!(st.rise_time, None);
    let st = step_metrics(1.0, 1.0, 0.5, 1.0, TOL, (0.0, 1.0), 0.0);
    assert_eq!(st.settling_time, None);
    assert!(st.rise_time.unwrap() > 0.0);
}

#[test]
fn envelope_pruning_keeps_the_peak() {
    // Seeded random systems of every class, with the hard cases: ζ < 1e−6,
    // wf within 1e−9 of wn, free and forced. The search that drops whole
    // intervals under the envelope |Y| + sup|h| finds the same peak as the
    // one that subdivides them: the same value within 1e−12 and the same
    // time (the earliest of equal peaks, within TIE of the value).
    let mut rng = Rng(0x5EED_0017);
    let (mut same_time, mut cases) = (0, 0);
    for case in 0..3000 {
        let mut o = random_system(&mut rng, case % 4);
        match case % 10 {
            7 => {
                let zeta = 10f64.powf(rng.uniform(-9.0, -6.0));
                o.c = 2.0 * zeta * (o.k * o.m).sqrt();
            }
            8 => o.wf = (o.k / o.m).sqrt() * (1.0 + rng.uniform(-1e-9, 1e-9)),
            9 => o.f0 = 0.0,
            _ => {}
        }
        let r = o.response(DEFAULT_CRITICAL_TOL);
        let horizon = [5.0, 30.0, 200.0][case % 3];
        let (fast, fast_t) = r.peak_by(horizon, true, false);
        let (full, full_t) = r.peak_by(horizon, false, false);
        let what = format!("case {case}: {o:?}");
        assert!(
            (fast - full).abs() <= 1e-12 * full.abs(),
            "{what}: {fast} vs {full}"
        );
        // Ties within TIE may resolve to another extremum of equal value.
        if fast_t == full_t {
            same_time += 1;
        } else {
            assert!(
                (r.eval(fast_t).0.abs() - full).abs() <= 1e-12 * full.abs(),
                "{what}"
            );
        }
        cases += 1;
    }
    assert!(same_time * 100 >= cases * 99, "{same_time} of {cases}");
}

/// A damping ratio of one of eight kinds: undamped, below 1e-6, any
/// underdamped, just below 1, critical (within the tolerance), just above 1,
/// mildly and strongly overdamped.
fn random_zeta(rng: &mut Rng, kind: usize) -> f64 {
    match kind % 8 {
        0 => 0.0,
        1 => 10f64.powf(rng.uniform(-9.0, -6.0)),
        2 => rng.uniform(0.0, 1.0),
        3 => 1.0 - 10f64.powf(rng.uniform(-8.0, -2.0)),
        4 => 1.0 + rng.uniform(-1e-10, 1e-10),
        5 => 1.0 + 10f64.powf(rng.uniform(-8.0, -2.0)),
        6 => rng.uniform(1.0, 3.0),
        _ => 10f64.powf(rng.uniform(0.5, 3.0)),
    }
}

#[test]
fn fast_step_metrics_match_the_searches() {
    // Seeded systems of every class, with random rise limits and settling
    // bands: the closed-form brackets refined by Newton give what the
    // searches (Brent on a monotone bracket, the proven subdivision for the
    // settling exit) give, within 1e-12 relative.
    let mut rng = Rng(0x5EED_0019);
    for case in 0..40_000 {
        let (m, k) = (rng.uniform(0.2, 5.0), rng.uniform(0.2, 20.0));
        let zeta = random_zeta(&mut rng, case);
        let c = 2.0 * zeta * (k * m).sqrt();
        let f0 = rng.uniform(-2.0, 2.0);
        let (limits, thr) = step_levels(&mut rng, case % 3 == 0);
        let fast = step_metrics_by(m, k, c, f0, TOL, limits, thr, true);
        let slow = step_metrics_by(m, k, c, f0, TOL, limits, thr, false);
        let what = format!("case {case}: m={m} k={k} c={c} f0={f0} {limits:?} thr={thr}");
        assert_same_step(&fast, &slow, &what);
    }
}

/// Rise limits and a settling band: the defaults, or seeded ones (limits at
/// least 0.05 apart, bands from 1e-5 to 0.5).
fn step_levels(rng: &mut Rng, defaults: bool) -> ((f64, f64), f64) {
    if defaults {
        (DEFAULT_RISE_LIMITS, DEFAULT_SETTLING_THRESHOLD)
    } else {
        let lo = rng.uniform(0.0, 0.5);
        (
            (lo, rng.uniform(lo + 0.05, 1.1)),
            10f64.powf(rng.uniform(-5.0, -0.3)),
        )
    }
}

/// Rise and settling times within 1e-12 relative of the searches' (or both
/// `None`), and the same peak columns.
fn assert_same_step(got: &Step, want: &Step, what: &str) {
    for (a, b, name) in [
        (got.rise_time, want.rise_time, "rise time"),
        (got.settling_time, want.settling_time, "settling time"),
    ] {
        match (a, b) {
            (Some(a), Some(b)) => assert!(
                (a - b).abs() <= 1e-12 * b.abs(),
                "{what}: {name} {a:e} vs {b:e}"
            ),
            _ => assert_eq!(a, b, "{what}: {name}"),
        }
    }
    assert_eq!(
        (got.peak, got.peak_time, got.overshoot),
        (want.peak, want.peak_time, want.overshoot),
        "{what}"
    );
}

/// A seeded system of the damping kind `case` (see [`random_zeta`]), free or
/// forced, with wf within 1e-9 of wn in one case of ten.
fn settling_system(rng: &mut Rng, case: usize) -> Oscillator {
    let mut o = random_system(rng, 1);
    let zeta = random_zeta(rng, case);
    o.c = 2.0 * zeta * (o.k * o.m).sqrt();
    if case % 10 == 3 {
        o.wf = (o.k / o.m).sqrt() * (1.0 + rng.uniform(-1e-9, 1e-9));
    }
    o
}

#[test]
fn fast_settling_matches_the_search() {
    // The closed-form bracket of the last exit from the band (oscillatory
    // classes) against the proven subdivision, on seeded systems of every
    // class, free and forced, with wf within 1e-9 of wn in one case of ten.
    let mut rng = Rng(0x5EED_001A);
    let mut exits = 0;
    for case in 0..40_000 {
        let o = settling_system(&mut rng, case);
        let r = o.response(TOL);
        let level = 10f64.powf(rng.uniform(-6.0, 0.5));
        let (fast, slow) = (
            r.h.last_exceedance(level),
            r.h.last_exceedance_search(level),
        );
        assert!(
            (fast - slow).abs() <= 1e-12 * slow,
            "case {case}: {o:?} level {level}: {fast:e} vs {slow:e}"
        );
        exits += usize::from(slow > 0.0);
    }
    assert!(exits > 20_000, "{exits} exits");
}

#[test]
fn shifted_peak_search_matches_the_direct_one() {
    // The fast peak search (nodes evaluated by shifts of the basis and the
    // drive, zeros of y' refined by Halley) against the direct one (every
    // node from the closed form, Brent), on seeded systems of eight damping
    // kinds, free and forced, with wf within 1e-9 of wn in one case of ten
    // and horizons from 0.1 to 50 natural periods. The peak agrees within
    // 1e-12 relative; its time agrees within 1e-9 of the horizon, or else
    // both times attain the peak (a tie within TIE resolved to another
    // extremum of equal value). Where the closed form cancels, both agree
    // to its own rounding instead (see below).
    let mut rng = Rng(0x5EED_001B);
    let (mut same_time, mut interior) = (0, 0);
    let cases = 20_000;
    for case in 0..cases {
        let mut o = random_system(&mut rng, 1);
        let zeta = random_zeta(&mut rng, case);
        o.c = 2.0 * zeta * (o.k * o.m).sqrt();
        let wn = (o.k / o.m).sqrt();
        // Both at once (zeta < 1e-6 and wf within 1e-9 of wn) the steady
        // state and the transient cancel by 1e6 or more, the derivative
        // bounds are that loose, and both searches end on their node budget
        // (MAX_NODES) with sampled values: such drives are kept 1e-3 off wn.
        let off = if zeta < 1e-6 { 1e-3 } else { 1e-9 };
        match case % 10 {
            3 => o.wf = wn * (1.0 + off * rng.uniform(-1.0, 1.0)),
            7 => (o.f0, o.wf) = (0.0, 0.0),
            _ => {}
        }
        let r = o.response(TOL);
        let horizon = 10f64.powf(rng.uniform(-1.0, 1.7)) * 2.0 * PI / wn;
        let (fast, fast_t) = r.peak_by(horizon, true, true);
        let (slow, slow_t) = r.peak_by(horizon, true, false);
        let what = format!("case {case}: {o:?} horizon {horizon}");
        // Near resonance with little damping, y = yp + h cancels (|Y| of
        // 1e4 for a peak of 10, say), and y itself is only known to within
        // rounding of |Y| + sup |h|: there the two may differ by that much.
        let tol = 1e-12 * slow + 64.0 * f64::EPSILON * r.bounds(0.0, horizon)[0];
        assert!((fast - slow).abs() <= tol, "{what}: {fast:e} vs {slow:e}");
        if (fast_t - slow_t).abs() <= 1e-9 * horizon {
            same_time += 1;
        } else {
            let at = r.eval(fast_t).0.abs();
            assert!((at - slow).abs() <= tol, "{what}: t {fast_t} vs {slow_t}");
        }
        interior += usize::from(slow_t > 0.0 && slow_t < horizon);
    }
    assert!(same_time * 100 >= cases * 99, "{same_time} of {cases}");
    // Most peaks are interior extrema, found by the refinement.
    assert!(interior * 2 > cases, "{interior} of {cases}");
}

#[test]
fn shifted_values_stay_within_their_allowance() {
    // What the fast peak search's proofs rest on: along random paths down
    // the subdivision (40 levels, left or right at random), the values found
    // by shifting the phase differ from the closed form at the float
    // midpoint by no more than the allowance the exclusion tests add (plus
    // the closed form's own rounding, SLACK of the bounds). Systems of every
    // class, free and forced (undamped ones forced, wf within 1e-9 of wn in
    // one case of four), up to 50 natural periods.
    let mut rng = Rng(0x5EED_001C);
    let mut worst = 0.0f64;
    for case in 0..2000 {
        let mut o = random_system(&mut rng, 1);
        let zeta = random_zeta(&mut rng, case % 8);
        o.c = 2.0 * zeta * (o.k * o.m).sqrt();
        if zeta == 0.0 {
            let wn = (o.k / o.m).sqrt();
            o.f0 = rng.uniform(-2.0, 2.0);
            o.wf = if case % 32 == 0 {
                wn * (1.0 + rng.uniform(-1e-9, 1e-9))
            } else {
                rng.uniform(0.05, 3.0)
            };
        }
        let r = o.response(TOL);
        let horizon = 10f64.powf(rng.uniform(-1.0, 1.7)) * 2.0 * PI / r.wn;
        let what = format!("case {case} {o:?}");
        let ratio = walk_shifted(&r, horizon, 40, || rng.uniform(0.0, 1.0) < 0.5, &what);
        worst = worst.max(ratio);
    }
    // The allowance is not vacuous: the errors come within a factor 1000 of it.
    assert!(worst > 1e-3, "worst {worst}");
    // A path chosen against the allowance: 24 600 periods, where the float
    // midpoints drift from the dyadic points by more than 4 eps t1 (a fixed
    // 4 eps t1 was short here by a fifth at depth 29).
    let o = osc(
        1.0,
        1e4,
        0.0,
        0.0,
        0.0,
        -0.985_857_885_369_704_8,
        -16.758_350_114_010_05,
    );
    let r = o.response(TOL);
    let horizon = 1_546.540_064_706_558_5;
    let mut path = "01001011010100101010111101011".bytes();
    walk_shifted(
        &r,
        horizon,
        29,
        || path.next() == Some(b'1'),
        "the chosen path",
    );
}

/// Walks `levels` levels down the peak search's subdivision of
/// `[0, horizon]`, into the left half when `left()` says so, and asserts at
/// each midpoint that the shifted values are within their allowance of the
/// closed form (plus its own rounding, SLACK of the bounds); returns the
/// largest error as a fraction of that room.
fn walk_shifted(
    r: &Response,
    horizon: f64,
    levels: u32,
    mut left: impl FnMut() -> bool,
    what: &str,
) -> f64 {
    let (mut t0, mut t1, mut at) = (0.0, horizon, r.start());
    let mut worst = 0.0f64;
    for depth in 0..levels {
        let tm = 0.5 * (t0 + t1);
        let d0 = at.decay().map(|d| d * (1.0 + shift_error(depth)));
        let m = r.bounds_from(d0, t1);
        let shift = r.shift(horizon * 0.5f64.powi(depth as i32 + 1));
        let (values, err, at_m) = r.shifted_values(&at, shift.view(), depth, t1, m);
        let (exact, _, _) = r.eval4(tm);
        for (i, exact) in exact.into_iter().enumerate() {
            let room = err[i] + SLACK * m[i];
            let off = (values[i] - exact).abs();
            assert!(
                off <= room,
                "{what} depth {depth} t {tm}: y^({i}) {} vs {exact}, room {room:e}",
                values[i]
            );
            worst = worst.max(off / room);
        }
        if left() {
            t1 = tm;
        } else {
            (t0, at) = (tm, at_m);
        }
    }
    worst
}

#[test]
fn shared_shift_caches_give_each_search_its_own_result() {
    // Runs of a sweep share the caches: one BasisShifts per run, one
    // DriveShifts per wf index, kept across runs. Here they are shared as a
    // sweep would and also misused (modes, wf and horizon all changing
    // under the same caches), and every peak must equal, bit for bit, the
    // search with fresh caches.
    let mut rng = Rng(0x5EED_0C5C);
    let wfs = [0.3, 1.0, 2.7];
    let mut drives = [DriveShifts::new(); 3];
    let mut shared = BasisShifts::new();
    for run in 0..600 {
        let mut o = random_system(&mut rng, run % 4);
        o.f0 = 0.5;
        // Two horizons take turns, so that a cache keyed to the wrong one
        // would be read.
        let horizon = if run % 3 == 0 { 7.5 } else { 20.0 };
        let mut basis = BasisShifts::new();
        for (j, &wf) in wfs.iter().enumerate() {
            let r = Oscillator { wf, ..o }.response(TOL);
            let fresh = r.peak(horizon);
            let cached = [
                r.peak_with(horizon, &mut basis, &mut drives[j]),
                r.peak_with(horizon, &mut shared, &mut drives[(j + run) % 3]),
            ];
            for (p, t) in cached {
                assert_eq!(
                    p.to_bits(),
                    fresh.0.to_bits(),
                    "run {run} wf {wf}: {p} vs {fresh:?}"
                );
                assert_eq!(
                    t.to_bits(),
                    fresh.1.to_bits(),
                    "run {run} wf {wf}: {t} vs {fresh:?}"
                );
            }
        }
    }
}

#[test]
fn searches_read_the_shifts_and_end_values_of_their_own_depths_and_horizon() {
    // The search makes each depth's shifts in the sweep's caches (or its
    // own, for the undamped drive) and reads them back by reference, and
    // takes the values at the horizon from the caches too: for systems of
    // every damping kind, in runs sharing a basis cache and wf slots sharing
    // drive caches across runs and horizons, every depth read (in a random
    // order, repeats included) must equal, bit for bit, the shift made
    // afresh for that depth's half-width, and the end values the closed form
    // at the horizon.
    let mut rng = Rng(0x5EED_5A1F);
    let bits = |s: &OwnShift| format!("{s:?}");
    let wfs = [0.4, 1.3, 2.2];
    let mut drives = [DriveShifts::new(); 3];
    for run in 0..400 {
        let mut o = random_system(&mut rng, run % 4);
        o.f0 = if run % 5 == 0 { 0.0 } else { 0.7 };
        let horizon = [7.5, 20.0, 1e3][run % 3];
        let mut basis = BasisShifts::new();
        for (j, &wf) in wfs.iter().enumerate() {
            let r = Oscillator { wf, ..o }.response(TOL);
            let depths: Vec<u32> = (0..12)
                .map(|_| (rng.uniform(0.0, 60.0) as u32).min(59))
                .collect();
            let read = r.searched_shifts(horizon, &depths, &mut basis, &mut drives[j]);
            for (&d, got) in depths.iter().zip(&read) {
                let want = r.shift(half_width(horizon, d));
                assert_eq!(bits(got), bits(&want), "run {run} wf {wf} depth {d}");
            }
            let (y, v) = r.searched_end(horizon, &mut basis, &mut drives[j]);
            let (ye, ve) = r.eval(horizon);
            assert_eq!(
                (y.to_bits(), v.to_bits()),
                (ye.to_bits(), ve.to_bits()),
                "run {run} wf {wf}: end ({y}, {v}) vs ({ye}, {ve})"
            );
        }
    }
}

#[test]
fn responses_at_other_frequencies_equal_new_ones() {
    // A sweep builds one response a run and the others by `at_frequency`,
    // which keeps its classification and modes: each must be the response
    // built afresh, bit for bit (its Debug text prints every field, with
    // every float's shortest round-trip digits), at the critical tolerance's
    // edge and at undamped resonance too.
    let mut rng = Rng(0x5EED_F0F0);
    for case in 0..2000 {
        let mut o = random_system(&mut rng, case % 4);
        let wn = (o.k / o.m).sqrt();
        if case % 7 == 0 {
            // Just inside or outside the critical band.
            let zeta = 1.0 + TOL * [0.999, 1.001][case % 2];
            o.c = 2.0 * zeta * (o.k * o.m).sqrt();
        }
        let run = o.response(TOL);
        for wf in [0.0, rng.uniform(0.05, 3.0), wn, wn * (1.0 + 1e-9), o.wf] {
            let fresh = Oscillator { wf, ..o }.response(TOL);
            assert_eq!(
                format!("{:?}", run.at_frequency(wf)),
                format!("{fresh:?}"),
                "case {case} wf {wf}"
            );
        }
    }
}

#[test]
fn derivative_bounds_hold_on_their_intervals() {
    // What every exclusion test of the peak search rests on: the bounds M_n
    // of |y^(n)| (n = 0..4) over [t0, t1] hold at every sampled point, for
    // systems of every damping kind, free and forced, undamped ones near
    // resonance too, on intervals of every length.
    let mut rng = Rng(0x5EED_0B0D);
    let mut tightest = [f64::INFINITY; 5];
    for case in 0..3000 {
        let mut o = random_system(&mut rng, 1);
        let zeta = random_zeta(&mut rng, case % 8);
        o.c = 2.0 * zeta * (o.k * o.m).sqrt();
        let wn = (o.k / o.m).sqrt();
        if case % 5 == 0 {
            (o.f0, o.wf) = (
                rng.uniform(-2.0, 2.0),
                wn * (1.0 + rng.uniform(-1e-6, 1e-6)),
            );
        }
        let r = o.response(TOL);
        let period = 2.0 * PI / wn;
        let t0 = rng.uniform(0.0, 20.0) * period;
        let t1 = t0 + 10f64.powf(rng.uniform(-3.0, 1.0)) * period;
        let m = r.bounds(t0, t1);
        let mut seen = [0.0f64; 5];
        for i in 0..=64 {
            let t = t0 + (t1 - t0) * f64::from(i) / 64.0;
            let ([y, v, a, j], _, _) = r.eval4(t);
            let d4 = r.velocity_derivatives(t)[3];
            for (n, x) in [y, v, a, j, d4].into_iter().enumerate() {
                seen[n] = seen[n].max(x.abs());
                // The closed form's own rounding, SLACK of the bound.
                assert!(
                    x.abs() <= m[n] * (1.0 + SLACK),
                    "case {case} {o:?} [{t0}, {t1}] t {t}: |y^({n})| = {:e} > {:e}",
                    x.abs(),
                    m[n]
                );
            }
        }
        for n in 0..5 {
            if seen[n] > 0.0 {
                tightest[n] = tightest[n].min(m[n] / seen[n]);
            }
        }
    }
    // The bounds are not vacuous: somewhere each is attained within 1 %.
    assert!(tightest.iter().all(|&q| q < 1.01), "{tightest:?}");
}

#[test]
fn start_values_are_the_closed_form_at_zero() {
    // The search starts from `eval_at_zero` and `Modes::at_zero`, which
    // skip the sines and exponentials at t = 0: the same values, bit for bit.
    let mut rng = Rng(0x5EED_00E0);
    for i in 0..400 {
        let o = random_system(&mut rng, i % 4);
        let r = o.response(TOL);
        let (y, v) = r.eval(0.0);
        assert_eq!(r.eval_at_zero(), (y, v), "{o:?}");
        assert_eq!(r.h.modes.at_zero(), r.h.modes.basis_decay(0.0), "{o:?}");
    }
}

/// The first zero of `y^(n)` (`n` = 1 or 2) in `[lo, hi]`, by bisection from
/// a scan, if it changes sign there.
fn first_zero(r: &Response, n: usize, lo: f64, hi: f64) -> Option<f64> {
    let f = |t: f64| r.eval4(t).0[n];
    let steps = 4000;
    let mut a = lo;
    for j in 1..=steps {
        let b = lo + (hi - lo) * f64::from(j) / f64::from(steps);
        if (f(a) < 0.0) != (f(b) < 0.0) {
            let (mut a, mut b) = (a, b);
            for _ in 0..80 {
                let m = 0.5 * (a + b);
                if (f(m) < 0.0) == (f(a) < 0.0) {
                    a = m;
                } else {
                    b = m;
                }
            }
            return Some(a);
        }
        a = b;
    }
    None
}

#[test]
fn end_verdicts_hold_on_dense_samples() {
    // The end tests (`end_verdict`) decide an interval from y and y' at its
    // ends and a bound of |y''''| alone. What each verdict claims must hold
    // on the closed form sampled densely inside the interval, also when the
    // data are off by the errors the tests are told of. Two thirds of the
    // intervals start just before a zero of y' or of y'', with the data off
    // the way that hides it, where a missing allowance would show.
    let mut rng = Rng(0x5EED_00E1);
    let (mut drops, mut below, mut monotone) = (0, 0, 0);
    for i in 0..3000 {
        let o = random_system(&mut rng, i % 4);
        let r = o.response(TOL);
        let h = 10f64.powf(rng.uniform(-2.5, 0.5));
        let edge = i % 3;
        let t0 = match (edge > 0)
            .then(|| first_zero(&r, edge, 0.2, 12.0))
            .flatten()
        {
            Some(tz) => (tz - h * 10f64.powf(rng.uniform(-5.0, -1.0))).max(0.0),
            None => rng.uniform(0.0, 10.0),
        };
        let t1 = t0 + h;
        let [m0, m1, .., m4] = r.bounds(t0, t1);
        let samples: Vec<[f64; 4]> = (0..=400)
            .map(|j| r.eval4(t0 + h * f64::from(j) / 400.0).0)
            .collect();
        let top = samples.iter().fold(0.0_f64, |s, x| s.max(x[0].abs()));
        let size = if i % 5 == 0 {
            0.0
        } else {
            10f64.powf(rng.uniform(-9.0, -2.0))
        };
        let err = [size * m0, size * m1];
        let (y0, v0) = r.eval(t0);
        let (y1, v1) = r.eval(t1);
        let mut sign = || {
            if rng.uniform(0.0, 1.0) < 0.5 {
                1.0
            } else {
                -1.0
            }
        };
        let side = match edge {
            // y' just below its zero at t0: push v0 to v1's side.
            1 => [sign(), v1.signum(), sign(), sign()],
            // y'' likewise: move H''(t0) towards H''(t1)'s sign.
            2 => {
                let c1 = 6.0 * (y0 - y1) + h * (2.0 * v0 + 4.0 * v1);
                let s = c1.signum();
                [-s, -s, s, -s]
            }
            _ => [sign(), sign(), sign(), sign()],
        };
        let data = [
            y0 + side[0] * err[0],
            v0 + side[1] * err[1],
            y1 + side[2] * err[0],
            v1 + side[3] * err[1],
        ];
        // Peaks near the interval's own maximum, on both sides of it.
        let peak = top * (1.0 + 10f64.powf(rng.uniform(-9.0, -0.5)) * rng.uniform(-1.0, 1.0));
        let (verdict, _) = end_verdict(h, &Ends { data, err }, m4, peak, 0.0);
        let what = format!("{o:?} on [{t0}, {t1}] peak {peak:e} top {top:e}: {verdict:?}");
        let keeps_sign =
            |n: usize| samples.iter().all(|x| x[n] > 0.0) || samples.iter().all(|x| x[n] < 0.0);
        match verdict {
            Verdict::Drop => {
                drops += 1;
                if !keeps_sign(1) {
                    below += 1;
                    assert!(top <= peak * (1.0 + 1e-13), "{what}");
                }
            }
            Verdict::Monotone => {
                monotone += 1;
                assert!(keeps_sign(2), "{what}");
            }
            Verdict::Halve => {}
        }
    }
    // Each test decides a fair share of the intervals.
    assert!(
        drops > 600 && below > 15 && monotone > 40,
        "{drops} {below} {monotone}"
    );
}

#[test]
fn end_verdicts_allow_for_their_data_errors() {
    // Cubics whose y'' = alpha (t - tau) changes sign just inside [0, h],
    // with a zero of y' inside too (so that only the y'' test can decide),
    // and end data off by `err` in the way that makes y'' look one-signed.
    // Told of the errors, the tests never claim y'' keeps its sign; told of
    // none, they often do (so the allowance is what prevents it).
    let mut rng = Rng(0x5EED_00E2);
    let mut fooled = 0;
    for _ in 0..2000 {
        let h = 10f64.powf(rng.uniform(-2.0, 1.0));
        let alpha = 10f64.powf(rng.uniform(-2.0, 2.0))
            * if rng.uniform(0.0, 1.0) < 0.5 {
                1.0
            } else {
                -1.0
            };
        let tau = h * 10f64.powf(rng.uniform(-6.0, -2.0));
        let w = (h - tau) * rng.uniform(0.2, 0.8);
        let base = rng.uniform(-1.0, 1.0);
        let y = |t: f64| base - 0.5 * alpha * w * w * t + alpha * (t - tau).powi(3) / 6.0;
        let v = |t: f64| 0.5 * alpha * ((t - tau).powi(2) - w * w);
        let size = 10f64.powf(rng.uniform(-10.0, -4.0));
        let err = [
            size * (base.abs() + alpha.abs() * h.powi(3)),
            size * alpha.abs() * h * h,
        ];
        let s = alpha.signum();
        let data = [
            y(0.0) - s * err[0],
            v(0.0) - s * err[1],
            y(h) + s * err[0],
            v(h) - s * err[1],
        ];
        let what = format!("h {h} alpha {alpha} tau {tau} w {w} err {err:?}");
        let (told, _) = end_verdict(h, &Ends { data, err }, 0.0, 0.0, 0.0);
        assert_ne!(told, Verdict::Monotone, "{what}");
        assert_ne!(told, Verdict::Drop, "{what}");
        let (blind, _) = end_verdict(
            h,
            &Ends {
                data,
                err: [0.0; 2],
            },
            0.0,
            0.0,
            0.0,
        );
        fooled += usize::from(blind == Verdict::Monotone);
    }
    assert!(fooled > 200, "{fooled}");
}

#[test]
fn step_guide_estimates_are_close_to_the_roots() {
    // The guide's tabulated crossing times against the roots the searches
    // refine (Brent on the monotone bracket), for seeded systems of every
    // class within the table and random levels.
    let mut rng = Rng(0x5EED_0020);
    let mut worst: f64 = 0.0;
    let mut tried = 0;
    for case in 0..20_000 {
        let (m, k) = (rng.uniform(0.2, 5.0), rng.uniform(0.2, 20.0));
        let zeta = random_zeta(&mut rng, case);
        let c = 2.0 * zeta * (k * m).sqrt();
        let level = if case % 4 == 0 {
            0.9
        } else {
            rng.uniform(1e-3, 0.999)
        };
        let guide = StepGuide::new((0.0, level), 0.5);
        let at = guide::Position::new(damping_ratio(m, k, c), (k / m).sqrt());
        let Some(guess) = at.and_then(|at| guide.guess(level, &at)) else {
            assert!(zeta > 98.0, "zeta {zeta} is in the table");
            continue;
        };
        let root = step_metrics_by(m, k, c, 1.0, TOL, (0.0, level), 0.5, false)
            .rise_time
            .unwrap();
        worst = worst.max((guess - root).abs() / root);
        tried += 1;
    }
    assert!(tried > 18_000, "{tried} systems in the table");
    assert!(worst < 1e-5, "worst relative error {worst:e}");
}

#[test]
fn guided_step_metrics_match_the_searches() {
    // A sweep's step metrics refine their roots from the guide's tables:
    // for 60 seeded sets of rise limits and settling bands (the defaults
    // among them) and 400 systems of every class each, they agree with the
    // searches (Brent, the proven subdivision) within 1e-12 relative, and
    // the peak columns are the same.
    let mut rng = Rng(0x5EED_0021);
    for set in 0..60 {
        let (limits, thr) = step_levels(&mut rng, set == 0);
        let guide = StepGuide::new(limits, thr);
        for case in 0..400 {
            let (m, k) = (rng.uniform(0.2, 5.0), rng.uniform(0.2, 20.0));
            let zeta = random_zeta(&mut rng, case);
            let c = 2.0 * zeta * (k * m).sqrt();
            let f0 = rng.uniform(-2.0, 2.0);
            let guided = guide.metrics(m, k, c, f0, TOL);
            let slow = step_metrics_by(m, k, c, f0, TOL, limits, thr, false);
            let what = format!("set {set} case {case}: m={m} k={k} c={c} {limits:?} thr={thr}");
            assert_same_step(&guided, &slow, &what);
        }
    }
}

#[test]
fn exit_table_estimates_are_close_to_the_roots() {
    // The settling exit's tabulated sigma (from an extremum, where the unit
    // step's complement falls to rho) against Brent's root of the same
    // crossing, for seeded damping ratios below 1, bands and ratios.
    let mut rng = Rng(0x5EED_0022);
    let mut worst: f64 = 0.0;
    for case in 0..20_000 {
        let zeta = match case % 4 {
            0 => rng.uniform(0.0, 1.0),
            1 => 10f64.powf(rng.uniform(-9.0, -1.0)),
            2 => 1.0 - 10f64.powf(rng.uniform(-8.0, -1.0)),
            _ => rng.uniform(0.9, 1.0),
        };
        let level = if case % 3 == 0 {
            DEFAULT_SETTLING_THRESHOLD
        } else {
            10f64.powf(rng.uniform(-3.0, -0.3))
        };
        let ratio = 10f64.powf(rng.uniform(level.log10(), 0.0));
        let guide = StepGuide::new((0.0, 0.5), level);
        let sigma = guide
            .settling()
            .exit()
            .unwrap()
            .sigma(zeta, -ratio.ln())
            .unwrap();
        let c = 2.0 * zeta;
        let modes = Modes::new(1.0, 1.0, c, classify(1.0, 1.0, c, TOL));
        let step = metrics::StepResponse::new(modes, false);
        let root = step.level_time(1.0 - ratio, None).unwrap();
        worst = worst.max((sigma - root).abs() / root);
    }
    assert!(worst < 1e-3, "worst relative error {worst:e}");
}

#[test]
fn guided_settling_times_match_the_closed_form() {
    // A sweep's transient settling times refine the oscillatory exits from
    // its exit table (SettlingGuide): for 40 seeded bands (the default among
    // them) and 500 systems each of eight damping kinds, free and forced,
    // with wf within 1e-9 of wn in one case of ten, they agree with the
    // closed-form bracket refined from its own estimate (itself checked
    // against the proven subdivision in fast_settling_matches_the_search)
    // within 1e-12 relative, and are `None` for the same systems.
    let mut rng = Rng(0x5EED_0023);
    let mut exits = 0;
    for set in 0..40 {
        let band = if set == 0 {
            DEFAULT_SETTLING_THRESHOLD
        } else {
            10f64.powf(rng.uniform(-5.0, -0.3))
        };
        let guide = SettlingGuide::new(band);
        for case in 0..500 {
            let o = settling_system(&mut rng, case);
            let r = o.response(TOL);
            let (guided, closed) = (r.settling_time_guided(&guide), r.settling_time(band));
            let what = format!("band {band} case {case}: {o:?}");
            match (guided, closed) {
                (Some(g), Some(c)) => {
                    assert!((g - c).abs() <= 1e-12 * c, "{what}: {g:e} vs {c:e}");
                    exits += usize::from(c > 0.0 && damping_ratio(o.m, o.k, o.c) < 1.0);
                }
                _ => assert_eq!(guided, closed, "{what}"),
            }
        }
    }
    // Most are exits of decaying oscillations, the table's case.
    assert!(exits > 8_000, "{exits} oscillatory exits");
}

/// [`Pieces`] computed on two threads, each piece on whichever thread takes
/// it, the last ones first.
struct Shuffled;

impl Pieces for Shuffled {
    fn map(
        &self,
        n: usize,
        piece: &(dyn Fn(usize) -> Option<Vec<f64>> + Sync),
    ) -> Vec<Option<Vec<f64>>> {
        let next = std::sync::atomic::AtomicUsize::new(n);
        let done = std::sync::Mutex::new(vec![None; n]);
        std::thread::scope(|s| {
            for _ in 0..2 {
                s.spawn(|| {
                    let relaxed = std::sync::atomic::Ordering::Relaxed;
                    while let Ok(k) = next.fetch_update(relaxed, relaxed, |k| k.checked_sub(1)) {
                        let value = piece(k - 1);
                        done.lock().unwrap()[k - 1] = value;
                    }
                });
            }
        });
        done.into_inner().unwrap()
    }
}

#[test]
fn guides_built_in_pieces_equal_the_serial_ones() {
    // The engine builds the guides' tables piece by piece on its pool: in any
    // order and on any thread they are the serial tables, bit for bit, for
    // seeded levels (the defaults, a band of 1 or more without an exit
    // table, rise limits that coincide with the monotone exit).
    let mut rng = Rng(0x5EED_0024);
    let mut sets = vec![
        (DEFAULT_RISE_LIMITS, DEFAULT_SETTLING_THRESHOLD),
        ((0.1, 0.9), 1.5),
        ((0.1, 0.98), 0.02),
    ];
    sets.extend((0..5).map(|_| step_levels(&mut rng, false)));
    for (limits, band) in sets {
        let serial = StepGuide::new(limits, band);
        assert_eq!(
            StepGuide::new_with(limits, band, &Shuffled),
            serial,
            "{limits:?} {band}"
        );
        assert_eq!(serial.settling().exit().is_some(), band < 1.0, "{band}");
        let settling = SettlingGuide::new_with(band, &Shuffled);
        assert_eq!(&settling, serial.settling(), "{band}");
    }
}

/// Halley's iteration stops where the computed `f` is within its rounding
/// of zero: a root at the ulps of 0, whose `f` is noise, takes one
/// evaluation with the noise given, and dozens of halvings without it.
#[test]
fn halley_stops_where_the_sign_of_f_is_rounding() {
    let evals = std::cell::Cell::new(0u32);
    // f = 1e-18 - t/10 with 2e-17 of pseudo-random rounding: f(0) > 0 and
    // f(0.1) < 0, and within about 2e-16 of the root the sign of f is noise.
    let fd = |t: f64| {
        evals.set(evals.get() + 1);
        let bits = t.to_bits().wrapping_mul(0x9E37_79B9_7F4A_7C15) >> 11;
        let rounding = 2e-17 * (2.0 * bits as f64 / (1u64 << 53) as f64 - 1.0);
        let f = 1e-18 - 0.1 * t + rounding;
        [f, -0.1, 0.1, 0.1]
    };
    let noise = ROOT_NOISE * 0.1;
    let guess = 5e-17;
    let t = halley_bracketed(fd, 0.0, 0.1, false, guess, noise);
    assert!(
        evals.get() <= 2,
        "{} evaluations with the noise",
        evals.get()
    );
    assert!(t > 0.0 && t < 0.1 && fd(t)[0].abs() <= noise, "t = {t:e}");
    evals.set(0);
    halley_bracketed(fd, 0.0, 0.1, false, guess, 0.0);
    assert!(
        evals.get() > 20,
        "{} evaluations without the noise",
        evals.get()
    );
}

/// The first interval of a peak search of a forced system that starts at
/// rest brackets the rounding of `y'(0)` about 0 whenever `y'(0)` is not
/// exactly 0: Halley's iteration with the search's noise (`ROOT_NOISE M1`)
/// ends there within a few evaluations, at a point where `|y'|` is that
/// noise, and `|y|` equals `|y(0)|` to rounding.
#[test]
fn root_searches_at_a_start_at_rest_stop_at_the_rounding_of_v0() {
    let mut rng = Rng(0x5eed_0017);
    let mut bracketed = 0;
    for _ in 0..4000 {
        let (m, k) = (rng.uniform(0.5, 2.0), rng.uniform(0.5, 2.0));
        let zeta = rng.uniform(0.05, 3.0);
        let c = 2.0 * zeta * (m * k).sqrt();
        let o = osc(m, k, c, 0.1, rng.uniform(0.1, 3.0), 0.1, 0.0);
        let r = Response::new(&o, DEFAULT_CRITICAL_TOL);
        let (y0, v0) = r.eval_at_zero();
        let h = 0.5 / (k / m).sqrt().max(o.wf).max(r.h.modes.fastest_rate());
        let v1 = r.eval(h).1;
        if v0 == 0.0 || (v0 < 0.0) == (v1 < 0.0) {
            continue;
        }
        bracketed += 1;
        let noise = ROOT_NOISE * r.bounds(0.0, h)[1];
        assert!(v0.abs() <= noise, "{o:?}: y'(0) = {v0:e} is not rounding");
        let evals = std::cell::Cell::new(0u32);
        let fd = |t: f64| {
            evals.set(evals.get() + 1);
            r.velocity_derivatives(t)
        };
        let guess = -v0 * h / (v1 - v0);
        let t = halley_bracketed(fd, 0.0, h, v0 < 0.0, guess, noise);
        assert!(evals.get() <= 3, "{o:?}: {} evaluations", evals.get());
        let (y, v) = r.eval(t);
        assert!(v.abs() <= noise, "{o:?}: y'({t:e}) = {v:e}");
        assert!(
            (y.abs() - y0.abs()).abs() <= TIE * y0.abs(),
            "{o:?}: {y} against {y0}"
        );
    }
    assert!(
        bracketed > 100,
        "only {bracketed} starts bracket a rounded y'(0)"
    );
}

/// Near overflow the bound on |y'| is infinite, and a noise of ROOT_NOISE
/// times it would stop the root search at its first guess: the fast search
/// must still find the direct one's peak.
#[test]
fn an_infinite_velocity_bound_leaves_the_root_search_unstopped() {
    let o = osc(
        0.000581610342704305,
        0.0002914344376768672,
        1.0936010320150416e-7,
        2.1188923429582357e303,
        0.6888889859423699,
        5.2432897587890915e299,
        2.0036098874555033e293,
    );
    let r = Response::new(&o, TOL);
    let horizon = 10.0 / (o.k / o.m).sqrt();
    let (fast, t_fast) = r.peak_by(horizon, true, true);
    let (direct, t_direct) = r.peak_by(horizon, true, false);
    assert_close(fast, direct, 1e-12 * direct, "peak");
    assert_close(t_fast, t_direct, 1e-9 * t_direct, "peak time");
}

/// The peak search itself stops its root searches at the rounding of y':
/// the zeta >= 1 systems of the bench grid, forced from y0 = 0.1 at rest,
/// of which about 1 in 17 bracket a rounded y'(0), take at most 4
/// evaluations of y' a search; without the stop, one such root alone takes
/// about 50.
#[test]
fn peak_searches_of_starts_at_rest_take_few_root_evaluations() {
    let lin = |a: f64, b: f64, n: usize| -> Vec<f64> {
        (0..n)
            .map(|i| a + (b - a) * i as f64 / (n - 1) as f64)
            .collect()
    };
    let (mut searches, mut most) = (0, 0);
    for &m in &lin(0.5, 2.0, 10) {
        for &k in &lin(0.5, 2.0, 10) {
            for &c in &lin(0.0, 3.0, 10) {
                if c / (2.0 * (m * k).sqrt()) < 1.0 {
                    continue;
                }
                for &wf in &lin(0.1, 3.0, 10) {
                    let r = Response::new(&osc(m, k, c, 0.1, wf, 0.1, 0.0), TOL);
                    VELOCITY_EVALS.with(|n| n.set(0));
                    let _ = r.peak(30.0);
                    most = most.max(VELOCITY_EVALS.with(std::cell::Cell::get));
                    searches += 1;
                }
            }
        }
    }
    assert!(searches > 500, "only {searches} searches");
    assert!(most <= 24, "a search took {most} evaluations of y'");
}
