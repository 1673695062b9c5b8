//! Tests of the estimators: agreement with SALib 1.6.0 on its own samples and
//! on a large design regenerated here (reference values and fixtures written
//! by scripts/salib-fixture.py into testdata/), the analytic indices of linear
//! models, the bootstrap's determinism across thread counts, and each error.

use std::f64::consts::PI;

use serde_json::Value;

use super::numeric::splitmix64;
use super::*;

/// Agreement required with SALib's point estimates.
const TOL: f64 = 1e-10;

fn f64s(bytes: &[u8]) -> Vec<f64> {
    bytes
        .chunks_exact(8)
        .map(|c| f64::from_le_bytes(c.try_into().expect("8 bytes")))
        .collect()
}

fn reference(case: &str) -> Value {
    let all: Value =
        serde_json::from_str(include_str!("testdata/reference.json")).expect("reference.json");
    all[case].clone()
}

fn floats(v: &Value) -> Vec<f64> {
    v.as_array()
        .expect("an array")
        .iter()
        .map(|x| x.as_f64().expect("a number"))
        .collect()
}

fn assert_close(what: &str, got: &[f64], want: &[f64], tol: f64) {
    assert_eq!(got.len(), want.len(), "{what}: lengths");
    for (i, (g, w)) in got.iter().zip(want).enumerate() {
        assert!(
            (g - w).abs() <= tol,
            "{what}[{i}]: {g} vs {w} (difference {:e})",
            g - w
        );
    }
}

/// Asserts S1, ST and (when the reference has it) S2 against SALib's.
fn assert_salib(case: &str, got: &SobolIndices, dims: usize) {
    let want = reference(case);
    assert_close("S1", &got.s1, &floats(&want["S1"]), TOL);
    assert_close("ST", &got.st, &floats(&want["ST"]), TOL);
    match want.get("S2") {
        Some(pairs) => {
            let s2 = got.s2.as_ref().expect("second order");
            let mut expected = vec![f64::NAN; dims * dims];
            for p in pairs.as_array().expect("pairs") {
                let p = p.as_array().expect("[j, k, S2]");
                let (j, k) = (
                    p[0].as_u64().unwrap() as usize,
                    p[1].as_u64().unwrap() as usize,
                );
                expected[j * dims + k] = p[2].as_f64().unwrap();
            }
            for (i, (g, w)) in s2.iter().zip(&expected).enumerate() {
                if w.is_nan() {
                    assert!(g.is_nan(), "S2[{i}] = {g}, not NaN");
                } else {
                    assert!((g - w).abs() <= TOL, "S2[{i}]: {g} vs {w}");
                }
            }
        }
        None => assert!(got.s2.is_none() && got.s2_conf.is_none()),
    }
}

/// The fixtures' uniform in [0, 1) (scripts/salib-fixture.py's `uniform`).
fn uniform(seed: u64, counter: u64) -> f64 {
    (splitmix64(seed ^ splitmix64(counter)) >> 11) as f64 * 2f64.powi(-53)
}

/// `f` on a Saltelli design of `n` base samples in the unit cube drawn by
/// [`uniform`] (A_ij: counter 2(i·d + j), B_ij: that + 1), in SALib's row
/// order: A, AB_1..AB_d, [BA_1..BA_d,] B.
fn saltelli_y(n: usize, d: usize, seed: u64, second: bool, f: impl Fn(&[f64]) -> f64) -> Vec<f64> {
    let mut y = Vec::with_capacity(n * (2 * d + 2));
    let (mut a, mut b, mut x) = (vec![0.0; d], vec![0.0; d], vec![0.0; d]);
    for i in 0..n {
        for j in 0..d {
            let c = ((i * d + j) * 2) as u64;
            a[j] = uniform(seed, c);
            b[j] = uniform(seed, c + 1);
        }
        y.push(f(&a));
        for k in 0..d {
            x.copy_from_slice(&a);
            x[k] = b[k];
            y.push(f(&x));
        }
        if second {
            for k in 0..d {
                x.copy_from_slice(&b);
                x[k] = a[k];
                y.push(f(&x));
            }
        }
        y.push(f(&b));
    }
    y
}

