//! Tests of the chain against independent computations: the single-mass
//! closed forms, hand-written two-mass solutions, the uniform chain's
//! frequencies, a time integration of the ODE, dense scans, the roots of the
//! characteristic polynomial and faer's dense LU. Random inputs come from a
//! seeded splitmix64 stream, so any failure reproduces.

// Tests index masses and rows side by side.
#![allow(clippy::needless_range_loop)]

use std::f64::consts::{FRAC_PI_2, PI, TAU};

use faer::c64;
use faer::prelude::*;

use super::*;
use crate::physics::sdof::{DampingClass, System};

const TOL: f64 = 1e-9;

pub(super) use crate::physics::test_support::Rng;
use crate::physics::test_support::close;

/// A random damped chain: m, k log-uniform in [0.2, 5], ζ-like dampers
/// c = η sqrt(k m) with η log-uniform in [eta.0, eta.1].
fn random_chain(rng: &mut Rng, n: usize, base: bool, eta: (f64, f64)) -> Chain {
    let m: Vec<f64> = (0..n).map(|_| rng.log_uniform(0.2, 5.0)).collect();
    let k: Vec<f64> = (0..n).map(|_| rng.log_uniform(0.2, 5.0)).collect();
    let c: Vec<f64> = (0..n)
        .map(|i| rng.log_uniform(eta.0, eta.1) * (k[i] * m[i]).sqrt())
        .collect();
    let excitation = if base {
        Excitation::Base
    } else {
        Excitation::Force {
            mass: 1 + rng.below(n),
        }
    };
    Chain::new(&m, &k, &c, excitation, rng.uniform(0.1, 3.0))
}

/// The peaks of `chain`, with its modes.
fn peaks_of(chain: &Chain, ws: &mut ChainWorkspace) -> Peaks {
    let md = modes(chain, TOL, ws);
    peaks(chain, &md, ws)
}

/// One row of the response: (amplitude, phase, transmissibility) per mass.
fn row(chain: &Chain, w: f64) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let n = chain.dofs();
    let (mut a, mut p, mut t) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    chain.response(w, &mut a, &mut p, Some(&mut t));
    (a, p, t)
}

/// X = Z(w)⁻¹ F for the actual drive by faer's dense LU with full pivoting.
fn dense_solve(chain: &Chain, w: f64) -> Vec<c64> {
    let n = chain.dofs();
    let (m, k, c) = (chain.masses(), chain.springs(), chain.dampers());
    let mut z = Mat::<c64>::zeros(n, n);
    for i in 0..n {
        let (kn, cn) = if i + 1 < n {
            (k[i + 1], c[i + 1])
        } else {
            (0.0, 0.0)
        };
        z[(i, i)] = c64::new(k[i] + kn - w * w * m[i], w * (c[i] + cn));
        if i + 1 < n {
            z[(i, i + 1)] = c64::new(-k[i + 1], -w * c[i + 1]);
            z[(i + 1, i)] = z[(i, i + 1)];
        }
    }
    let mut f = Mat::<c64>::zeros(n, 1);
    let a = chain.drive();
    match chain.excitation() {
        Excitation::Force { mass } => f[(mass - 1, 0)] = c64::new(a, 0.0),
        Excitation::Base => f[(0, 0)] = c64::new(a * k[0], a * w * c[0]),
    }
    let x = z.full_piv_lu().solve(&f);
    (0..n).map(|i| x[(i, 0)]).collect()
}

/// The lag of x behind a drive of (real) amplitude a: −arg(x / a).
fn lag(x: c64, a: f64) -> f64 {
    let p = (-(x / a).arg()).rem_euclid(TAU);
    if p > PI { p - TAU } else { p }
}

/// The phase difference folded into [0, π].
fn angle_diff(a: f64, b: f64) -> f64 {
    let d = (a - b).rem_euclid(TAU);
    d.min(TAU - d)
}

// ---------------------------------------------------------------- one mass

#[test]
fn one_mass_reproduces_the_single_mass_model() {
    let mut rng = Rng(1);
    let mut ws = ChainWorkspace::new();
    let mut cases: Vec<(f64, f64, f64, f64)> = Vec::new();
    for _ in 0..400 {
        let m = rng.log_uniform(0.01, 100.0);
        let k = rng.log_uniform(0.01, 100.0);
        let cc = 2.0 * (k * m).sqrt();
        let c = match rng.below(6) {
            0 => 0.0,
            1 => cc * (1.0 + rng.uniform(-1e-12, 1e-12)),
            2 => cc * (1.0 + rng.uniform(-3e-9, 3e-9)),
            3 => cc * rng.log_uniform(1.0, 30.0),
            _ => cc * rng.log_uniform(1e-4, 1.0),
        };
        let f0 = match rng.below(8) {
            0 => 0.0,
            1 => -rng.uniform(0.1, 10.0),
            _ => rng.uniform(0.1, 10.0),
        };
        cases.push((m, k, c, f0));
    }
    // An exact undamped resonance: k = m w² in floating point.
    cases.push((2.0, 8.0, 0.0, 0.5));
    cases.push((2.0, 8.0, 0.0, 0.0));
    let mut seen = [0usize; 4];
    for (m, k, c, f0) in cases {
        let s = System::new(m, k, c, f0, TOL);
        seen[s.class as usize] += 1;
        let chain = Chain::new(&[m], &[k], &[c], Excitation::Force { mass: 1 }, f0);
        let md = modes(&chain, TOL, &mut ws);
        assert_eq!(md.wn(), [s.wn]);
        let mode = md.modes()[0];
        assert_eq!(mode.class, s.class, "m {m} k {k} c {c}");
        assert_eq!(mode.zeta, s.zeta);
        assert_eq!(mode.wd, s.wd);
        let pk = peaks_of(&chain, &mut ws).peaks()[0];
        assert_eq!(pk.amplitude, s.peak_amplitude);
        assert_eq!(pk.frequency, s.resonance_frequency);
        assert_eq!(pk.count, u32::from(s.resonance_frequency.is_some()));
        let mut ws_: Vec<f64> = (0..20).map(|_| s.wn * rng.uniform(0.0, 3.0)).collect();
        ws_.extend([0.0, s.wn, s.resonance_frequency.unwrap_or(0.5 * s.wn)]);
        if (m, k) == (2.0, 8.0) {
            ws_.push(2.0);
        }
        for w in ws_ {
            let r = s.response(w);
            let (a, p, _) = row(&chain, w);
            close(a[0], r.amplitude, 1e-12, "amplitude");
            close(p[0], r.phase, 1e-12, "phase");
        }
    }
    // Every class was exercised, critical damping within 1e-12 of 1 included.
    assert!(seen.iter().all(|&s| s > 10), "classes seen {seen:?}");
}

