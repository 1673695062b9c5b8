//! The Lyapunov figures against the single oscillator's closed forms and
//! against an independent formulation: the integral of |H(iω)|² S(ω) over
//! frequency, with H from a dense complex solve of the dynamic stiffness
//! (−ω² M + iω C + K) X = F, on seeded random chains of every input.

#![allow(clippy::needless_range_loop)]

use std::f64::consts::{FRAC_PI_2, PI, TAU};

use faer::c64;

use super::*;
use crate::physics::test_support::{Rng, close};

/// The chain solved by the covariance route, whose P the tests read.
fn solve(
    m: &[f64],
    k: &[f64],
    c: &[f64],
    input: Input,
    filter: Option<KanaiTajimi>,
    s0: f64,
) -> Stationary {
    let mut s = Stationary::new();
    assert!(
        s.solve_by(Route::Covariance, (m, k, c), input, filter, s0),
        "a damped chain is stable"
    );
    s
}

#[test]
fn the_single_oscillator_under_force_has_its_closed_forms() {
    let mut rng = Rng(37);
    for _ in 0..50 {
        let (m, k, c) = (
            rng.log_uniform(0.1, 10.0),
            rng.log_uniform(0.1, 1e3),
            rng.log_uniform(0.01, 10.0),
        );
        let s0 = rng.log_uniform(1e-4, 1.0);
        let s = solve(&[m], &[k], &[c], Input::Force { mass: 0 }, None, s0);
        let f = s.mass(0, 30.0);
        // σ_y² = π S0 / (k c), σ_v² = π S0 / (m c) (Crandall and Mark).
        close(f.rms_displacement, (PI * s0 / (k * c)).sqrt(), 1e-12, "σ_y");
        close(f.rms_velocity, (PI * s0 / (m * c)).sqrt(), 1e-12, "σ_v");
        assert_eq!(
            f.rms_acceleration,
            f64::INFINITY,
            "white force reaches the acceleration"
        );
        // ν₀⁺ = σ_v / (2π σ_y) = ω_n / 2π.
        close(f.zero_upcrossing_rate, (k / m).sqrt() / TAU, 1e-12, "ν₀⁺");
    }
}

#[test]
fn the_single_oscillator_on_a_shaking_ground_has_its_closed_forms() {
    let mut rng = Rng(38);
    for _ in 0..50 {
        let (m, k, c) = (
            rng.log_uniform(0.1, 10.0),
            rng.log_uniform(0.1, 1e3),
            rng.log_uniform(0.01, 10.0),
        );
        let s0 = rng.log_uniform(1e-4, 1.0);
        let s = solve(&[m], &[k], &[c], Input::BaseAcceleration, None, s0);
        let f = s.mass(0, 30.0);
        // The force −m a_g: σ_y² = π m² S0 / (k c), σ_ẏ² = π m S0 / c, and
        // the absolute acceleration −(c ẏ + k y)/m: π S0 (c/m + k/c).
        close(
            f.rms_displacement,
            (PI * m * m * s0 / (k * c)).sqrt(),
            1e-12,
            "σ_y",
        );
        close(f.rms_velocity, (PI * m * s0 / c).sqrt(), 1e-12, "σ_ẏ");
        close(
            f.rms_acceleration,
            (PI * s0 * (c / m + k / c)).sqrt(),
            1e-12,
            "σ_a",
        );
    }
}