/// The large case's model: Ishigami on x1..x3 plus 0.5·x4·x2, on [−π, π]⁴.
fn ishigami_plus(u: &[f64]) -> f64 {
    let x: Vec<f64> = u.iter().map(|u| u * (2.0 * PI) - PI).collect();
    let s2 = x[1].sin();
    x[0].sin()
        + 7.0 * s2 * s2
        + 0.1 * (x[2] * x[2]) * (x[2] * x[2]) * x[0].sin()
        + 0.5 * x[3] * x[1]
}

const LINEAR: [f64; 4] = [1.0, -2.0, 3.0, 0.5];

fn linear(x: &[f64]) -> f64 {
    x.iter().zip(LINEAR).map(|(x, a)| a * x).sum()
}

/// A Morris design of `t` trajectories on 4 levels (delta 2/3) in the unit
/// cube: random start levels, a random order of the coordinates, each step up
/// by 2 levels from levels 0 and 1, down from 2 and 3.
fn morris_design(t: usize, d: usize, seed: u64) -> Vec<f64> {
    let mut x = Vec::with_capacity(t * (d + 1) * d);
    let mut counter = 0u64;
    let mut next = |m: usize| {
        counter += 1;
        (uniform(seed, counter) * m as f64) as usize
    };
    for _ in 0..t {
        let mut level: Vec<usize> = (0..d).map(|_| next(4)).collect();
        let mut order: Vec<usize> = (0..d).collect();
        for i in (1..d).rev() {
            order.swap(i, next(i + 1));
        }
        x.extend(level.iter().map(|&l| l as f64 / 3.0));
        for &c in &order {
            level[c] = if level[c] < 2 {
                level[c] + 2
            } else {
                level[c] - 2
            };
            x.extend(level.iter().map(|&l| l as f64 / 3.0));
        }
    }
    x
}

fn outputs(x: &[f64], d: usize, f: impl Fn(&[f64]) -> f64) -> Vec<f64> {
    x.chunks_exact(d).map(f).collect()
}

fn boot(resamples: usize, seed: u64) -> Bootstrap {
    Bootstrap {
        resamples,
        seed,
        ..Bootstrap::default()
    }
}

#[test]
fn sobol_matches_salib_second_order() {
    let y = f64s(include_bytes!("testdata/sobol_ishigami2.f64"));
    let got = sobol(&y, 3, true, &Bootstrap::default()).unwrap();
    assert_salib("sobol_ishigami2", &got, 3);
}

#[test]
fn sobol_matches_salib_first_order() {
    let y = f64s(include_bytes!("testdata/sobol_ishigami1.f64"));
    let got = sobol(&y, 3, false, &Bootstrap::default()).unwrap();
    assert_salib("sobol_ishigami1", &got, 3);
}

#[test]
fn sobol_matches_salib_at_two_to_the_twenty() {
    let want = reference("sobol_large");
    let n = want["n"].as_u64().unwrap() as usize;
    let d = want["dims"].as_u64().unwrap() as usize;
    let y = saltelli_y(n, d, want["seed"].as_u64().unwrap(), true, ishigami_plus);
    let got = sobol(&y, d, true, &boot(2, 1)).unwrap();
    assert_salib("sobol_large", &got, d);
}

#[test]
fn morris_matches_salib() {
    let x = f64s(include_bytes!("testdata/morris_x.f64"));
    let y = f64s(include_bytes!("testdata/morris_y.f64"));
    let want = reference("morris_ishigami");
    let got = morris(
        &x,
        &y,
        3,
        want["delta"].as_f64().unwrap(),
        &Bootstrap::default(),
    )
    .unwrap();
    assert_close("mu", &got.mu, &floats(&want["mu"]), TOL);
    assert_close("mu_star", &got.mu_star, &floats(&want["mu_star"]), TOL);
    assert_close("sigma", &got.sigma, &floats(&want["sigma"]), TOL);
    // On 4 levels every step of x2 moves sin²(x2) between 0 and 3/4: |ee| is
    // the same in every trajectory, and so is its bootstrap mean (to rounding).
    let conf = &got.mu_star_conf;
    assert!(
        conf[0] > 0.1 && conf[1] < 1e-12 && conf[2] > 0.1,
        "{conf:?}"
    );
}