#[test]
fn one_mass_general_path_agrees_with_the_closed_forms() {
    // The eigensolver and companion-root paths that n ≥ 2 use, run on one mass.
    let mut rng = Rng(2);
    let mut ws = ChainWorkspace::new();
    for _ in 0..300 {
        let m = rng.log_uniform(0.01, 100.0);
        let k = rng.log_uniform(0.01, 100.0);
        let zeta = rng.uniform(0.01, 0.69);
        let c = 2.0 * zeta * (k * m).sqrt();
        let s = System::new(m, k, c, 1.5, TOL);
        let chain = Chain::new(&[m], &[k], &[c], Excitation::Force { mass: 1 }, 1.5);
        let md = modes::general(&chain, TOL, &mut ws);
        close(md.wn()[0], s.wn, 1e-13, "wn");
        let mode = md.modes()[0];
        close(mode.magnitude, s.wn, 1e-13, "|λ|");
        close(mode.zeta, s.zeta, 1e-12, "zeta");
        close(mode.wd.unwrap(), s.wd.unwrap(), 1e-12, "wd");
        assert_eq!(mode.class, s.class);
        let pk = peaks::general(&chain, &modes::general(&chain, TOL, &mut ws), &mut ws).peaks()[0];
        close(pk.amplitude, s.peak_amplitude, 1e-12, "peak");
        close(
            pk.frequency.unwrap(),
            s.resonance_frequency.unwrap(),
            1e-9,
            "resonance",
        );
        assert_eq!(pk.count, 1);
    }
    // Overdamped: both poles real, paired into one mode with wn and ζ.
    let chain = Chain::new(&[2.0], &[3.0], &[20.0], Excitation::Force { mass: 1 }, 1.0);
    let s = System::new(2.0, 3.0, 20.0, 1.0, TOL);
    let mode = modes::general(&chain, TOL, &mut ws).modes()[0];
    close(mode.magnitude, s.wn, 1e-13, "|λ| of the real pair");
    close(mode.zeta, s.zeta, 1e-13, "ζ of the real pair");
    assert_eq!((mode.class, mode.wd), (DampingClass::Overdamped, None));
    let pk = peaks::general(&chain, &modes::general(&chain, TOL, &mut ws), &mut ws).peaks()[0];
    assert_eq!((pk.frequency, pk.count), (None, 0));
    close(pk.amplitude, 1.0 / 3.0, 1e-15, "static peak");
}

#[test]
fn one_mass_ground_motion_peaks_at_the_transmissibility_maximum() {
    // T(r) = sqrt(1 + (2ζr)²) / sqrt((1 − r²)² + (2ζr)²) peaks at
    // r² = 2 / (1 + sqrt(1 + 8ζ²)) for every ζ > 0.
    let mut rng = Rng(3);
    let mut ws = ChainWorkspace::new();
    for _ in 0..200 {
        let m = rng.log_uniform(0.1, 10.0);
        let k = rng.log_uniform(0.1, 10.0);
        let zeta = rng.log_uniform(1e-3, 3.0);
        let c = 2.0 * zeta * (k * m).sqrt();
        let u0 = rng.uniform(0.1, 2.0);
        let chain = Chain::new(&[m], &[k], &[c], Excitation::Base, u0);
        let wn = (k / m).sqrt();
        let r2 = 2.0 / (1.0 + (1.0 + 8.0 * zeta * zeta).sqrt());
        let t = |r2: f64| {
            let q = 4.0 * zeta * zeta * r2;
            ((1.0 + q) / ((1.0 - r2) * (1.0 - r2) + q)).sqrt()
        };
        let pk = peaks_of(&chain, &mut ws).peaks()[0];
        close(pk.amplitude, u0 * t(r2), 1e-12, "peak transmissibility");
        close(pk.frequency.unwrap(), wn * r2.sqrt(), 1e-9, "where");
        assert_eq!(pk.count, 1);
        let w = wn * rng.uniform(0.0, 3.0);
        let (a, _, tr) = row(&chain, w);
        close(tr[0], t((w / wn) * (w / wn)), 1e-12, "transmissibility");
        close(a[0], u0 * tr[0], 1e-15, "amplitude = u0 · transmissibility");
    }
}

// --------------------------------------------------------------- two masses

#[test]
fn two_masses_match_the_hand_written_solution() {
    let mut rng = Rng(4);
    let mut ws = ChainWorkspace::new();
    for case in 0..300 {
        let (m1, m2) = (rng.log_uniform(0.1, 10.0), rng.log_uniform(0.01, 10.0));
        let (k1, k2) = (rng.log_uniform(0.1, 10.0), rng.log_uniform(0.01, 10.0));
        let (c1, c2) = if case % 5 == 0 {
            (0.0, 0.0)
        } else {
            (rng.uniform(0.0, 1.0), rng.uniform(0.0, 1.0))
        };
        let base = case % 3 == 0;
        let forced = 1 + case % 2;
        let a = rng.uniform(0.2, 2.0);
        let excitation = if base {
            Excitation::Base
        } else {
            Excitation::Force { mass: forced }
        };
        let chain = Chain::new(&[m1, m2], &[k1, k2], &[c1, c2], excitation, a);
        // m1 m2 w⁴ − (m1 k2 + m2 (k1 + k2)) w² + k1 k2 = 0, roots without cancellation.
        let (qa, qb, qc) = (m1 * m2, -(m1 * k2 + m2 * (k1 + k2)), k1 * k2);
        let q = -0.5 * (qb - (qb * qb - 4.0 * qa * qc).sqrt());
        let (s_lo, s_hi) = (qc / q, q / qa);
        let md = modes(&chain, TOL, &mut ws);
        close(md.wn()[0], s_lo.sqrt(), 1e-12, "wn_1");
        close(md.wn()[1], s_hi.sqrt(), 1e-12, "wn_2");
        for _ in 0..10 {
            let w = rng.uniform(0.0, 2.0) * s_hi.sqrt();
            // Z = [[z11, z12], [z12, z22]], X = adj(Z) F / det Z.
            let z11 = c64::new(k1 + k2 - m1 * w * w, (c1 + c2) * w);
            let z22 = c64::new(k2 - m2 * w * w, c2 * w);
            let z12 = c64::new(-k2, -c2 * w);
            let (f1, f2) = match excitation {
                Excitation::Base => (c64::new(k1, c1 * w), c64::new(0.0, 0.0)),
                Excitation::Force { mass: 1 } => (c64::new(1.0, 0.0), c64::new(0.0, 0.0)),
                Excitation::Force { .. } => (c64::new(0.0, 0.0), c64::new(1.0, 0.0)),
            };
            let det = z11 * z22 - z12 * z12;
            let x = [(z22 * f1 - z12 * f2) / det, (z11 * f2 - z12 * f1) / det];
            let cond = det.norm() / (z11.norm() * z22.norm() + z12.norm_sqr());
            let tol = 1e-13 / cond.min(1.0);
            let (amp, phase, tr) = row(&chain, w);
            for j in 0..2 {
                close(amp[j], a * x[j].norm(), tol, "amplitude");
                assert!(
                    angle_diff(phase[j], lag(x[j], 1.0)) <= tol,
                    "phase {case} {j}"
                );
                if base {
                    close(tr[j], x[j].norm(), tol, "transmissibility");
                }
            }
        }
    }
}