#[test]
fn an_undamped_system_has_no_stationary_response() {
    let mut s = Stationary::new();
    assert!(!s.solve(
        (&[1.0], &[4.0], &[0.0]),
        Input::Force { mass: 0 },
        None,
        1.0
    ));
    assert!(s.mass(0, 30.0).rms_displacement.is_nan());
    // Two masses, one damper: damped through the coupling, so stable.
    assert!(s.solve(
        (&[1.0, 1.0], &[4.0, 2.0], &[0.0, 0.3]),
        Input::Force { mass: 0 },
        None,
        1.0
    ));
    assert!(!s.solve(
        (&[1.0, 1.0], &[4.0, 2.0], &[0.0, 0.0]),
        Input::BaseAcceleration,
        None,
        1.0
    ));
    // The rational route: Routh's test on D. Undamped, every pivot is zero.
    let (m, k) = ([1.0, 2.0, 1.5, 1.0, 0.5], [4.0, 2.0, 3.0, 1.0, 2.0]);
    for route in [Route::Covariance, Route::Rational] {
        assert!(!s.solve_by(
            route,
            (&m, &k, &[0.0; 5]),
            Input::Force { mass: 2 },
            None,
            1.0
        ));
        assert!(s.mass(2, 30.0).rms_displacement.is_nan());
        // One damped link in the middle damps every mode of this chain.
        let c = [0.0, 0.0, 0.3, 0.0, 0.0];
        assert!(s.solve_by(route, (&m, &k, &c), Input::Force { mass: 2 }, None, 1.0));
        assert!(s.mass(4, 30.0).rms_displacement.is_finite());
    }
}

#[test]
fn davenports_peak_follows_its_formula() {
    // σ = 1, ν₀⁺ = 10 /s, T = 100 s: η = √(2 ln 1000) = 3.716922, and the
    // peak η + γ/η = 3.716922 + 0.155295.
    let f = Figures::new(1.0, TAU * 10.0, 100.0);
    close(f.upcrossing_rate, 10.0, 1e-15, "ν₀⁺");
    assert!(
        (f.expected_peak - 3.872217).abs() < 2e-6,
        "{}",
        f.expected_peak
    );
    // ν₀⁺ T ≤ 1: no meaning.
    assert!(Figures::new(1.0, TAU * 0.01, 10.0).expected_peak.is_nan());
}

/// What one mass (or the ground link) responds per unit input at ω.
struct Responses {
    displacement: Vec<c64>,
    velocity: Vec<c64>,
    /// `None` where white noise reaches it (infinite variance).
    acceleration: Vec<Option<c64>>,
    travel: Vec<c64>,
    ground_load: Option<c64>,
}

/// Solves the tridiagonal dynamic stiffness D(ω) X = f densely (Gaussian
/// elimination with partial pivoting on complex numbers).
fn dynamic_solve(m: &[f64], k: &[f64], c: &[f64], w: f64, f: &[c64]) -> Vec<c64> {
    let n = m.len();
    let mut d = Vec::with_capacity(n);
    for j in 0..n {
        let mut row = dynamic_solve_row(m, k, c, w, j);
        row.push(f[j]);
        d.push(row);
    }
    eliminate(d)
}

/// Solves (K − ω² M + iω C) X = f for a full damping matrix C (n × n,
/// row-major), densely.
fn matrix_solve(m: &[f64], k: &[f64], cm: &[f64], w: f64, f: &[c64]) -> Vec<c64> {
    let n = m.len();
    let none = vec![0.0; n];
    let mut d = vec![vec![c64::new(0.0, 0.0); n + 1]; n];
    for j in 0..n {
        let x = dynamic_solve_row(m, k, &none, w, j);
        for l in 0..n {
            d[j][l] = x[l] + c64::new(0.0, w * cm[j * n + l]);
        }
        d[j][n] = f[j];
    }
    eliminate(d)
}

/// Row j of the tridiagonal K − ω² M + iω C of dashpots c.
fn dynamic_solve_row(m: &[f64], k: &[f64], c: &[f64], w: f64, j: usize) -> Vec<c64> {
    let n = m.len();
    let iw = c64::new(0.0, w);
    let mut row = vec![c64::new(0.0, 0.0); n];
    let (ka, ca) = if j + 1 < n {
        (k[j + 1], c[j + 1])
    } else {
        (0.0, 0.0)
    };
    row[j] = c64::new(k[j] + ka - w * w * m[j], 0.0) + iw * (c[j] + ca);
    if j > 0 {
        row[j - 1] = -(c64::new(k[j], 0.0) + iw * c[j]);
    }
    if j + 1 < n {
        row[j + 1] = -(c64::new(ka, 0.0) + iw * ca);
    }
    row
}

