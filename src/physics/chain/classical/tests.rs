//! Classical damping against independent formulations: Rayleigh damping
//! without α is the dashpot chain c_i = β k_i (its tridiagonal solve,
//! eigensolver and peak search); modal and Rayleigh damping solve the dense
//! equations (K − w²M + iwC) X = F with C built here from faer's dense
//! eigenvectors; the damping ratios are those of the state matrix's poles.

// Tests index masses and modes side by side.
#![allow(clippy::needless_range_loop)]

use faer::c64;
use faer::prelude::*;

use super::super::{
    ChainWorkspace, Excitation, MAX_DOFS, ResponseRows, local_maxima, modes, peaks,
};
use super::*;
use crate::physics::test_support::{Rng, close};

/// Masses and springs log-uniform in [0.2, 5], and an excitation.
fn random_masses(rng: &mut Rng, n: usize, base: bool) -> (Vec<f64>, Vec<f64>, Excitation) {
    let m = (0..n).map(|_| rng.log_uniform(0.2, 5.0)).collect();
    let k = (0..n).map(|_| rng.log_uniform(0.2, 5.0)).collect();
    let excitation = if base {
        Excitation::Base
    } else {
        Excitation::Force {
            mass: 1 + rng.below(n),
        }
    };
    (m, k, excitation)
}

/// Modal damping of ζ log-uniform in [1e-3, top.0], or Rayleigh's of α and
/// β log-uniform in [1e-3, top.1] and [1e-3, top.2].
fn random_damping(rng: &mut Rng, modal: bool, top: (f64, f64, f64)) -> ModalDamping {
    if modal {
        ModalDamping::Modal {
            zeta: rng.log_uniform(1e-3, top.0),
        }
    } else {
        ModalDamping::Rayleigh {
            alpha: rng.log_uniform(1e-3, top.1),
            beta: rng.log_uniform(1e-3, top.2),
        }
    }
}