#[test]
fn a_sub_chain_resonance_needs_the_pivoting() {
    // Z_11 = k1 + k2 − m1 w² = 3 + 1 − 4 = 0 at w = 2: the unpivoted Thomas
    // algorithm divides by zero there, though the chain itself is far from
    // resonance. And at w² = k2/m2 mass 1 stands still (the absorber).
    for (m, k, c, w) in [
        ([1.0, 0.5], [3.0, 1.0], [0.0, 0.0], 2.0),
        ([1.0, 0.5], [3.0, 1.0], [0.01, 0.02], 2.0),
        ([1.0, 0.25], [1.0, 1.0], [0.0, 0.0], 2.0),
    ] {
        let chain = Chain::new(&m, &k, &c, Excitation::Force { mass: 1 }, 1.0);
        let x = dense_solve(&chain, w);
        let (amp, phase, _) = row(&chain, w);
        for j in 0..2 {
            assert!(amp[j].is_finite());
            assert!((amp[j] - x[j].norm()).abs() <= 1e-14 * x[0].norm().max(x[1].norm()));
            if x[j].norm() > 0.0 {
                assert!(angle_diff(phase[j], lag(x[j], 1.0)) <= 1e-13);
            }
        }
    }
    let absorber = Chain::new(
        &[1.0, 0.25],
        &[1.0, 1.0],
        &[0.0, 0.0],
        Excitation::Force { mass: 1 },
        1.0,
    );
    let (amp, _, _) = row(&absorber, 2.0);
    assert_eq!(amp[0], 0.0);
    assert_eq!(amp[1], 1.0);
}

// ------------------------------------------------------------ uniform chain

#[test]
fn uniform_fixed_free_chain_natural_frequencies() {
    let mut ws = ChainWorkspace::new();
    let mut rng = Rng(5);
    for n in 1..=MAX_DOFS {
        for damped in [false, true] {
            let (m, k) = (rng.log_uniform(0.1, 10.0), rng.log_uniform(0.1, 10.0));
            let c = if damped { 0.01 * (k * m).sqrt() } else { 0.0 };
            let chain = Chain::new(&vec![m; n], &vec![k; n], &vec![c; n], Excitation::Base, 1.0);
            let md = modes(&chain, TOL, &mut ws);
            for r in 1..=n {
                let exact = 2.0
                    * (k / m).sqrt()
                    * ((2 * r - 1) as f64 * PI / (2.0 * (2 * n + 1) as f64)).sin();
                close(md.wn()[r - 1], exact, 1e-12, &format!("n {n} wn_{r}"));
                if !damped {
                    assert_eq!(md.modes()[r - 1].class, DampingClass::Undamped);
                    assert_eq!(md.modes()[r - 1].zeta, 0.0);
                    assert_eq!(md.modes()[r - 1].wd, Some(md.wn()[r - 1]));
                }
            }
        }
    }
}

// ------------------------------------------------------ time integration

/// Integrates M x'' + C x' + K x = F(t) from rest by RK4 until the transient
/// has decayed (e^−30), then fits x_j ≈ a sin wt + b cos wt over whole periods:
/// (amplitude, lag) per mass.
fn integrate(chain: &Chain, w: f64, slowest_decay: f64, fastest: f64) -> Vec<(f64, f64)> {
    let n = chain.dofs();
    let (m, k, c) = (chain.masses(), chain.springs(), chain.dampers());
    let a0 = chain.drive();
    let period = TAU / w;
    let per_period = ((period / (0.02 / fastest)).ceil() as usize).max(400);
    let dt = period / per_period as f64;
    let settle = ((30.0 / slowest_decay) / period).ceil() as usize;
    let fit = 4;
    let accel = |t: f64, x: &[f64], v: &[f64], out: &mut [f64]| {
        for i in 0..n {
            let mut f = 0.0;
            // Spring and damper i, to mass i − 1 (or the ground).
            let (xb, vb) = if i > 0 {
                (x[i - 1], v[i - 1])
            } else {
                match chain.excitation() {
                    Excitation::Base => (a0 * (w * t).sin(), a0 * w * (w * t).cos()),
                    _ => (0.0, 0.0),
                }
            };
            f -= k[i] * (x[i] - xb) + c[i] * (v[i] - vb);
            if i + 1 < n {
                f += k[i + 1] * (x[i + 1] - x[i]) + c[i + 1] * (v[i + 1] - v[i]);
            }
            if chain.excitation() == (Excitation::Force { mass: i + 1 }) {
                f += a0 * (w * t).sin();
            }
            out[i] = f / m[i];
        }
    };
    let mut x = vec![0.0; n];
    let mut v = vec![0.0; n];
    let (mut sa, mut sb) = (vec![0.0; n], vec![0.0; n]);
    let total = (settle + fit) * per_period;
    let mut ka = vec![[0.0; 4]; n];
    let mut kv = vec![[0.0; 4]; n];
    let (mut xt, mut vt, mut acc) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    for step in 0..total {
        let t = step as f64 * dt;
        if step >= settle * per_period {
            for i in 0..n {
                sa[i] += x[i] * (w * t).sin();
                sb[i] += x[i] * (w * t).cos();
            }
        }
        for s in 0..4 {
            let h = [0.0, 0.5, 0.5, 1.0][s] * dt;
            for i in 0..n {
                xt[i] = x[i] + if s > 0 { h * kv[i][s - 1] } else { 0.0 };
                vt[i] = v[i] + if s > 0 { h * ka[i][s - 1] } else { 0.0 };
            }
            accel(t + h, &xt, &vt, &mut acc);
            for i in 0..n {
                kv[i][s] = vt[i];
                ka[i][s] = acc[i];
            }
        }
        for i in 0..n {
            x[i] += dt / 6.0 * (kv[i][0] + 2.0 * kv[i][1] + 2.0 * kv[i][2] + kv[i][3]);
            v[i] += dt / 6.0 * (ka[i][0] + 2.0 * ka[i][1] + 2.0 * ka[i][2] + ka[i][3]);
        }
    }
    let samples = (fit * per_period) as f64;
    (0..n)
        .map(|i| {
            let (a, b) = (2.0 * sa[i] / samples, 2.0 * sb[i] / samples);
            // a sin + b cos = A sin(wt − φ): a = A cos φ, b = −A sin φ.
            (a.hypot(b), (-b).atan2(a))
        })
        .collect()
}

#[test]
fn frf_matches_a_time_integration_of_the_ode() {
    let mut rng = Rng(6);
    let mut ws = ChainWorkspace::new();
    for case in 0..8 {
        let n = 2 + case % 3;
        let chain = random_chain(&mut rng, n, case % 2 == 1, (0.1, 0.6));
        let md = modes(&chain, TOL, &mut ws);
        // The slowest pole's decay rate: ζ|λ| for a pair, the slow real pole
        // |λ| (ζ − sqrt(ζ² − 1)) for a real pair.
        let decay = md
            .modes()
            .iter()
            .map(|q| q.magnitude * (q.zeta - (q.zeta * q.zeta - 1.0).max(0.0).sqrt()))
            .fold(f64::INFINITY, f64::min);
        let fastest =
            md.wn()[n - 1].max(md.modes()[n - 1].magnitude * 2.0 * md.modes()[n - 1].zeta);
        let w = md.wn()[rng.below(n)] * rng.uniform(0.7, 1.3);
        let fitted = integrate(&chain, w, decay, fastest);
        let (amp, phase, _) = row(&chain, w);
        for j in 0..n {
            close(
                amp[j],
                fitted[j].0,
                1e-6,
                &format!("case {case} amplitude {j}"),
            );
            assert!(
                angle_diff(phase[j], fitted[j].1) <= 1e-6,
                "case {case} phase {j}: {} vs {}",
                phase[j],
                fitted[j].1
            );
        }
    }
}

// ------------------------------------------------------------------ peaks