/// Gaussian elimination with partial pivoting of the augmented rows `d`.
fn eliminate(mut d: Vec<Vec<c64>>) -> Vec<c64> {
    let n = d.len();
    for col in 0..n {
        let p = (col..n)
            .max_by(|&a, &b| d[a][col].norm().total_cmp(&d[b][col].norm()))
            .unwrap();
        d.swap(col, p);
        for r in col + 1..n {
            let f = d[r][col] / d[col][col];
            for x in col..=n {
                let v = d[col][x];
                d[r][x] -= f * v;
            }
        }
    }
    let mut x = vec![c64::new(0.0, 0.0); n];
    for r in (0..n).rev() {
        let mut s = d[r][n];
        for q in r + 1..n {
            s -= d[r][q] * x[q];
        }
        x[r] = s / d[r][r];
    }
    x
}

fn responses(
    m: &[f64],
    k: &[f64],
    c: &[f64],
    input: Input,
    filter: Option<KanaiTajimi>,
    w: f64,
) -> Responses {
    let n = m.len();
    let iw = c64::new(0.0, w);
    let zero = c64::new(0.0, 0.0);
    let ground_link = c64::new(k[0], 0.0) + iw * c[0];
    let (y, vel, acc, load);
    match input {
        Input::Force { mass } => {
            let mut f = vec![zero; n];
            f[mass] = c64::new(1.0, 0.0);
            let x = dynamic_solve(m, k, c, w, &f);
            vel = x.iter().map(|&x| iw * x).collect();
            acc = (0..n).map(|j| (j != mass).then(|| -w * w * x[j])).collect();
            load = Some(ground_link * x[0]);
            y = x;
        }
        Input::BaseAcceleration => {
            // a_g per unit w: 1, or the filter's transfer.
            let g = match filter {
                None => c64::new(1.0, 0.0),
                Some(kt) => {
                    let damp = iw * (2.0 * kt.zeta_g * kt.wg);
                    (c64::new(kt.wg * kt.wg, 0.0) + damp)
                        / (c64::new(kt.wg * kt.wg - w * w, 0.0) + damp)
                }
            };
            let f: Vec<c64> = m.iter().map(|&mj| -g * mj).collect();
            let rel = dynamic_solve(m, k, c, w, &f);
            vel = rel.iter().map(|&x| iw * x).collect();
            acc = rel.iter().map(|&x| Some(-w * w * x + g)).collect();
            load = Some(ground_link * rel[0]);
            y = rel;
        }
        Input::BaseVelocity => {
            // D Y = −iω M ι W for the relative Y; X = D⁻¹ (k1 + iω c1) e1 W/(iω).
            let f: Vec<c64> = m.iter().map(|&mj| -iw * mj).collect();
            let rel = dynamic_solve(m, k, c, w, &f);
            let mut e1 = vec![zero; n];
            e1[0] = ground_link;
            let x_iw = dynamic_solve(m, k, c, w, &e1); // iω X per unit W
            vel = x_iw.clone();
            acc = (0..n)
                .map(|j| (j != 0 || c[0] == 0.0).then(|| iw * x_iw[j]))
                .collect();
            load = (c[0] == 0.0).then(|| ground_link * rel[0]);
            y = rel;
        }
    }
    let travel = (0..n)
        .map(|j| if j == 0 { y[0] } else { y[j] - y[j - 1] })
        .collect();
    Responses {
        displacement: y,
        velocity: vel,
        acceleration: acc,
        travel,
        ground_load: load,
    }
}