/// Every unit-drive X̂_j at w, by the response rows (amplitude and lag).
fn rows_at(chain_rows: impl Fn(&[f64], &mut ResponseRows<'_>), n: usize, w: f64) -> Vec<c64> {
    let (mut a, mut p) = (vec![0.0; n], vec![0.0; n]);
    chain_rows(
        &[w],
        &mut ResponseRows {
            stride: 1,
            amplitude: &mut a,
            phase: &mut p,
            transmissibility: None,
            unit: None,
        },
    );
    (0..n)
        .map(|j| c64::new(a[j] * p[j].cos(), -a[j] * p[j].sin()))
        .collect()
}

/// The largest magnitude of `x`.
fn largest(x: &[c64]) -> f64 {
    x.iter().map(|z| z.norm()).fold(0.0, f64::max)
}

#[test]
fn rayleigh_damping_without_alpha_is_the_dashpot_chain() {
    let compared = compare_with_dashpots(0xc1a55, 36, &[2, 3, 4, 5, 6, 7, 8], (2e-3, 0.5));
    assert!(compared > 100, "{compared} maxima compared");
}

#[test]
fn so_it_is_lightly_damped_and_long() {
    // ζ_r = β ω_r / 2 from about 1e-4 and up to 16 masses: close modes,
    // antiresonances beside resonances, shallow maxima between them.
    let compared = compare_with_dashpots(0x11947, 32, &[4, 6, 8, 10, 12, 16], (2e-4, 2e-2));
    assert!(compared > 250, "{compared} maxima compared");
}

/// Rayleigh damping without α against the dashpot chain c_i = β k_i it is,
/// on `cases` seeded chains of the sizes `sizes` with β log-uniform in
/// `beta`: modes, the steady state over four decades, every peak and every
/// local maximum. Returns how many maxima were compared.
fn compare_with_dashpots(seed: u64, cases: usize, sizes: &[usize], beta: (f64, f64)) -> usize {
    let mut rng = Rng(seed);
    let mut ws = ChainWorkspace::new();
    let (mut compared, mut missed) = (0, 0);
    for case in 0..cases {
        let n = sizes[case % sizes.len()];
        let (m, k, excitation) = random_masses(&mut rng, n, case % 2 == 1);
        let beta = rng.log_uniform(beta.0, beta.1);
        let drive = rng.uniform(0.2, 2.0);
        let c: Vec<f64> = k.iter().map(|k| beta * k).collect();
        let chain = Chain::new(&m, &k, &c, excitation, drive);
        let damping = ModalDamping::Rayleigh { alpha: 0.0, beta };
        let classical = Classical::new(&m, &k, damping, excitation, drive, &mut ws);
        assert!(classical.as_dashpots().is_none());
        // The modes: the state matrix's poles against the formula.
        let (dashpot, modal) = (modes(&chain, 1e-9, &mut ws), classical.modes(1e-9));
        for (a, b) in dashpot.modes().iter().zip(modal.modes()) {
            close(b.zeta, a.zeta, 1e-9, "zeta");
            close(b.magnitude, a.magnitude, 1e-11, "|λ|");
            assert_eq!(a.class, b.class);
            if let (Some(x), Some(y)) = (a.wd, b.wd) {
                close(y, x, 1e-9, "wd");
            }
        }
        // The steady state over four decades.
        for i in 0..60 {
            let w = 0.02 * 10f64.powf(i as f64 / 15.0);
            let x = rows_at(|wf, out| chain.response_rows(wf, out), n, w);
            let y = rows_at(|wf, out| classical.response_rows(wf, out), n, w);
            let scale = largest(&x);
            for j in 0..n {
                assert!(
                    (x[j] - y[j]).norm() <= 1e-11 * scale,
                    "case {case} w {w} mass {j}"
                );
            }
        }
        // Every peak, and every local maximum.
        let dashpot_peaks = peaks(&chain, &dashpot, &mut ws);
        let mut expected = Vec::new();
        for j in 0..n {
            let mut found = [(0.0, 0.0); crate::physics::chain::MAX_MAXIMA];
            let count = local_maxima(&chain, &dashpot_peaks, &ws, j, &mut found);
            expected.push(found[..count].to_vec());
        }
        let classical_peaks = classical.peaks(&mut ws);
        for j in 0..n {
            let (a, b) = (dashpot_peaks.peaks()[j], classical_peaks.peaks()[j]);
            close(b.amplitude, a.amplitude, 1e-9, "peak");
            match (a.frequency, b.frequency) {
                (Some(x), Some(y)) => close(y, x, 1e-6, "resonance frequency"),
                (x, y) => assert_eq!(x, y),
            }
            let mut found = [(0.0, 0.0); crate::physics::chain::MAX_MAXIMA];
            let count = local_maxima(classical.undamped(), &classical_peaks, &ws, j, &mut found);
            assert_eq!(count, b.count as usize);
            // The modal sum's rounding is ~1e-16 of its terms, of the order
            // of the mass's peak: the maxima ten orders of magnitude below
            // it are beyond what it resolves (and are left out, or not).
            let floor = 1e-10 * a.amplitude;
            let seen = |list: &[(f64, f64)]| -> Vec<(f64, f64)> {
                list.iter().copied().filter(|m| m.1 >= floor).collect()
            };
            let (x, y) = (seen(&expected[j]), seen(&found[..count]));
            // A shoulder (a maximum less than 1e-4 above the minimum beside
            // it, as the dense scans of the dashpot chain count) may be
            // missed by the classical search's scan: the others are found.
            let amplitude = |w: f64| {
                let (mut amp, mut phase) = ([0.0; MAX_DOFS], [0.0; MAX_DOFS]);
                chain.response(w, &mut amp[..n], &mut phase[..n], None);
                amp[j]
            };
            let shoulders = x
                .windows(2)
                .filter(|p| {
                    let dip = (1..400)
                        .map(|i| amplitude(p[0].0 + (p[1].0 - p[0].0) * i as f64 / 400.0))
                        .fold(f64::INFINITY, f64::min);
                    dip > (1.0 - 1e-4) * p[0].1.min(p[1].1)
                })
                .count();
            let matched: Vec<(f64, f64)> = x
                .iter()
                .copied()
                .filter(|m| y.iter().any(|f| (f.0 - m.0).abs() <= 1e-5 * m.0))
                .collect();
            assert_eq!(matched.len(), y.len(), "case {case} mass {j}: {x:?} {y:?}");
            assert!(
                x.len() - y.len() <= shoulders,
                "case {case} mass {j}: {} maxima missed, {shoulders} shoulders: {x:?} {y:?}",
                x.len() - y.len()
            );
            if x.len() == expected[j].len() && y.len() == x.len() {
                assert_eq!(a.count, b.count, "case {case} mass {j}");
            }
            for (x, y) in matched.iter().zip(&y) {
                // At a maximum an error δ in the value moves it by ~√δ.
                let rounding = 1e-14 * a.amplitude / x.1;
                close(
                    y.0,
                    x.0,
                    1e-6f64.max(rounding.sqrt()),
                    "local maximum's frequency",
                );
                close(y.1, x.1, 1e-9f64.max(rounding), "local maximum");
            }
            missed += x.len() - y.len();
            let count = x.len();
            compared += count;
        }
    }
    assert!(
        missed * 100 <= compared,
        "{missed} shoulders missed of {compared} maxima"
    );
    compared
}

/// The damping matrix of `damping` built here: αM + βK, or M Φ diag(2ζω) Φᵀ M
/// with Φ from faer's dense eigensolver of M^(−1/2) K M^(−1/2).
fn damping_matrix(m: &[f64], k: &[f64], damping: ModalDamping) -> (Mat<f64>, Mat<f64>) {
    let n = m.len();
    let mut kk = Mat::<f64>::zeros(n, n);
    for i in 0..n {
        kk[(i, i)] = k[i] + if i + 1 < n { k[i + 1] } else { 0.0 };
        if i + 1 < n {
            kk[(i, i + 1)] = -k[i + 1];
            kk[(i + 1, i)] = -k[i + 1];
        }
    }
    let c = match damping {
        ModalDamping::Rayleigh { alpha, beta } => Mat::from_fn(n, n, |i, j| {
            beta * kk[(i, j)] + if i == j { alpha * m[i] } else { 0.0 }
        }),
        ModalDamping::Modal { zeta } => {
            let scaled = Mat::from_fn(n, n, |i, j| kk[(i, j)] / (m[i] * m[j]).sqrt());
            let eig = scaled.self_adjoint_eigen(faer::Side::Lower).unwrap();
            let (u, s) = (eig.U(), eig.S());
            Mat::from_fn(n, n, |i, j| {
                let sum: f64 = (0..n)
                    .map(|r| u[(i, r)] * u[(j, r)] * 2.0 * zeta * s[r].sqrt())
                    .sum();
                (m[i] * m[j]).sqrt() * sum
            })
        }
    };
    (kk, c)
}

/// The absolute steady state X at w by faer's dense LU: (K − w²M + iwC) X = F
/// under a force, X = u0 ι + Y with (K − w²M + iwC) Y = w² M ι u0 on moving
/// ground.
fn dense_solve(
    m: &[f64],
    kk: &Mat<f64>,
    c: &Mat<f64>,
    excitation: Excitation,
    drive: f64,
    w: f64,
) -> Vec<c64> {
    let n = m.len();
    let z = Mat::from_fn(n, n, |i, j| {
        c64::new(
            kk[(i, j)] - if i == j { w * w * m[i] } else { 0.0 },
            w * c[(i, j)],
        )
    });
    let f = Mat::from_fn(n, 1, |i, _| match excitation {
        Excitation::Force { mass } => c64::new(if i + 1 == mass { drive } else { 0.0 }, 0.0),
        Excitation::Base => c64::new(w * w * m[i] * drive, 0.0),
    });
    let x = z.full_piv_lu().solve(&f);
    (0..n)
        .map(|i| match excitation {
            Excitation::Force { .. } => x[(i, 0)],
            Excitation::Base => x[(i, 0)] + c64::new(drive, 0.0),
        })
        .collect()
}

#[test]
fn modal_and_rayleigh_damping_solve_the_dense_equations() {
    let mut rng = Rng(0xd0e5);
    let mut ws = ChainWorkspace::new();
    for case in 0..40 {
        let n = 1 + case % 8;
        let (m, k, excitation) = random_masses(&mut rng, n, case % 2 == 0);
        let damping = random_damping(&mut rng, case % 4 < 2, (0.6, 0.5, 0.3));
        let drive = rng.uniform(0.2, 2.0);
        let classical = Classical::new(&m, &k, damping, excitation, drive, &mut ws);
        let (kk, c) = damping_matrix(&m, &k, damping);
        // The matrix the random group takes is the same one.
        let mut ours = [0.0; MAX_DOFS * MAX_DOFS];
        classical.damping_matrix(&mut ours[..n * n]);
        let size = (0..n).map(|i| c[(i, i)].abs()).fold(0.0, f64::max);
        for i in 0..n {
            for j in 0..n {
                assert!(
                    (ours[i * n + j] - c[(i, j)]).abs() <= 1e-12 * size,
                    "C[{i}][{j}]"
                );
            }
        }
        let solved = match classical.as_dashpots() {
            Some(_) => None,
            None => Some(&classical),
        };
        for i in 0..40 {
            let w = 0.03 * 10f64.powf(i as f64 / 13.0);
            let x = dense_solve(&m, &kk, &c, excitation, drive, w);
            let y = match solved {
                Some(cl) => rows_at(|wf, out| cl.response_rows(wf, out), n, w),
                None => {
                    let chain = classical.as_dashpots().unwrap();
                    rows_at(|wf, out| chain.response_rows(wf, out), n, w)
                }
            };
            let scale = largest(&x);
            for j in 0..n {
                assert!(
                    (x[j] - y[j]).norm() <= 1e-10 * scale,
                    "case {case} {damping:?} w {w} mass {j}: {} vs {}",
                    x[j],
                    y[j]
                );
            }
        }
    }
}

#[test]
fn the_damping_ratios_are_those_of_the_state_matrix() {
    let mut rng = Rng(0x5a7e);
    let mut ws = ChainWorkspace::new();
    for case in 0..30 {
        let n = 2 + case % 6;
        let (m, k, excitation) = random_masses(&mut rng, n, false);
        let damping = random_damping(&mut rng, case % 2 == 0, (0.9, 0.3, 0.2));
        let classical = Classical::new(&m, &k, damping, excitation, 1.0, &mut ws);
        let (kk, c) = damping_matrix(&m, &k, damping);
        // A = [[0, I], [−M⁻¹K, −M⁻¹C]]; its poles in pairs, by |λ|.
        let a = Mat::from_fn(2 * n, 2 * n, |i, j| match (i < n, j < n) {
            (true, false) => f64::from(u8::from(j - n == i)),
            (false, true) => -kk[(i - n, j)] / m[i - n],
            (false, false) => -c[(i - n, j - n)] / m[i - n],
            _ => 0.0,
        });
        let mut poles: Vec<c64> = a
            .eigenvalues()
            .unwrap()
            .into_iter()
            .filter(|p| p.im > 0.0)
            .collect();
        poles.sort_by(|p, q| p.norm().total_cmp(&q.norm()));
        let md = classical.modes(1e-9);
        assert_eq!(poles.len(), n, "every mode underdamped here");
        for (r, (p, mode)) in poles.iter().zip(md.modes()).enumerate() {
            let wn = md.wn()[r];
            let zeta = match damping {
                ModalDamping::Modal { zeta } => zeta,
                ModalDamping::Rayleigh { alpha, beta } => alpha / (2.0 * wn) + beta * wn / 2.0,
            };
            assert_eq!(mode.zeta, zeta, "the formula, exactly");
            close(-p.re / p.norm(), mode.zeta, 1e-9, "ζ of the pole");
            close(p.norm(), mode.magnitude, 1e-10, "|λ| = ω_r");
            close(p.im, mode.wd.unwrap(), 1e-9, "wd");
        }
    }
}

#[test]
fn one_mass_or_no_damping_is_a_dashpot_chain() {
    let mut ws = ChainWorkspace::new();
    let base = Excitation::Base;
    let modal = Classical::new(
        &[2.0],
        &[8.0],
        ModalDamping::Modal { zeta: 0.1 },
        base,
        1.0,
        &mut ws,
    );
    let chain = modal.as_dashpots().unwrap();
    assert_eq!(chain.dampers(), [2.0 * 0.1 * 16f64.sqrt()]);
    let rayleigh = ModalDamping::Rayleigh {
        alpha: 0.5,
        beta: 0.25,
    };
    let one = Classical::new(&[2.0], &[8.0], rayleigh, base, 1.0, &mut ws);
    assert_eq!(
        one.as_dashpots().unwrap().dampers(),
        [0.5 * 2.0 + 0.25 * 8.0]
    );
    let none = ModalDamping::Rayleigh {
        alpha: 0.0,
        beta: 0.0,
    };
    let two = Classical::new(&[1.0, 2.0], &[3.0, 4.0], none, base, 1.0, &mut ws);
    assert!(two.as_dashpots().unwrap().is_undamped());
    let some = ModalDamping::Modal { zeta: 0.02 };
    assert!(
        Classical::new(&[1.0, 2.0], &[3.0, 4.0], some, base, 1.0, &mut ws)
            .as_dashpots()
            .is_none()
    );
}