/// amplitude_j at every w, mass-major (mass j's at j·len + i).
fn amplitudes(chain: &Chain, w: &[f64]) -> Vec<f64> {
    let (n, points) = (chain.dofs(), w.len());
    let (mut amp, mut phase) = (vec![0.0; n * points], vec![0.0; n * points]);
    let mut out = ResponseRows {
        stride: points,
        amplitude: &mut amp,
        phase: &mut phase,
        transmissibility: None,
        unit: None,
    };
    chain.response_rows(w, &mut out);
    amp
}

/// For every mass: the largest |X_j| on a scan of `points` over [0, top],
/// each local maximum refined by golden section; and the number of local
/// maxima on w > 0 when they are well separated (None when two are not: a
/// dip between them of less than 1e−4 relative, a maximum at the end, or one
/// below `floor` times the peak).
fn scan(chain: &Chain, top: f64, points: usize, floor: f64) -> Vec<(f64, Option<u32>)> {
    let n = chain.dofs();
    let w: Vec<f64> = (0..points)
        .map(|i| top * i as f64 / (points - 1) as f64)
        .collect();
    let amp = amplitudes(chain, &w);
    (0..n)
        .map(|j| {
            let a = &amp[j * points..(j + 1) * points];
            let at = |x: f64| row(chain, x).0[j];
            let mut best = a[0];
            let mut maxima: Vec<f64> = Vec::new();
            let mut separated = true;
            let mut dip = f64::INFINITY;
            for i in 1..points - 1 {
                dip = dip.min(a[i]);
                if a[i] > a[i - 1] && a[i] >= a[i + 1] {
                    // Golden section on [w_{i−1}, w_{i+1}].
                    let (mut lo, mut hi) = (w[i - 1], w[i + 1]);
                    let g = 0.5 * (5f64.sqrt() - 1.0);
                    for _ in 0..80 {
                        let (x1, x2) = (hi - g * (hi - lo), lo + g * (hi - lo));
                        if at(x1) >= at(x2) {
                            hi = x2;
                        } else {
                            lo = x1;
                        }
                    }
                    let top = at(0.5 * (lo + hi)).max(a[i]);
                    best = best.max(top);
                    if let Some(&prev) = maxima.last() {
                        separated &= dip <= (1.0 - 1e-4) * prev.min(top);
                    }
                    maxima.push(top);
                    dip = f64::INFINITY;
                }
            }
            separated &= a[points - 1] < a[points - 2];
            // A maximum eleven orders of magnitude below the peak is no
            // resonance to count (and beyond what the starts resolve).
            separated &= floor == 0.0 || maxima.iter().all(|&m| m >= floor * best);
            (best, separated.then_some(maxima.len() as u32))
        })
        .collect()
}

/// Checks the peaks of `chain` against a scan up to `span` times its highest
/// frequency; returns (masses whose count was compared, masses whose maximum
/// is at w = 0).
fn check_against_scan(
    chain: &Chain,
    ws: &mut ChainWorkspace,
    points: usize,
    span: f64,
) -> (usize, usize) {
    let n = chain.dofs();
    let md = modes(chain, TOL, ws);
    let top = span * md.wn()[n - 1].max(md.modes()[n - 1].magnitude);
    let pk = peaks(chain, &md, ws);
    let (mut counted, mut at_zero) = (0, 0);
    for (j, (best, count)) in scan(chain, top, points, 1e-11).into_iter().enumerate() {
        let p = pk.peaks()[j];
        assert!(
            best <= p.amplitude * (1.0 + 1e-9),
            "{chain:?} mass {j}: scan {best} > {p:?}"
        );
        close(best, p.amplitude, 1e-9, "the scan reaches the peak");
        match p.frequency {
            Some(w) => {
                let x = dense_solve(chain, w)[j].norm();
                close(x, p.amplitude, 1e-12, "attained at its frequency");
            }
            None => {
                at_zero += 1;
                let x = dense_solve(chain, 0.0)[j].norm();
                close(x, p.amplitude, 1e-12, "static peak");
            }
        }
        if let Some(count) = count {
            assert_eq!(p.count, count, "{chain:?} mass {j}: {p:?}");
            counted += 1;
        }
    }
    (counted, at_zero)
}

#[test]
fn peaks_match_a_dense_scan() {
    let mut rng = Rng(7);
    let mut ws = ChainWorkspace::new();
    let mut systems = Vec::new();
    for case in 0..24 {
        let n = [2, 2, 3, 3, 4, 5, 6, 8][case % 8];
        systems.push(random_chain(&mut rng, n, case % 3 == 2, (3e-3, 1.0)));
    }
    // A tuned absorber (two close peaks), heavily damped chains (a peak at 0).
    let mu = 0.05f64;
    let f = 1.0 / (1.0 + mu);
    let zeta = (3.0 * mu / (8.0 * (1.0 + mu).powi(3))).sqrt();
    let (m2, k2) = (mu, mu * f * f);
    let c2 = 2.0 * zeta * (k2 * m2).sqrt();
    let force = Excitation::Force { mass: 1 };
    systems.push(Chain::new(&[1.0, m2], &[1.0, k2], &[0.0, c2], force, 1.0));
    systems.push(Chain::new(
        &[1.0, 0.05],
        &[1.0, 0.045],
        &[0.001, 0.0005],
        force,
        1.0,
    ));
    let (m, k, c) = ([1.0, 2.0, 0.5], [1.0, 2.0, 3.0], [4.0, 5.0, 3.0]);
    systems.push(Chain::new(&m, &k, &c, Excitation::Force { mass: 2 }, 1.0));
    systems.push(Chain::new(&m, &k, &c, Excitation::Base, 0.5));
    let (mut counted, mut at_zero) = (0, 0);
    for chain in &systems {
        let (c, z) = check_against_scan(chain, &mut ws, 200_001, 3.0);
        counted += c;
        at_zero += z;
    }
    assert!(
        at_zero > 0 && counted > 60,
        "at 0: {at_zero}, counted: {counted}"
    );
}

#[test]
fn peaks_of_lightly_damped_chains_match_a_dense_scan() {
    // ζ from 1e−4 to 1e−2 and up to 16 masses: resonances next to
    // antiresonances, close modes, shallow maxima between resonances; the
    // roots of the peak polynomial alone miss many of these.
    let mut rng = Rng(14);
    let mut ws = ChainWorkspace::new();
    let (mut counted, mut masses) = (0, 0);
    for case in 0..40 {
        let n = [2, 3, 4, 6, 8, 10, 12, 16][case % 8];
        let chain = random_chain(&mut rng, n, case % 3 == 2, (1e-4, 1e-2));
        counted += check_against_scan(&chain, &mut ws, 400_001, 1.5).0;
        masses += n;
    }
    // Most masses have only well-separated maxima (here 248 of 305).
    assert!(counted * 4 >= masses * 3, "counted {counted} of {masses}");
}