/// ∫ f(ω) dω over 0 ≤ ω < ∞ as ∫ f(s tan θ) s sec²θ dθ over [0, π/2),
/// by adaptive 5-point Gauss–Legendre (each panel against its halves).
fn integrate(f: &dyn Fn(f64) -> f64, scale: f64) -> f64 {
    const X: [f64; 5] = [
        0.0,
        -0.538_469_310_105_683_1,
        0.538_469_310_105_683_1,
        -0.906_179_845_938_664,
        0.906_179_845_938_664,
    ];
    const W: [f64; 5] = [
        0.568_888_888_888_888_9,
        0.478_628_670_499_366_5,
        0.478_628_670_499_366_5,
        0.236_926_885_056_189_1,
        0.236_926_885_056_189_1,
    ];
    let g = |t: f64| {
        let sec = 1.0 / t.cos();
        f(scale * t.tan()) * scale * sec * sec
    };
    let gl = |a: f64, b: f64| {
        let (h, mid) = ((b - a) / 2.0, (a + b) / 2.0);
        h * X
            .iter()
            .zip(W)
            .map(|(x, w)| w * g(mid + h * x))
            .sum::<f64>()
    };
    fn adapt(
        gl: &dyn Fn(f64, f64) -> f64,
        a: f64,
        b: f64,
        whole: f64,
        tol: f64,
        depth: u32,
    ) -> f64 {
        let mid = (a + b) / 2.0;
        let (l, r) = (gl(a, mid), gl(mid, b));
        if depth > 40 || (l + r - whole).abs() <= tol {
            return l + r;
        }
        adapt(gl, a, mid, l, tol / 2.0, depth + 1) + adapt(gl, mid, b, r, tol / 2.0, depth + 1)
    }
    let panels = 256;
    let h = FRAC_PI_2 / panels as f64;
    let rough: f64 = (0..panels)
        .map(|i| gl(i as f64 * h, (i + 1) as f64 * h))
        .sum();
    let tol = 1e-12 * rough.abs() / panels as f64;
    (0..panels)
        .map(|i| {
            let (a, b) = (i as f64 * h, (i + 1) as f64 * h);
            adapt(&gl, a, b, gl(a, b), tol, 0)
        })
        .sum()
}

/// σ of a response R(ω) per unit white input of two-sided PSD s0:
/// √(2 s0 ∫_0^∞ |R|² dω).
fn sigma(r: &dyn Fn(f64) -> c64, s0: f64, scale: f64) -> f64 {
    (2.0 * s0 * integrate(&|w| r(w).norm_sqr(), scale)).sqrt()
}

/// Input `kind` (0 to 3: force, white ground acceleration, Kanai–Tajimi,
/// road) with its random parameters.
fn random_input(rng: &mut Rng, kind: usize, n: usize) -> (Input, Option<KanaiTajimi>) {
    match kind {
        0 => (Input::Force { mass: rng.below(n) }, None),
        1 => (Input::BaseAcceleration, None),
        2 => (
            Input::BaseAcceleration,
            Some(KanaiTajimi {
                wg: rng.log_uniform(0.5, 3.0),
                zeta_g: rng.uniform(0.2, 0.7),
            }),
        ),
        _ => (Input::BaseVelocity, None),
    }
}