#[test]
fn sobol_of_a_linear_model_is_analytic() {
    let d = LINEAR.len();
    let y = saltelli_y(1 << 15, d, 3, true, linear);
    let got = sobol(&y, d, true, &boot(20, 1)).unwrap();
    let total: f64 = LINEAR.iter().map(|a| a * a).sum();
    let want: Vec<f64> = LINEAR.iter().map(|a| a * a / total).collect();
    assert_close("S1", &got.s1, &want, 0.02);
    assert_close("ST", &got.st, &want, 0.02);
    let s2 = got.s2.unwrap();
    for j in 0..d {
        for k in j + 1..d {
            assert!(
                s2[j * d + k].abs() < 0.02,
                "S2[{j}][{k}] = {}",
                s2[j * d + k]
            );
        }
    }
}

#[test]
fn morris_of_a_linear_model_is_exact() {
    let d = LINEAR.len();
    let x = morris_design(200, d, 5);
    let y = outputs(&x, d, linear);
    let got = morris(&x, &y, d, 2.0 / 3.0, &boot(20, 1)).unwrap();
    let abs: Vec<f64> = LINEAR.iter().map(|a| a.abs()).collect();
    assert_close("mu", &got.mu, &LINEAR, 1e-12);
    assert_close("mu_star", &got.mu_star, &abs, 1e-12);
    assert_close("sigma", &got.sigma, &[0.0; 4], 1e-12);
    assert_close("mu_star_conf", &got.mu_star_conf, &[0.0; 4], 1e-12);
}

/// Every value's bits, NaN included, for exact comparison.
fn sobol_bits(s: &SobolIndices) -> Vec<u64> {
    [&s.s1, &s.s1_conf, &s.st, &s.st_conf]
        .into_iter()
        .chain(s.s2.as_ref())
        .chain(s.s2_conf.as_ref())
        .flatten()
        .map(|v| v.to_bits())
        .collect()
}

#[test]
fn bootstrap_is_deterministic_across_threads() {
    let y = saltelli_y(1 << 15, 4, 9, true, ishigami_plus);
    let pool = |threads| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
    };
    let run =
        |threads, seed| pool(threads).install(|| sobol(&y, 4, true, &boot(16, seed)).unwrap());
    let one = run(1, 7);
    assert_eq!(sobol_bits(&one), sobol_bits(&run(2, 7)));
    assert_eq!(sobol_bits(&one), sobol_bits(&run(3, 7)));
    assert_ne!(
        one.s1_conf,
        run(2, 8).s1_conf,
        "another seed, other intervals"
    );

    let x = morris_design(500, 4, 2);
    let ym = outputs(&x, 4, ishigami_plus);
    let run =
        |threads| pool(threads).install(|| morris(&x, &ym, 4, 2.0 / 3.0, &boot(16, 7)).unwrap());
    assert_eq!(run(1), run(2));
}

#[test]
fn sobol_intervals_are_positive_and_shrink_with_n() {
    let conf = |n| {
        let y = saltelli_y(n, 4, 4, true, ishigami_plus);
        let s = sobol(&y, 4, true, &boot(50, 3)).unwrap();
        let s2: Vec<f64> = s
            .s2_conf
            .unwrap()
            .into_iter()
            .filter(|v| !v.is_nan())
            .collect();
        [s.s1_conf, s.st_conf, s2].concat()
    };
    let (small, large) = (conf(1 << 9), conf(1 << 13));
    for (i, (s, l)) in small.iter().zip(&large).enumerate() {
        assert!(
            *l > 0.0 && l < &(s / 2.0),
            "interval {i}: {s} at 2^9, {l} at 2^13"
        );
    }
}

#[test]
fn morris_intervals_are_positive_and_shrink_with_n() {
    let conf = |t| {
        let x = morris_design(t, 4, 6);
        let y = outputs(&x, 4, ishigami_plus);
        morris(&x, &y, 4, 2.0 / 3.0, &boot(50, 3))
            .unwrap()
            .mu_star_conf
    };
    let (small, large) = (conf(64), conf(4096));
    for (i, (s, l)) in small.iter().zip(&large).enumerate() {
        assert!(
            *l > 0.0 && l < &(s / 2.0),
            "interval {i}: {s} at 64, {l} at 4096"
        );
    }
}

#[test]
fn constant_outputs_give_zeros_as_salib() {
    let got = sobol(&[2.5; 16], 3, true, &Bootstrap::default()).unwrap();
    assert!(
        sobol_bits(&got)
            .iter()
            .all(|&b| f64::from_bits(b) == 0.0 || f64::from_bits(b).is_nan()),
        "{got:?}"
    );
    assert_eq!(got.s2.unwrap()[1], 0.0);
}