#[test]
fn a_shallow_maximum_beside_a_minimum_is_counted() {
    // A system of benches/compare/chain8.toml: mass 3 has a maximum at
    // w ≈ 1.6041 only 2.6e−5 (relative) above the minimum at w ≈ 1.6011 beside
    // it, seven maxima in all. The factored form isolates it; Newton from the
    // companion roots, the mode windows and the undamped seeds all miss it.
    let m = [1.0 + 0.5 / 9.0, 1.1, 1.15, 1.2, 1.25, 1.3, 1.35, 1.4];
    let k = [1.03, 1.0, 1.09, 1.12, 1.15, 1.18, 1.21, 1.24];
    let c3 = 0.01 + 0.04 * 16.0 / 19.0;
    let c = [0.014, 0.018, c3, 0.026, 0.03, 0.034, 0.038, 0.042];
    let chain = Chain::new(&m, &k, &c, Excitation::Force { mass: 8 }, 1.0);
    let mut ws = ChainWorkspace::new();
    let p = peaks_of(&chain, &mut ws).peaks()[2];
    // Every local maximum of a dense scan, however shallow.
    let points = 2_000_001;
    let w: Vec<f64> = (0..points)
        .map(|i| 3.0 * i as f64 / (points - 1) as f64)
        .collect();
    let amp = amplitudes(&chain, &w);
    let a = &amp[2 * points..3 * points];
    let maxima: Vec<f64> = (1..points - 1)
        .filter(|&i| a[i] > a[i - 1] && a[i] >= a[i + 1])
        .map(|i| w[i])
        .collect();
    assert_eq!(maxima.len(), 7, "{maxima:?}");
    assert!(
        maxima.iter().any(|&x| (x - 1.6041).abs() < 1e-3),
        "{maxima:?}"
    );
    assert_eq!(p.count, 7, "{p:?}");
}

#[test]
fn undamped_chains_have_infinite_peaks_at_every_mode() {
    let mut ws = ChainWorkspace::new();
    let mut rng = Rng(8);
    let mut finite_maxima = 0;
    for n in 2..=6 {
        let m: Vec<f64> = (0..n).map(|_| rng.log_uniform(0.5, 2.0)).collect();
        let k: Vec<f64> = (0..n).map(|_| rng.log_uniform(0.5, 2.0)).collect();
        for excitation in [Excitation::Force { mass: n }, Excitation::Base] {
            let chain = Chain::new(&m, &k, &vec![0.0; n], excitation, 2.0);
            let md = modes(&chain, TOL, &mut ws);
            for (j, p) in peaks_of(&chain, &mut ws).peaks().iter().enumerate() {
                assert_eq!(p.amplitude, f64::INFINITY);
                assert_eq!(p.frequency, Some(md.wn()[0]));
                // Driven at an end, every mode reaches every mass: the scan
                // sees each pole as a spike, and the finite maxima between
                // poles that a transfer response can have.
                let (_, count) = scan(&chain, 1.5 * md.wn()[n - 1], 20_001, 0.0)[j];
                assert_eq!(Some(p.count), count, "n {n} mass {j}");
                assert!(p.count >= n as u32);
                finite_maxima += p.count - n as u32;
            }
            let zero = Chain::new(&m, &k, &vec![0.0; n], excitation, 0.0);
            assert!(
                peaks_of(&zero, &mut ws)
                    .peaks()
                    .iter()
                    .all(|p| p.amplitude == 0.0)
            );
        }
    }
    assert!(finite_maxima > 0, "a finite maximum between poles was seen");
    // The uniform chain of 4 has a node of mode 2 at mass 3: forced there,
    // mass 3 does not feel mode 2.
    let chain = Chain::new(
        &[1.0; 4],
        &[1.0; 4],
        &[0.0; 4],
        Excitation::Force { mass: 3 },
        1.0,
    );
    let p = peaks_of(&chain, &mut ws).peaks()[2];
    assert_eq!(p.count, 3);
}

#[test]
fn at_an_undamped_resonance_the_phase_is_the_vanishing_damping_limit() {
    // K = [[30, −12], [−12, 12]], M = I: wn² = 6 and 36, mode 2 ∝ (2, −1).
    // At w = 6 exactly the last pivot is exactly zero.
    let (m, k) = ([1.0, 1.0], [18.0, 12.0]);
    for (mass, expect) in [(1, [FRAC_PI_2, -FRAC_PI_2]), (2, [-FRAC_PI_2, FRAC_PI_2])] {
        let chain = Chain::new(&m, &k, &[0.0, 0.0], Excitation::Force { mass }, 3.0);
        let (amp, phase, _) = row(&chain, 6.0);
        assert_eq!(amp, [f64::INFINITY; 2]);
        assert_eq!(phase, expect);
        // The same phases as the limit of light damping.
        let light = Chain::new(&m, &k, &[1e-9, 1e-9], Excitation::Force { mass }, 3.0);
        let (_, phase, _) = row(&light, 6.0);
        for j in 0..2 {
            assert!((phase[j] - expect[j]).abs() < 1e-6, "{phase:?}");
        }
        // Without a drive nothing moves, even there.
        let zero = Chain::new(&m, &k, &[0.0, 0.0], Excitation::Force { mass }, 0.0);
        assert_eq!(row(&zero, 6.0).0, [0.0; 2]);
        // Around it, the undamped phases are 0 or π.
        let (_, below, _) = row(&chain, 5.9);
        let (_, above, _) = row(&chain, 6.1);
        for j in 0..2 {
            assert!(below[j] == 0.0 || below[j] == PI);
            assert!(above[j] == 0.0 || above[j] == PI);
            assert_ne!(below[j], above[j], "the resonant mode flips sign across");
        }
    }
    // The ground motion at the first mode (w² = 6 with K scaled by 6: w = 6 is mode 2
    // of k = (18, 12); mode 1 of k = (3, 2) is w² = 1).
    let chain = Chain::new(&m, &[3.0, 2.0], &[0.0, 0.0], Excitation::Base, 1.0);
    let (amp, phase, tr) = row(&chain, 1.0);
    assert_eq!(amp, [f64::INFINITY; 2]);
    assert_eq!(tr, [f64::INFINITY; 2]);
    assert_eq!(
        phase, [FRAC_PI_2; 2],
        "mode 1 moves both masses with the ground"
    );
}

// ------------------------------------------------------------ damping ratios

/// det(λ²M + λC + K) and its derivative by the continuant recurrence.
fn characteristic(chain: &Chain, z: c64) -> (c64, c64) {
    let n = chain.dofs();
    let (m, k, c) = (chain.masses(), chain.springs(), chain.dampers());
    let one = c64::new(1.0, 0.0);
    let zero = c64::new(0.0, 0.0);
    let (mut t2, mut d2) = (zero, zero); // θ_{i−2}, θ'_{i−2}
    let (mut t1, mut d1) = (one, zero); // θ_{i−1}
    for i in 0..n {
        let (kn, cn) = if i + 1 < n {
            (k[i + 1], c[i + 1])
        } else {
            (0.0, 0.0)
        };
        let di = z * z * m[i] + z * (c[i] + cn) + (k[i] + kn);
        let ddi = z * (2.0 * m[i]) + (c[i] + cn);
        let (ei, dei) = if i > 0 {
            (z * c[i] + k[i], c64::new(c[i], 0.0))
        } else {
            (zero, zero)
        };
        let t = di * t1 - ei * ei * t2;
        let d = ddi * t1 + di * d1 - ei * dei * t2 * 2.0 - ei * ei * d2;
        (t2, d2, t1, d1) = (t1, d1, t, d);
    }
    (t1, d1)
}