#[test]
fn the_lyapunov_figures_equal_the_frequency_integral_on_random_chains() {
    let mut rng = Rng(0x37);
    for case in 0..24 {
        let n = 1 + case % 3;
        let m: Vec<f64> = (0..n).map(|_| rng.log_uniform(0.3, 3.0)).collect();
        let k: Vec<f64> = (0..n).map(|_| rng.log_uniform(0.3, 3.0)).collect();
        let c: Vec<f64> = (0..n)
            .map(|j| rng.log_uniform(0.05, 0.6) * (k[j] * m[j]).sqrt())
            .collect();
        let (input, filter) = random_input(&mut rng, (case / 3) % 4, n);
        let s0 = rng.log_uniform(0.01, 1.0);
        let s = solve(&m, &k, &c, input, filter, s0);
        let scale = (k[0] / m[0]).sqrt();
        let at = |w: f64| responses(&m, &k, &c, input, filter, w);
        let what = |q: &str, j: usize| {
            format!(
                "case {case} ({input:?}, {filter:?}, n = {n}): {q} of mass {}",
                j + 1
            )
        };
        for j in 0..n {
            let f = s.mass(j, 30.0);
            close(
                f.rms_displacement,
                sigma(&|w| at(w).displacement[j], s0, scale),
                1e-8,
                &what("σ_y", j),
            );
            close(
                f.rms_velocity,
                sigma(&|w| at(w).velocity[j], s0, scale),
                1e-8,
                &what("σ_v", j),
            );
            match at(1.0).acceleration[j] {
                Some(_) => close(
                    f.rms_acceleration,
                    sigma(&|w| at(w).acceleration[j].unwrap(), s0, scale),
                    1e-8,
                    &what("σ_a", j),
                ),
                None => assert_eq!(f.rms_acceleration, f64::INFINITY, "{}", what("σ_a", j)),
            }
            let travel = s.link(j, 30.0);
            close(
                travel.rms,
                sigma(&|w| at(w).travel[j], s0, scale),
                1e-8,
                &what("link travel", j),
            );
        }
        match at(1.0).ground_load {
            Some(_) => close(
                s.rms_ground_load(),
                sigma(&|w| at(w).ground_load.unwrap(), s0, scale),
                1e-8,
                &what("ground load", 0),
            ),
            None => assert_eq!(s.rms_ground_load(), f64::INFINITY),
        }
    }
}

#[test]
fn the_covariance_is_symmetric_and_solves_the_lyapunov_equation() {
    let mut rng = Rng(0x1a9);
    let n = 4;
    let m: Vec<f64> = (0..n).map(|_| rng.log_uniform(0.3, 3.0)).collect();
    let k: Vec<f64> = (0..n).map(|_| rng.log_uniform(0.3, 3.0)).collect();
    let c: Vec<f64> = (0..n).map(|_| rng.log_uniform(0.05, 1.0)).collect();
    let kt = KanaiTajimi {
        wg: 2.0,
        zeta_g: 0.4,
    };
    let s = solve(&m, &k, &c, Input::BaseAcceleration, Some(kt), 0.3);
    let states = 2 * n + 2;
    let a = |i: usize, j: usize| s.a[i * MAX_STATES + j];
    let p = |i: usize, j: usize| s.covariance(i, j);
    let q = TAU * 0.3;
    let mut worst = 0.0f64;
    let big = (0..states).map(|i| p(i, i)).fold(0.0f64, f64::max);
    for i in 0..states {
        for j in 0..states {
            assert_eq!(p(i, j), p(j, i));
            let r: f64 = (0..states)
                .map(|l| a(i, l) * p(l, j) + p(i, l) * a(j, l))
                .sum::<f64>()
                + q * s.b[i] * s.b[j];
            worst = worst.max(r.abs());
        }
    }
    assert!(worst <= 1e-12 * big.max(1.0), "residual {worst:e}");
}

#[test]
fn the_second_order_solve_equals_the_general_one() {
    let mut rng = Rng(0x2d);
    for case in 0..30 {
        let n = 1 + case % 6;
        let m: Vec<f64> = (0..n).map(|_| rng.log_uniform(0.3, 3.0)).collect();
        let k: Vec<f64> = (0..n).map(|_| rng.log_uniform(0.3, 3.0)).collect();
        let c: Vec<f64> = (0..n).map(|_| rng.log_uniform(0.01, 1.0)).collect();
        let input = [
            Input::Force { mass: rng.below(n) },
            Input::BaseAcceleration,
            Input::BaseVelocity,
        ][case % 3];
        let s = solve(&m, &k, &c, input, None, 0.7);
        let (mut lu, mut rhs) = (Vec::new(), Vec::new());
        let mut p = vec![0.0; MAX_STATES * MAX_STATES];
        assert!(lyapunov(
            2 * n,
            &s.a,
            &s.b,
            TAU * 0.7,
            &mut lu,
            &mut rhs,
            &mut p
        ));
        let big = (0..2 * n)
            .map(|i| p[i * MAX_STATES + i])
            .fold(0.0f64, f64::max);
        for i in 0..2 * n {
            for j in 0..2 * n {
                let (a, b) = (s.covariance(i, j), p[i * MAX_STATES + j]);
                assert!(
                    (a - b).abs() <= 1e-11 * big,
                    "case {case} ({input:?}, n = {n}): P[{i}][{j}] {a} vs {b}"
                );
            }
        }
    }
}