#[test]
fn lengths_not_whole_blocks_are_refused() {
    let b = Bootstrap::default();
    assert_eq!(
        sobol(&[0.0; 17], 3, true, &b),
        Err(SensitivityError::Length { len: 17, block: 8 })
    );
    assert_eq!(
        sobol(&[0.0; 16], 3, false, &b),
        Err(SensitivityError::Length { len: 16, block: 5 })
    );
    assert_eq!(
        morris(&[0.0; 27], &[0.0; 9], 3, 0.5, &b),
        Err(SensitivityError::Length { len: 9, block: 4 })
    );
    assert_eq!(
        morris(&[0.0; 20], &[0.0; 8], 3, 0.5, &b),
        Err(SensitivityError::PointsShape {
            x_len: 20,
            points: 8,
            dims: 3
        })
    );
    assert_eq!(
        sobol(&[0.0; 4], 0, true, &b),
        Err(SensitivityError::NoDimensions)
    );
    assert_eq!(
        morris(&[], &[0.0; 4], 0, 0.5, &b),
        Err(SensitivityError::NoDimensions)
    );
}

#[test]
fn fewer_than_two_samples_are_refused() {
    let b = Bootstrap::default();
    for n in [0, 1] {
        assert_eq!(
            sobol(&vec![1.0; 8 * n], 3, true, &b),
            Err(SensitivityError::TooFewSamples { samples: n })
        );
    }
    let x = morris_design(1, 3, 1);
    assert_eq!(
        morris(&x, &[1.0; 4], 3, 2.0 / 3.0, &b),
        Err(SensitivityError::TooFewSamples { samples: 1 })
    );
}

#[test]
fn non_finite_values_are_counted_and_located() {
    let b = Bootstrap::default();
    let mut y = vec![1.0; 16];
    y[5] = f64::NAN;
    y[9] = f64::INFINITY;
    let err = sobol(&y, 3, true, &b).unwrap_err();
    assert_eq!(
        err,
        SensitivityError::NonFinite {
            input: "y",
            count: 2,
            first: 5
        }
    );
    assert_eq!(
        err.to_string(),
        "2 non-finite value(s) in y, the first at index 5"
    );

    let mut x = morris_design(2, 3, 1);
    let ym = outputs(&x, 3, linear);
    x[7] = f64::NEG_INFINITY;
    assert_eq!(
        morris(&x, &ym, 3, 2.0 / 3.0, &b),
        Err(SensitivityError::NonFinite {
            input: "x",
            count: 1,
            first: 7
        })
    );
}

#[test]
fn morris_steps_must_change_one_new_coordinate() {
    let b = Bootstrap::default();
    let y = [0.0; 6];
    // Two trajectories of 2 parameters; the second's step 1 changes both.
    let x = [
        0.0, 0.0, 1.0, 0.0, 1.0, 1.0, /* */ 0.0, 0.0, 0.0, 1.0, 1.0, 0.0,
    ];
    assert_eq!(
        morris(&x, &y, 2, 1.0, &b),
        Err(SensitivityError::MorrisStep {
            trajectory: 1,
            step: 1,
            changed: 2
        })
    );
    let x = [
        0.0, 0.0, 0.0, 0.0, 1.0, 0.0, /* */ 0.0, 0.0, 0.0, 1.0, 1.0, 1.0,
    ];
    assert_eq!(
        morris(&x, &y, 2, 1.0, &b),
        Err(SensitivityError::MorrisStep {
            trajectory: 0,
            step: 0,
            changed: 0
        })
    );
    let x = [
        0.0, 0.0, 1.0, 0.0, 0.0, 0.0, /* */ 0.0, 0.0, 0.0, 1.0, 1.0, 1.0,
    ];
    assert_eq!(
        morris(&x, &y, 2, 1.0, &b),
        Err(SensitivityError::MorrisRepeat {
            trajectory: 0,
            step: 1,
            coordinate: 0
        })
    );
    // Decreasing steps are fine: the sign of the change decides.
    let x = [
        1.0, 1.0, 0.0, 1.0, 0.0, 0.0, /* */ 0.0, 0.0, 0.0, 1.0, 1.0, 1.0,
    ];
    let ym = outputs(&x, 2, |p| 3.0 * p[0] - p[1]);
    let got = morris(&x, &ym, 2, 1.0, &b).unwrap();
    assert_close("mu", &got.mu, &[3.0, -1.0], 1e-15);
}