/// The 2n poles by the Aberth–Ehrlich iteration on the characteristic polynomial.
fn poles_by_aberth(chain: &Chain) -> Vec<c64> {
    let n = chain.dofs();
    let (m, k) = (chain.masses(), chain.springs());
    let radius = (k.iter().zip(m).map(|(k, m)| (k / m).ln()).sum::<f64>() / (2 * n) as f64).exp();
    let mut z: Vec<c64> = (0..2 * n)
        .map(|i| {
            c64::from_polar(
                radius * (1.0 + 0.1 * i as f64 / n as f64),
                0.4 + TAU * i as f64 / (2 * n) as f64,
            )
        })
        .collect();
    for _ in 0..2000 {
        let mut moved = 0.0f64;
        for i in 0..2 * n {
            let (p, dp) = characteristic(chain, z[i]);
            let ratio = p / dp;
            let sum: c64 = (0..2 * n)
                .filter(|&l| l != i)
                .map(|l| (z[i] - z[l]).inv())
                .sum();
            let step = ratio / (c64::new(1.0, 0.0) - ratio * sum);
            z[i] -= step;
            moved = moved.max(step.norm() / z[i].norm());
        }
        if moved < 1e-16 {
            break;
        }
    }
    z
}

#[test]
fn damping_ratios_match_the_roots_of_the_characteristic_polynomial() {
    let mut rng = Rng(9);
    let mut ws = ChainWorkspace::new();
    let mut real_pairs = 0;
    for case in 0..120 {
        let n = 2 + case % 7;
        // Some light, some heavy damping: heavy gives real poles.
        let eta = if case % 4 == 3 {
            (0.5, 20.0)
        } else {
            (1e-3, 0.5)
        };
        let chain = random_chain(&mut rng, n, false, eta);
        let md = modes(&chain, TOL, &mut ws);
        // The modes formed independently: a complex pair is one mode, real
        // poles sorted and paired with their neighbour.
        let poles = poles_by_aberth(&chain);
        let scale = poles.iter().map(|p| p.norm()).fold(0.0, f64::max);
        let mut expect: Vec<(f64, f64, Option<f64>)> = poles
            .iter()
            .filter(|p| p.im > 1e-9 * scale)
            .map(|p| (p.norm(), -p.re / p.norm(), Some(p.im)))
            .collect();
        let mut reals: Vec<f64> = poles
            .iter()
            .filter(|p| p.im.abs() <= 1e-9 * scale)
            .map(|p| p.re)
            .collect();
        reals.sort_by(f64::total_cmp);
        assert_eq!(reals.len() % 2, 0);
        for pair in reals.chunks(2) {
            let w = (pair[0] * pair[1]).sqrt();
            expect.push((w, -(pair[0] + pair[1]) / (2.0 * w), None));
            real_pairs += 1;
        }
        expect.sort_by(|a, b| a.0.total_cmp(&b.0));
        assert_eq!(expect.len(), n, "case {case}");
        for (r, (mode, want)) in md.modes().iter().zip(&expect).enumerate() {
            let what = format!("case {case} n {n} mode {r}: {mode:?} vs {want:?}");
            close(mode.magnitude, want.0, 1e-10, &what);
            assert!(
                (mode.zeta - want.1).abs() <= 1e-10 * want.1.max(1e-3),
                "{what}"
            );
            match (mode.wd, want.2) {
                (Some(a), Some(b)) => assert!((a - b).abs() <= 1e-10 * want.0, "{what}"),
                (None, None) => {}
                _ => panic!("{what}"),
            }
            let class = if want.1 > 1.0 {
                DampingClass::Overdamped
            } else {
                DampingClass::Underdamped
            };
            assert_eq!(mode.class, class, "{what}");
        }
    }
    assert!(real_pairs > 20, "real pairs {real_pairs}");
}

// --------------------------------------------------- against a dense solve

#[test]
fn response_matches_a_dense_solve() {
    let mut rng = Rng(10);
    let mut ws = ChainWorkspace::new();
    for n in 1..=MAX_DOFS {
        for case in 0..12 {
            let chain = random_chain(&mut rng, n, case % 3 == 0, (1e-2, 1.0));
            let md = modes(&chain, TOL, &mut ws);
            let ws_: Vec<f64> = (0..64)
                .map(|_| rng.uniform(0.0, 1.5) * md.wn()[n - 1])
                .collect();
            let mut amp = vec![0.0; n * 64];
            let mut phase = vec![0.0; n * 64];
            let mut tr = vec![0.0; n * 64];
            chain.response_rows(
                &ws_,
                &mut ResponseRows {
                    stride: 64,
                    amplitude: &mut amp,
                    phase: &mut phase,
                    transmissibility: Some(&mut tr),
                    unit: None,
                },
            );
            for (r, &w) in ws_.iter().enumerate() {
                let x = dense_solve(&chain, w);
                let largest = x.iter().map(|z| z.norm()).fold(0.0, f64::max);
                for j in 0..n {
                    let at = j * 64 + r;
                    // Both solves are backward stable: compare against the
                    // largest component (a node can be tiny and relatively noisy).
                    let err = (amp[at] - x[j].norm()).abs() / largest;
                    assert!(err <= 1e-11, "n {n} case {case} w {w} mass {j}: {err:e}");
                    if x[j].norm() > 1e-6 * largest {
                        let d = angle_diff(phase[at], lag(x[j], chain.drive()));
                        assert!(d <= 1e-9, "n {n} phase {j}: {d:e}");
                    }
                    assert!(phase[at] > -PI && phase[at] <= PI);
                    if chain.excitation() == Excitation::Base {
                        close(tr[at] * chain.drive(), amp[at], 1e-15, "transmissibility");
                    }
                }
                // One row alone gives the same bits as the batch.
                let (a1, p1, _) = row(&chain, w);
                for j in 0..n {
                    assert_eq!(a1[j].to_bits(), amp[j * 64 + r].to_bits());
                    assert_eq!(p1[j].to_bits(), phase[j * 64 + r].to_bits());
                }
            }
        }
    }
}

// ------------------------------------------------------------- allocations

/// Counts the allocations made by the current thread (other tests run on
/// other threads and do not disturb it).
mod counting {
    use std::alloc::{GlobalAlloc, Layout, System};
    use std::cell::Cell;

    thread_local! {
        static COUNT: Cell<u64> = const { Cell::new(0) };
    }

    struct Counting;

    // SAFETY: every call is forwarded unchanged to the system allocator; the
    // counter is a const-initialised thread local without a destructor, so
    // touching it never allocates.
    unsafe impl GlobalAlloc for Counting {
        unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
            COUNT.with(|c| c.set(c.get() + 1));
            // SAFETY: the caller's contract is passed on as is.
            unsafe { System.alloc(layout) }
        }
        unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
            COUNT.with(|c| c.set(c.get() + 1));
            // SAFETY: as above.
            unsafe { System.alloc_zeroed(layout) }
        }
        unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
            COUNT.with(|c| c.set(c.get() + 1));
            // SAFETY: as above.
            unsafe { System.realloc(ptr, layout, new_size) }
        }
        unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
            // SAFETY: as above.
            unsafe { System.dealloc(ptr, layout) }
        }
    }

    #[global_allocator]
    static ALLOCATOR: Counting = Counting;

    /// Allocations made by this thread so far.
    pub fn allocations() -> u64 {
        COUNT.with(Cell::get)
    }
}