/// Every figure of a solved chain, for comparing routes.
fn all_figures(s: &Stationary, n: usize) -> Vec<(String, f64)> {
    let mut out = Vec::new();
    for j in 0..n {
        let f = s.mass(j, 30.0);
        let l = s.link(j, 30.0);
        for (name, x) in [
            ("σ_y", f.rms_displacement),
            ("σ_v", f.rms_velocity),
            ("σ_a", f.rms_acceleration),
            ("ν₀⁺", f.zero_upcrossing_rate),
            ("peak", f.expected_peak),
            ("travel", l.rms),
            ("travel ν₀⁺", l.upcrossing_rate),
        ] {
            out.push((format!("{name} of {}", j + 1), x));
        }
    }
    out.push(("ground load".into(), s.rms_ground_load()));
    out
}

#[test]
fn the_rational_route_equals_the_covariance_route_on_random_chains() {
    let mut rng = Rng(0x3a7);
    for case in 0..64 {
        let n = 1 + case % MAX_DOFS;
        let m: Vec<f64> = (0..n).map(|_| rng.log_uniform(0.3, 3.0)).collect();
        let k: Vec<f64> = (0..n).map(|_| rng.log_uniform(0.1, 10.0)).collect();
        // ζ of 0.02 to 0.5 per link. The covariance route is the less
        // accurate one on long chains: on case 14 its link travel's ν₀⁺ is
        // 7e-7 off the value exact rational arithmetic gives, the rational
        // route's 8e-13 (tests/interop/check_random.py checks long chains
        // exactly), so beyond 8 masses the bound is the covariance route's.
        let c: Vec<f64> = (0..n)
            .map(|j| rng.log_uniform(0.04, 1.0) * (k[j] * m[j]).sqrt())
            .collect();
        let (input, filter) = random_input(&mut rng, case % 4, n);
        let s0 = rng.log_uniform(0.01, 1.0);
        let by = |route| {
            let mut s = Stationary::new();
            assert!(s.solve_by(route, (&m, &k, &c), input, filter, s0));
            all_figures(&s, n)
        };
        let (cov, rat) = (by(Route::Covariance), by(Route::Rational));
        for ((what, a), (_, b)) in cov.iter().zip(&rat) {
            let msg = format!("case {case} ({input:?}, {filter:?}, n = {n}): {what}");
            if a.is_finite() {
                close(*b, *a, if n <= 8 { 1e-8 } else { 1e-5 }, &msg);
            } else {
                assert_eq!(a.to_bits(), b.to_bits(), "{msg}: {a} vs {b}");
            }
        }
    }
}