#[test]
fn the_per_system_work_allocates_nothing() {
    let mut rng = Rng(11);
    let mut chains = Vec::new();
    for n in 1..=MAX_DOFS {
        for case in 0..4 {
            let mut chain = random_chain(&mut rng, n, case % 2 == 0, (1e-3, 3.0));
            if case == 3 {
                chain.c = [0.0; MAX_DOFS];
            }
            chains.push(chain);
        }
    }
    let w: Vec<f64> = (0..1000).map(|i| 0.003 * i as f64).collect();
    let mut amp = vec![0.0; MAX_DOFS * w.len()];
    let mut phase = vec![0.0; MAX_DOFS * w.len()];
    let mut tr = vec![0.0; MAX_DOFS * w.len()];
    let mut ws = ChainWorkspace::new();
    let mut rows = |solve: &dyn Fn(&mut ResponseRows<'_>)| {
        solve(&mut ResponseRows {
            stride: w.len(),
            amplitude: &mut amp,
            phase: &mut phase,
            transmissibility: Some(&mut tr),
            unit: None,
        })
    };
    let mut work = |ws: &mut ChainWorkspace, chain: &Chain| {
        let md = modes(chain, TOL, ws);
        let pk = peaks(chain, &md, ws);
        rows(&|out| chain.response_rows(&w, out));
        // The same masses and springs with classical damping.
        let damping = if chain.dofs().is_multiple_of(2) {
            ModalDamping::Modal { zeta: 0.02 }
        } else {
            ModalDamping::Rayleigh {
                alpha: 0.05,
                beta: 0.01,
            }
        };
        let (m, k) = (chain.masses(), chain.springs());
        let classical = Classical::new(m, k, damping, chain.excitation(), chain.drive(), ws);
        let cpk = classical.peaks(ws);
        rows(&|out| classical.response_rows(&w, out));
        let cmd = classical.modes(TOL);
        (
            md.wn()[0] + cmd.wn()[0],
            pk.peaks()[0].amplitude + cpk.peaks()[0].amplitude,
        )
    };
    // Warm up: what is set up once per process (the cache sizes that faer's
    // matrix products ask gemm for, from its multishift QR on, dimension ≥ 15).
    for chain in &chains[chains.len() - 4..] {
        work(&mut ws, chain);
    }
    let before = counting::allocations();
    let mut sum = 0.0;
    for chain in &chains {
        let (a, b) = work(&mut ws, chain);
        sum += a + b.min(1e300);
    }
    let made = counting::allocations() - before;
    assert!(sum > 0.0);
    assert_eq!(made, 0, "{made} allocations in {} systems", chains.len());
    // The counter counts: a Vec allocates.
    let v = std::hint::black_box(vec![1u8; 16]);
    assert_eq!(counting::allocations() - before, 1 + made);
    drop(v);
}

// --------------------------------------------------------------- root finder

/// p(z) and Σ |p_k| |z|^k (the scale of its rounding) by Horner.
fn horner(p: &[f64], z: c64) -> (c64, f64) {
    let mut v = c64::new(0.0, 0.0);
    let mut scale = 0.0;
    for &c in p.iter().rev() {
        v = v * z + c;
        scale = scale * z.norm() + c.abs();
    }
    (v, scale)
}

/// d roots 10 % apart at least, real ones and complex pairs, magnitudes in
/// [0.1, 10].
fn separated_roots(rng: &mut Rng, d: usize) -> Vec<c64> {
    let mut roots: Vec<c64> = Vec::new();
    while roots.len() < d {
        let r = rng.log_uniform(0.1, 10.0);
        let new: Vec<c64> = if roots.len() + 2 <= d && rng.below(2) == 0 {
            let a = rng.uniform(0.05, PI - 0.05);
            vec![c64::from_polar(r, a), c64::from_polar(r, -a)]
        } else {
            vec![c64::new(if rng.below(2) == 0 { r } else { -r }, 0.0)]
        };
        if new.iter().all(|z| {
            roots
                .iter()
                .all(|q| (z - q).norm() > 0.1 * z.norm().max(q.norm()))
        }) {
            roots.extend(new);
        }
    }
    roots
}

#[test]
fn companion_roots_of_known_polynomials() {
    let mut rng = Rng(12);
    let mut ws = ChainWorkspace::new();
    for case in 0..300 {
        let d = 1 + case % 24;
        let roots = separated_roots(&mut rng, d);
        let p = from_roots(rng.uniform(0.5, 2.0), &roots);
        ws.poly.p[..=d].copy_from_slice(&p);
        ws.poly.p_deg = d;
        for by_faer in [false, true] {
            let found = if by_faer {
                poly::roots_by_faer(&mut ws)
            } else {
                poly::roots(&mut ws)
            };
            assert_eq!(found, Some(d));
            for z in &roots {
                let best = (0..d)
                    .map(|r| (c64::new(ws.poly.roots_re[r], ws.poly.roots_im[r]) - z).norm())
                    .fold(f64::INFINITY, f64::min);
                assert!(
                    best <= 1e-8 * z.norm(),
                    "case {case} d {d} faer {by_faer}: {z} off by {best:e}"
                );
            }
            // Real roots come out exactly real, as the peak search expects.
            let real = roots.iter().filter(|z| z.im == 0.0).count();
            let exact = (0..d).filter(|&r| ws.poly.roots_im[r] == 0.0).count();
            assert_eq!(real, exact, "case {case}");
        }
    }
}

#[test]
fn companion_roots_of_peak_polynomials_are_backward_stable() {
    // The peak polynomials of random chains, up to degree 4·16 − 2: every root
    // the QR iteration gives (and faer's, alike) is a root of a polynomial
    // within a few ulp of P_j. (The roots themselves can be far less
    // accurate: close ones are ill-conditioned in the monomial basis, which is
    // why the peaks polish them on the solve and add starts near the modes.)
    let mut rng = Rng(13);
    let mut ws = ChainWorkspace::new();
    for n in 1..=MAX_DOFS {
        for case in 0..3 {
            let chain = random_chain(&mut rng, n, case == 0, (1e-3, 2.0));
            for without_dampers in [false, true] {
                ws.poly.build(&chain, without_dampers);
                for j in 0..n {
                    ws.poly.peak_polynomial(&chain, j, 0);
                    let d = ws.poly.p_deg;
                    let p = ws.poly.p[..=d].to_vec();
                    for by_faer in [false, true] {
                        let found = if by_faer {
                            poly::roots_by_faer(&mut ws)
                        } else {
                            poly::roots(&mut ws)
                        };
                        assert_eq!(found, Some(d));
                        for r in 0..d {
                            let z = c64::new(ws.poly.roots_re[r], ws.poly.roots_im[r]);
                            // t is in units of ω²: the frequencies of the
                            // chain are near 1, roots far off are no peaks.
                            if !(1e-3..=1e3).contains(&z.norm()) {
                                continue;
                            }
                            let (v, scale) = horner(&p, z);
                            let what = format!("n {n} mass {j} faer {by_faer}: {z}");
                            assert!(v.norm() <= 1e-12 * d as f64 * scale, "{what}");
                        }
                    }
                }
            }
        }
    }
}

/// Whether the roots of mass j's peak polynomial (weight q) prove, by
/// themselves, how many stationary points it has (the proven search then
/// skips the mode windows and the undamped seeds for that mass).
fn proven_count(chain: &Chain, ws: &mut ChainWorkspace, j: usize, q: u32) -> Option<usize> {
    ws.poly.build(chain, false);
    ws.poly.peak_polynomial(chain, j, q);
    poly::roots(ws)?;
    poly::certified_positive_roots(&ws.poly, chain.dofs())
}

#[test]
fn the_proven_search_finds_what_every_source_of_starts_finds() {
    // Seeded random chains of 1 to 8 masses, damping from ζ ~ 1e−7 to
    // overdamped, both excitations, the amplitude and the acceleration
    // (q = 2): the search that skips the mode windows and the undamped seeds
    // where the factored form isolates every maximum, or the roots prove
    // every stationary point found, gives the same peaks as the search with
    // all three sources.
    let mut rng = Rng(21);
    let mut ws = ChainWorkspace::new();
    let (mut proven, mut open, mut total) = (0, 0, 0);
    let (mut isolated, mut longer) = (0, 0);
    for case in 0..360 {
        let n = [1, 2, 2, 3, 3, 4, 5, 8][case % 8];
        let eta = [(1e-7, 1e-5), (1e-4, 1e-2), (1e-2, 0.3), (0.3, 3.0)][(case / 8) % 4];
        let chain = random_chain(&mut rng, n, case % 3 == 2, eta);
        let md = modes::general(&chain, TOL, &mut ws);
        for q in [0, 2] {
            let fast = peaks::general_by(&chain, &md, &mut ws, q, peaks::Method::Proven);
            let full = peaks::general_by(&chain, &md, &mut ws, q, peaks::Method::Full);
            for j in 0..n {
                let (a, b) = (fast.peaks()[j], full.peaks()[j]);
                let what = format!("case {case} n {n} q {q} mass {j}: {a:?} vs {b:?}");
                assert_eq!(a.count, b.count, "{what}");
                close(a.amplitude, b.amplitude, 1e-12, &what);
                match (a.frequency, b.frequency) {
                    (None, None) => {}
                    (Some(x), Some(y)) => close(x, y, 1e-7, &what),
                    _ => panic!("{what}"),
                }
                total += 1;
                if n >= 3 {
                    longer += 1;
                    if let Some(count) = peaks::isolated_count(&chain, &md, &mut ws, j, q) {
                        assert_eq!(count as u32, a.count, "{what}");
                        isolated += 1;
                    }
                }
                match proven_count(&chain, &mut ws, j, q) {
                    Some(_) => proven += 1,
                    None => open += 1,
                }
            }
        }
    }
    // Both ways are exercised: most masses are proven, the lightly damped
    // clusters and the long chains often are not.
    assert!(
        proven * 2 > total && open * 10 > total,
        "proven {proven}, open {open} of {total}"
    );
    // From three masses on, the factored form settles most masses first.
    assert!(isolated * 2 > longer, "isolated {isolated} of {longer}");
}

/// p = lead · Π (t − root) with real coefficients, low order first.
fn from_roots(lead: f64, roots: &[c64]) -> Vec<f64> {
    let mut p = vec![c64::new(lead, 0.0)];
    for z in roots {
        let mut next = vec![c64::new(0.0, 0.0); p.len() + 1];
        for (k, &c) in p.iter().enumerate() {
            next[k + 1] += c;
            next[k] -= c * z;
        }
        p = next;
    }
    p.iter().map(|c| c.re).collect()
}

#[test]
fn smith_disks_count_positive_roots_only_when_they_are_separated() {
    let r = |x: f64| c64::new(x, 0.0);
    let pair = |re: f64, im: f64| [c64::new(re, im), c64::new(re, -im)];
    let cases: Vec<(Vec<c64>, Option<usize>)> = vec![
        // Three positive, one negative, a complex pair: 3.
        (
            vec![
                r(1.0),
                r(2.0),
                r(3.0),
                r(-1.0),
                pair(-0.5, 0.8)[0],
                pair(-0.5, 0.8)[1],
            ],
            Some(3),
        ),
        // A complex pair near, but clearly off, the positive axis: 2.
        (
            vec![r(0.5), r(4.0), pair(2.0, 0.3)[0], pair(2.0, 0.3)[1]],
            Some(2),
        ),
        // No positive root: 0.
        (
            vec![r(-1.0), r(-2.0), pair(-1.0, 1.0)[0], pair(-1.0, 1.0)[1]],
            Some(0),
        ),
        // Two positive roots 1e−10 apart: a cluster, no proof.
        (vec![r(1.0), r(1.0 + 1e-10), r(5.0)], None),
        // A complex pair 1e−12 off the axis: it could be a real pair, no proof.
        (vec![r(3.0), pair(1.0, 1e-12)[0], pair(1.0, 1e-12)[1]], None),
        // A root at t = 0 (w = 0) is not a positive one, and proves nothing.
        (vec![r(0.0), r(2.0)], None),
    ];
    let mut ws = ChainWorkspace::new();
    for (i, (roots, expected)) in cases.iter().enumerate() {
        let p = from_roots(1.5, roots);
        let d = p.len() - 1;
        ws.poly.p[..=d].copy_from_slice(&p);
        // The coefficients are exact here: their bound is their size.
        for k in 0..=d {
            ws.poly.p_bound[k] = p[k].abs();
        }
        ws.poly.p_deg = d;
        assert_eq!(poly::roots(&mut ws), Some(d), "case {i}");
        assert_eq!(
            poly::certified_positive_roots(&ws.poly, 2),
            *expected,
            "case {i}: {roots:?}"
        );
        // Coefficients that rounding may have changed by their own size
        // prove nothing.
        for k in 0..=d {
            ws.poly.p_bound[k] = 1e16 * p[k].abs().max(1.0);
        }
        assert_eq!(
            poly::certified_positive_roots(&ws.poly, 2),
            None,
            "case {i}"
        );
    }
}

#[test]
fn closed_form_quartic_and_quintic_roots_of_known_polynomials() {
    // Roots 10 % apart at least, real ones and complex pairs, magnitudes in
    // [0.1, 10]: the closed forms give them to 1e−10, real ones exactly
    // real, like the QR iteration.
    let mut rng = Rng(22);
    for case in 0..2000 {
        let d = 4 + case % 2;
        let roots = separated_roots(&mut rng, d);
        let p = from_roots(rng.uniform(0.5, 2.0), &roots);
        let (mut re, mut im) = ([0.0; 5], [0.0; 5]);
        assert!(quartic::roots(&p, &mut re, &mut im), "case {case}");
        for z in &roots {
            let best = (0..d)
                .map(|r| (c64::new(re[r], im[r]) - z).norm() / z.norm())
                .fold(f64::INFINITY, f64::min);
            assert!(best <= 1e-10, "case {case} d {d}: {z} off by {best:e}");
        }
        let real = roots.iter().filter(|z| z.im == 0.0).count();
        let exact = (0..d).filter(|&r| im[r] == 0.0).count();
        assert_eq!(real, exact, "case {case}: {roots:?} {re:?} {im:?}");
    }
    // Other degrees are not theirs.
    let (mut re, mut im) = ([0.0; 5], [0.0; 5]);
    assert!(!quartic::roots(&[1.0, 2.0, 1.0], &mut re, &mut im));
}