#[test]
fn a_full_damping_matrix_gives_the_frequency_integral() {
    // Damping given as a full matrix (classical damping, or any symmetric
    // positive definite C) through the covariance route, against
    // ∫ |H|² S0 dω with H from dense solves of K − ω²M + iωC.
    let mut rng = Rng(0xc0de);
    for case in 0..16 {
        let n = 1 + case % 4;
        let m: Vec<f64> = (0..n).map(|_| rng.log_uniform(0.3, 3.0)).collect();
        let k: Vec<f64> = (0..n).map(|_| rng.log_uniform(0.3, 3.0)).collect();
        // C = B Bᵀ + 0.05 I: symmetric, positive definite, full.
        let b: Vec<f64> = (0..n * n).map(|_| rng.uniform(-0.4, 0.4)).collect();
        let cm: Vec<f64> = (0..n * n)
            .map(|ij| {
                let (i, j) = (ij / n, ij % n);
                let dot: f64 = (0..n).map(|l| b[i * n + l] * b[j * n + l]).sum();
                dot + if i == j { 0.05 } else { 0.0 }
            })
            .collect();
        let (input, filter) = random_input(&mut rng, case % 4, n);
        let s0 = rng.log_uniform(0.01, 1.0);
        let mut s = Stationary::new();
        assert!(s.solve_with_matrix((&m, &k, &cm), input, filter, s0));
        let iw = |w: f64| c64::new(0.0, w);
        let ones = |g: c64| -> Vec<c64> { m.iter().map(|&mj| -g * mj).collect() };
        // (displacement, velocity, acceleration or None when white) per unit input.
        let at = |w: f64| -> (Vec<c64>, Vec<c64>, Vec<Option<c64>>) {
            match input {
                Input::Force { mass } => {
                    let mut f = vec![c64::new(0.0, 0.0); n];
                    f[mass] = c64::new(1.0, 0.0);
                    let x = matrix_solve(&m, &k, &cm, w, &f);
                    let v = x.iter().map(|&x| iw(w) * x).collect();
                    let a = (0..n).map(|j| (j != mass).then(|| -w * w * x[j])).collect();
                    (x, v, a)
                }
                Input::BaseAcceleration => {
                    let g = match filter {
                        None => c64::new(1.0, 0.0),
                        Some(kt) => {
                            let damp = iw(w) * (2.0 * kt.zeta_g * kt.wg);
                            (c64::new(kt.wg * kt.wg, 0.0) + damp)
                                / (c64::new(kt.wg * kt.wg - w * w, 0.0) + damp)
                        }
                    };
                    let y = matrix_solve(&m, &k, &cm, w, &ones(g));
                    let v = y.iter().map(|&y| iw(w) * y).collect();
                    let a = y.iter().map(|&y| Some(-w * w * y + g)).collect();
                    (y, v, a)
                }
                Input::BaseVelocity => {
                    // Relative Y per unit ground velocity W: D Y = −iω M ι W;
                    // the absolute velocity iωY + W; its rate is white.
                    let y = matrix_solve(&m, &k, &cm, w, &ones(iw(w)));
                    let v = y.iter().map(|&y| iw(w) * y + 1.0).collect();
                    (y, v, vec![None; n])
                }
            }
        };
        let scale = (k[0] / m[0]).sqrt();
        for j in 0..n {
            let f = s.mass(j, 30.0);
            let what = |q: &str| {
                format!(
                    "case {case} ({input:?}, {filter:?}, n = {n}): {q} of mass {}",
                    j + 1
                )
            };
            close(
                f.rms_displacement,
                sigma(&|w| at(w).0[j], s0, scale),
                1e-8,
                &what("σ_y"),
            );
            close(
                f.rms_velocity,
                sigma(&|w| at(w).1[j], s0, scale),
                1e-8,
                &what("σ_v"),
            );
            match at(1.0).2[j] {
                Some(_) => close(
                    f.rms_acceleration,
                    sigma(&|w| at(w).2[j].unwrap(), s0, scale),
                    1e-8,
                    &what("σ_a"),
                ),
                None => assert_eq!(f.rms_acceleration, f64::INFINITY, "{}", what("σ_a")),
            }
            let travel = s.link(j, 30.0);
            let rel = |w: f64| {
                let y = at(w).0;
                if j == 0 { y[0] } else { y[j] - y[j - 1] }
            };
            close(
                travel.rms,
                sigma(&rel, s0, scale),
                1e-8,
                &what("link travel"),
            );
        }
    }
}
