//! Tests of the designs and distributions: against scipy's reference values
//! (embedded, with the Python that computed them), the designs' defining
//! properties (strata, nets, Saltelli's and Morris's structure), and the
//! fast path against the per-index one, bit for bit.

use super::*;

/// A design of N points with the given kind, seed and D.
fn design(kind: DesignKind, samples: u64, seed: u64, dims: usize) -> Design {
    Design {
        kind,
        samples,
        seed,
        dims,
    }
}

/// Every point of `d`, row-major, through `unit_point`.
fn all_points(d: &Design) -> Vec<f64> {
    let n = d.points().unwrap();
    let mut out = vec![0.0; n as usize * d.dims];
    for (i, row) in out.chunks_exact_mut(d.dims).enumerate() {
        d.unit_point(i as u64, row);
    }
    out
}

/// The distance in ulps between two finite floats of the same sign.
fn ulps(a: f64, b: f64) -> u64 {
    if a == b {
        return 0;
    }
    assert_eq!(a.is_sign_negative(), b.is_sign_negative(), "{a} vs {b}");
    (a.abs().to_bits() as i64 - b.abs().to_bits() as i64).unsigned_abs()
}

// Computed with scipy 1.17.1 in a venv:
//
//     from scipy.special import ndtri
//     ps = [1e-300, 1e-20, 1e-10, 1e-5, 0.001, 0.025, 0.1, 0.3, 0.425, 0.5, 0.575,
//           0.7, 0.9, 0.975, 0.999, 1-1e-10, 2**-53, 1-2**-53]
//     for p in ps: print(f"({float(p)!r}, {float(ndtri(p))!r}),")
const NDTRI: [(f64, f64); 18] = [
    (1e-300, -37.0470962993612),
    (1e-20, -9.262340089798409),
    (1e-10, -6.361340902404056),
    (1e-05, -4.264890793922825),
    (0.001, -3.090232306167813),
    (0.025, -1.9599639845400545),
    (0.1, -1.2815515655446004),
    (0.3, -0.5244005127080409),
    (0.425, -0.18911842627279252),
    (0.5, 0.0),
    (0.575, 0.18911842627279238),
    (0.7, 0.5244005127080407),
    (0.9, 1.2815515655446004),
    (0.975, 1.959963984540054),
    (0.999, 3.090232306167813),
    (0.9999999999, 6.361340889697422),
    (1.1102230246251565e-16, -8.209536151601387),
    (0.9999999999999999, 8.209536151601387),
];

#[test]
fn normal_quantile_matches_scipy_ndtri() {
    for (p, z) in NDTRI {
        let got = normal_quantile(p);
        assert!(ulps(got, z) <= 2, "Φ⁻¹({p}) = {got}, scipy {z}");
    }
    assert_eq!(normal_quantile(0.0), f64::NEG_INFINITY);
    assert_eq!(normal_quantile(1.0), f64::INFINITY);
    assert!(normal_quantile(1.5).is_nan() && normal_quantile(-0.1).is_nan());
    // Φ at a few points: Φ(0) = 1/2, Φ(−1.959963984540054) = 0.025 (scipy's
    // ndtr), and the far lower tail keeps its relative accuracy.
    assert_eq!(normal_cdf(0.0), 0.5);
    assert!((normal_cdf(-1.959963984540054) - 0.025).abs() < 1e-17);
    assert!((normal_cdf(-37.0470962993612) / 1e-300 - 1.0).abs() < 1e-12);
}

/// One of each distribution, with parameters away from the trivial.
fn dists() -> Vec<Dist> {
    vec![
        Dist::Uniform {
            min: -2.0,
            max: 3.0,
        },
        Dist::LogUniform {
            min: 1e-3,
            max: 1e2,
        },
        Dist::Normal { mean: 1.5, sd: 0.3 },
        Dist::LogNormal {
            mu: -0.5,
            sigma: 0.8,
        },
        Dist::TruncNormal {
            mean: 1.0,
            sd: 2.0,
            min: -0.5,
            max: 4.0,
        },
        // Both bounds far in the upper tail: only the mirrored form is
        // accurate here (Φ(α) rounds to 1 − 6e-16).
        Dist::TruncNormal {
            mean: 0.0,
            sd: 1.0,
            min: 8.0,
            max: 9.0,
        },
        // And far in the lower tail.
        Dist::TruncNormal {
            mean: 0.0,
            sd: 1.0,
            min: -9.0,
            max: -8.0,
        },
        Dist::Triangular {
            min: 0.0,
            mode: 0.7,
            max: 2.0,
        },
        Dist::Triangular {
            min: 1.0,
            mode: 1.0,
            max: 2.0,
        },
    ]
}

#[test]
fn cdf_inverts_quantile() {
    for dist in dists() {
        for k in 1..1000 {
            let u = k as f64 / 1000.0;
            let x = dist.quantile(u);
            let back = dist.cdf(x);
            // 1e-14, or the CDF's change over 2 ulps of x where it is steep.
            let step = 2.0 * f64::EPSILON * x.abs();
            let slope = dist.cdf(x + step) - dist.cdf(x - step);
            let tol = 1e-14 + slope;
            assert!(
                (back - u).abs() < tol,
                "{dist:?}: cdf(quantile({u})) = {back}"
            );
            assert!(slope < 1e-13, "{dist:?}: slope {slope} at {x}");
        }
    }
}

/// The Kolmogorov–Smirnov statistic of `xs` against `cdf`.
fn ks_statistic(mut xs: Vec<f64>, cdf: impl Fn(f64) -> f64) -> f64 {
    xs.sort_by(f64::total_cmp);
    let n = xs.len() as f64;
    xs.iter()
        .enumerate()
        .map(|(i, &x)| {
            let f = cdf(x);
            (f - i as f64 / n).max((i + 1) as f64 / n - f)
        })
        .fold(0.0, f64::max)
}

#[test]
fn ks_every_distribution_against_its_cdf() {
    let n = 100_000;
    // α = 0.001: a correct sampler fails one seed in a thousand (seed 23,
    // whose uniforms alone give √n·D = 2.04, is one); over 2000 seeds of
    // 10⁴ uniforms the quartiles of √n·D were 0.66, 0.81, 1.00 (the
    // Kolmogorov distribution's 0.64, 0.83, 1.02) and 3 exceeded 1.95.
    let critical = 1.95 / (n as f64).sqrt();
    for (k, dist) in dists().into_iter().enumerate() {
        let d = design(DesignKind::Random, n, 100 + k as u64, 1);
        let xs: Vec<f64> = all_points(&d).iter().map(|&u| dist.quantile(u)).collect();
        let (lo, hi) = dist.support();
        assert!(xs.iter().all(|&x| (lo..=hi).contains(&x)), "{dist:?}");
        let ks = ks_statistic(xs, |x| dist.cdf(x));
        assert!(ks < critical, "{dist:?}: KS {ks} ≥ {critical}");
    }
    // The test has power: a normal with the wrong sd fails it.
    let d = design(DesignKind::Random, n, 3, 1);
    let wrong = Dist::Normal {
        mean: 0.0,
        sd: 1.05,
    };
    let xs: Vec<f64> = all_points(&d).iter().map(|&u| wrong.quantile(u)).collect();
    assert!(ks_statistic(xs, normal_cdf) > critical);
}

#[test]
fn distribution_edges_names_and_supports() {
    let normal = Dist::Normal { mean: 0.0, sd: 1.0 };
    let z = normal_quantile(1.0 / (1u64 << 53) as f64);
    assert_eq!(normal.quantile(0.0), z);
    assert_eq!(normal.quantile(1.0), -z);
    let lognormal = Dist::LogNormal {
        mu: 0.0,
        sigma: 1.0,
    };
    assert!(lognormal.quantile(0.0) > 0.0 && lognormal.quantile(1.0).is_finite());
    assert_eq!(lognormal.quantile(0.5), 1.0);
    assert_eq!(lognormal.support(), (0.0, f64::INFINITY));
    assert_eq!(normal.support(), (f64::NEG_INFINITY, f64::INFINITY));
    let uniform = Dist::Uniform { min: 0.1, max: 0.7 };
    assert_eq!((uniform.quantile(0.0), uniform.quantile(1.0)), (0.1, 0.7));
    let lu = Dist::LogUniform {
        min: 0.1,
        max: 10.0,
    };
    assert_eq!((lu.quantile(0.0), lu.quantile(1.0)), (0.1, 10.0));
    assert!((lu.quantile(0.5) - 1.0).abs() < 1e-15);
    let tri = Dist::Triangular {
        min: 0.0,
        mode: 1.0,
        max: 2.0,
    };
    assert_eq!(
        (tri.quantile(0.0), tri.quantile(0.5), tri.quantile(1.0)),
        (0.0, 1.0, 2.0)
    );
    let tn = Dist::TruncNormal {
        mean: 0.0,
        sd: 1.0,
        min: 8.0,
        max: 9.0,
    };
    assert_eq!((tn.quantile(0.0), tn.quantile(1.0)), (8.0, 9.0));
    let names: Vec<_> = dists().iter().map(Dist::name).collect();
    assert_eq!(
        names,
        [
            "uniform",
            "loguniform",
            "normal",
            "lognormal",
            "truncnormal",
            "truncnormal",
            "truncnormal",
            "triangular",
            "triangular"
        ]
    );
}

#[test]
fn random_points_depend_on_seed_and_index_only() {
    let d = design(DesignKind::Random, 1000, 5, 3);
    let mut p = [0.0; 3];
    d.unit_point(10, &mut p);
    assert!(p.iter().all(|&u| u > 0.0 && u < 1.0));
    let mut q = [0.0; 3];
    design(DesignKind::Random, 1 << 40, 5, 3).unit_point(10, &mut q);
    assert_eq!(p, q, "N does not enter");
    design(DesignKind::Random, 1000, 6, 3).unit_point(10, &mut q);
    assert!(p.iter().zip(&q).all(|(a, b)| a != b));
}

#[test]
fn lhs_hits_every_stratum_once() {
    for n in [1u64, 2, 7, 100, 1000, 4096] {
        let d = design(DesignKind::Lhs, n, 42, 5);
        let pts = all_points(&d);
        let mut perms = Vec::new();
        for dim in 0..5 {
            let mut seen = vec![false; n as usize];
            let mut perm = Vec::new();
            for row in pts.chunks_exact(5) {
                let u = row[dim];
                assert!(u > 0.0 && u < 1.0);
                let s = (u * n as f64).floor() as usize;
                assert!(!seen[s], "N = {n}, dim {dim}: stratum {s} twice");
                seen[s] = true;
                perm.push(s);
            }
            perms.push(perm);
        }
        if n >= 7 {
            for a in 0..5 {
                for b in 0..a {
                    assert_ne!(perms[a], perms[b], "N = {n}: dims {a} and {b} alike");
                }
            }
            assert_ne!(
                perms[0],
                (0..n as usize).collect::<Vec<_>>(),
                "not the identity"
            );
        }
        let mut fast = vec![0.0; pts.len()];
        d.unit_points(0, &mut fast);
        assert_eq!(fast, pts, "N = {n}");
    }
    // The largest N: strata of width 2⁻³², still each point in its own.
    let d = design(DesignKind::Lhs, 1 << 32, 1, 2);
    let mut p = [0.0; 2];
    for i in [0, 1, (1 << 32) - 1] {
        d.unit_point(i, &mut p);
        assert!(p.iter().all(|&u| u > 0.0 && u < 1.0));
    }
}

// Computed with scipy 1.17.1 in a venv:
//
//     from scipy.stats import qmc
//     pts = qmc.Sobol(10, scramble=False).random(64)
//     for p in pts: print("[" + ", ".join(repr(float(x)) for x in p) + "],")
//     for idx in [1000, 4095, 65537]:
//         e = qmc.Sobol(10, scramble=False); e.fast_forward(idx)
//         print(f"({idx}, [" + ", ".join(repr(float(x)) for x in e.random(1)[0]) + "]),")
const SOBOL_FIRST_64: [[f64; 10]; 64] = [
    [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5],
    [0.75, 0.25, 0.25, 0.25, 0.75, 0.75, 0.25, 0.75, 0.75, 0.75],
    [0.25, 0.75, 0.75, 0.75, 0.25, 0.25, 0.75, 0.25, 0.25, 0.25],
    [
        0.375, 0.375, 0.625, 0.875, 0.375, 0.125, 0.375, 0.875, 0.875, 0.625,
    ],
    [
        0.875, 0.875, 0.125, 0.375, 0.875, 0.625, 0.875, 0.375, 0.375, 0.125,
    ],
    [
        0.625, 0.125, 0.875, 0.625, 0.625, 0.875, 0.125, 0.125, 0.125, 0.375,
    ],
    [
        0.125, 0.625, 0.375, 0.125, 0.125, 0.375, 0.625, 0.625, 0.625, 0.875,
    ],
    [
        0.1875, 0.3125, 0.9375, 0.4375, 0.5625, 0.3125, 0.4375, 0.9375, 0.9375, 0.3125,
    ],
    [
        0.6875, 0.8125, 0.4375, 0.9375, 0.0625, 0.8125, 0.9375, 0.4375, 0.4375, 0.8125,
    ],
    [
        0.9375, 0.0625, 0.6875, 0.1875, 0.3125, 0.5625, 0.1875, 0.1875, 0.1875, 0.5625,
    ],
    [
        0.4375, 0.5625, 0.1875, 0.6875, 0.8125, 0.0625, 0.6875, 0.6875, 0.6875, 0.0625,
    ],
    [
        0.3125, 0.1875, 0.3125, 0.5625, 0.9375, 0.4375, 0.0625, 0.0625, 0.0625, 0.9375,
    ],
    [
        0.8125, 0.6875, 0.8125, 0.0625, 0.4375, 0.9375, 0.5625, 0.5625, 0.5625, 0.4375,
    ],
    [
        0.5625, 0.4375, 0.0625, 0.8125, 0.1875, 0.6875, 0.3125, 0.8125, 0.8125, 0.1875,
    ],
    [
        0.0625, 0.9375, 0.5625, 0.3125, 0.6875, 0.1875, 0.8125, 0.3125, 0.3125, 0.6875,
    ],
    [
        0.09375, 0.46875, 0.46875, 0.65625, 0.28125, 0.96875, 0.53125, 0.84375, 0.46875, 0.15625,
    ],
    [
        0.59375, 0.96875, 0.96875, 0.15625, 0.78125, 0.46875, 0.03125, 0.34375, 0.96875, 0.65625,
    ],
    [
        0.84375, 0.21875, 0.21875, 0.90625, 0.53125, 0.21875, 0.78125, 0.09375, 0.71875, 0.90625,
    ],
    [
        0.34375, 0.71875, 0.71875, 0.40625, 0.03125, 0.71875, 0.28125, 0.59375, 0.21875, 0.40625,
    ],
    [
        0.46875, 0.09375, 0.84375, 0.28125, 0.15625, 0.84375, 0.90625, 0.21875, 0.59375, 0.53125,
    ],
    [
        0.96875, 0.59375, 0.34375, 0.78125, 0.65625, 0.34375, 0.40625, 0.71875, 0.09375, 0.03125,
    ],
    [
        0.71875, 0.34375, 0.59375, 0.03125, 0.90625, 0.09375, 0.65625, 0.96875, 0.34375, 0.28125,
    ],
    [
        0.21875, 0.84375, 0.09375, 0.53125, 0.40625, 0.59375, 0.15625, 0.46875, 0.84375, 0.78125,
    ],
    [
        0.15625, 0.15625, 0.53125, 0.84375, 0.84375, 0.65625, 0.96875, 0.15625, 0.53125, 0.46875,
    ],
    [
        0.65625, 0.65625, 0.03125, 0.34375, 0.34375, 0.15625, 0.46875, 0.65625, 0.03125, 0.96875,
    ],
    [
        0.90625, 0.40625, 0.78125, 0.59375, 0.09375, 0.40625, 0.71875, 0.90625, 0.28125, 0.71875,
    ],
    [
        0.40625, 0.90625, 0.28125, 0.09375, 0.59375, 0.90625, 0.21875, 0.40625, 0.78125, 0.21875,
    ],
    [
        0.28125, 0.28125, 0.15625, 0.21875, 0.71875, 0.53125, 0.59375, 0.78125, 0.40625, 0.84375,
    ],
    [
        0.78125, 0.78125, 0.65625, 0.71875, 0.21875, 0.03125, 0.09375, 0.28125, 0.90625, 0.34375,
    ],
    [
        0.53125, 0.03125, 0.40625, 0.46875, 0.46875, 0.28125, 0.84375, 0.03125, 0.65625, 0.09375,
    ],
    [
        0.03125, 0.53125, 0.90625, 0.96875, 0.96875, 0.78125, 0.34375, 0.53125, 0.15625, 0.59375,
    ],
    [
        0.046875, 0.265625, 0.703125, 0.546875, 0.140625, 0.921875, 0.796875, 0.671875, 0.984375,
        0.046875,
    ],
    [
        0.546875, 0.765625, 0.203125, 0.046875, 0.640625, 0.421875, 0.296875, 0.171875, 0.484375,
        0.546875,
    ],
    [
        0.796875, 0.015625, 0.953125, 0.796875, 0.890625, 0.171875, 0.546875, 0.421875, 0.234375,
        0.796875,
    ],
    [
        0.296875, 0.515625, 0.453125, 0.296875, 0.390625, 0.671875, 0.046875, 0.921875, 0.734375,
        0.296875,
    ],
    [
        0.421875, 0.140625, 0.078125, 0.421875, 0.265625, 0.796875, 0.671875, 0.296875, 0.109375,
        0.671875,
    ],
    [
        0.921875, 0.640625, 0.578125, 0.921875, 0.765625, 0.296875, 0.171875, 0.796875, 0.609375,
        0.171875,
    ],
    [
        0.671875, 0.390625, 0.328125, 0.171875, 0.515625, 0.046875, 0.921875, 0.546875, 0.859375,
        0.421875,
    ],
    [
        0.171875, 0.890625, 0.828125, 0.671875, 0.015625, 0.546875, 0.421875, 0.046875, 0.359375,
        0.921875,
    ],
    [
        0.234375, 0.078125, 0.265625, 0.984375, 0.703125, 0.734375, 0.734375, 0.359375, 0.046875,
        0.359375,
    ],
    [
        0.734375, 0.578125, 0.765625, 0.484375, 0.203125, 0.234375, 0.234375, 0.859375, 0.546875,
        0.859375,
    ],
    [
        0.984375, 0.328125, 0.015625, 0.734375, 0.453125, 0.484375, 0.984375, 0.609375, 0.796875,
        0.609375,
    ],
    [
        0.484375, 0.828125, 0.515625, 0.234375, 0.953125, 0.984375, 0.484375, 0.109375, 0.296875,
        0.109375,
    ],
    [
        0.359375, 0.453125, 0.890625, 0.109375, 0.828125, 0.609375, 0.859375, 0.734375, 0.921875,
        0.984375,
    ],
    [
        0.859375, 0.953125, 0.390625, 0.609375, 0.328125, 0.109375, 0.359375, 0.234375, 0.421875,
        0.484375,
    ],
    [
        0.609375, 0.203125, 0.640625, 0.359375, 0.078125, 0.359375, 0.609375, 0.484375, 0.171875,
        0.234375,
    ],
    [
        0.109375, 0.703125, 0.140625, 0.859375, 0.578125, 0.859375, 0.109375, 0.984375, 0.671875,
        0.734375,
    ],
    [
        0.078125, 0.234375, 0.796875, 0.140625, 0.421875, 0.078125, 0.265625, 0.453125, 0.515625,
        0.140625,
    ],
    [
        0.578125, 0.734375, 0.296875, 0.640625, 0.921875, 0.578125, 0.765625, 0.953125, 0.015625,
        0.640625,
    ],
    [
        0.828125, 0.484375, 0.546875, 0.390625, 0.671875, 0.828125, 0.015625, 0.703125, 0.265625,
        0.890625,
    ],
    [
        0.328125, 0.984375, 0.046875, 0.890625, 0.171875, 0.328125, 0.515625, 0.203125, 0.765625,
        0.390625,
    ],
    [
        0.453125, 0.359375, 0.421875, 0.765625, 0.046875, 0.203125, 0.140625, 0.578125, 0.390625,
        0.515625,
    ],
    [
        0.953125, 0.859375, 0.921875, 0.265625, 0.546875, 0.703125, 0.640625, 0.078125, 0.890625,
        0.015625,
    ],
    [
        0.703125, 0.109375, 0.171875, 0.515625, 0.796875, 0.953125, 0.390625, 0.328125, 0.640625,
        0.265625,
    ],
    [
        0.203125, 0.609375, 0.671875, 0.015625, 0.296875, 0.453125, 0.890625, 0.828125, 0.140625,
        0.765625,
    ],
    [
        0.140625, 0.421875, 0.234375, 0.328125, 0.984375, 0.265625, 0.203125, 0.515625, 0.453125,
        0.453125,
    ],
    [
        0.640625, 0.921875, 0.734375, 0.828125, 0.484375, 0.765625, 0.703125, 0.015625, 0.953125,
        0.953125,
    ],
    [
        0.890625, 0.171875, 0.484375, 0.078125, 0.234375, 0.515625, 0.453125, 0.265625, 0.703125,
        0.703125,
    ],
    [
        0.390625, 0.671875, 0.984375, 0.578125, 0.734375, 0.015625, 0.953125, 0.765625, 0.203125,
        0.203125,
    ],
    [
        0.265625, 0.046875, 0.609375, 0.703125, 0.609375, 0.390625, 0.328125, 0.390625, 0.578125,
        0.828125,
    ],
    [
        0.765625, 0.546875, 0.109375, 0.203125, 0.109375, 0.890625, 0.828125, 0.890625, 0.078125,
        0.328125,
    ],
    [
        0.515625, 0.296875, 0.859375, 0.953125, 0.359375, 0.640625, 0.078125, 0.640625, 0.328125,
        0.078125,
    ],
    [
        0.015625, 0.796875, 0.359375, 0.453125, 0.859375, 0.140625, 0.578125, 0.140625, 0.828125,
        0.578125,
    ],
];
const SOBOL_AT: [(u64, [f64; 10]); 3] = [
    (
        1000,
        [
            0.2197265625,
            0.0966796875,
            0.5185546875,
            0.6767578125,
            0.2802734375,
            0.9072265625,
            0.0458984375,
            0.8994140625,
            0.5009765625,
            0.0693359375,
        ],
    ),
    (
        4095,
        [
            0.000244140625,
            0.941162109375,
            0.334228515625,
            0.901611328125,
            0.940185546875,
            0.078857421875,
            0.949462890625,
            0.390869140625,
            0.191650390625,
            0.246337890625,
        ],
    ),
    (
        65537,
        [
            0.5000228881835938,
            0.9999923706054688,
            0.9720077514648438,
            0.38883209228515625,
            0.8837356567382812,
            0.26457977294921875,
            0.7582931518554688,
            0.12667083740234375,
            0.5921554565429688,
            0.6398849487304688,
        ],
    ),
];

#[test]
fn plain_sobol_matches_scipy() {
    let d = design(DesignKind::Sobol { scramble: false }, 1 << 20, 0, 10);
    let mut p = [0.0; 10];
    for (i, want) in SOBOL_FIRST_64.iter().enumerate() {
        d.unit_point(i as u64, &mut p);
        for (a, b) in p.iter().zip(want) {
            assert!((a - b).abs() <= 1e-15, "point {i}: {p:?} vs {want:?}");
        }
    }
    let mut run = vec![0.0; 640];
    d.unit_points(0, &mut run);
    assert_eq!(run, SOBOL_FIRST_64.concat());
    for (i, want) in SOBOL_AT {
        d.unit_point(i, &mut p);
        for (a, b) in p.iter().zip(&want) {
            assert!((a - b).abs() <= 1e-15, "point {i}: {p:?} vs {want:?}");
        }
    }
}

/// The top `bits` bits of each coordinate of Sobol' points: the index of
/// the dyadic interval holding it.
fn cells(u: f64, bits: u32) -> usize {
    (u * f64::from(1u32 << bits)).floor() as usize
}

#[test]
fn scrambled_sobol_is_a_net_and_seeded() {
    let m = 10;
    let n = 1u64 << m;
    let d = design(DesignKind::Sobol { scramble: true }, n, 9, 4);
    let pts = all_points(&d);
    assert!(pts.iter().all(|&u| u > 0.0 && u < 1.0));
    for dim in 0..4 {
        let mut seen = vec![false; n as usize];
        for row in pts.chunks_exact(4) {
            let c = cells(row[dim], m);
            assert!(!seen[c], "dim {dim}: interval {c} twice");
            seen[c] = true;
        }
    }
    let mut boxes = vec![false; n as usize];
    for row in pts.chunks_exact(4) {
        let c = cells(row[0], m / 2) << (m / 2) | cells(row[1], m / 2);
        assert!(!boxes[c], "box {c} twice");
        boxes[c] = true;
    }
    // Scrambled differs from plain, and by seed.
    let plain = all_points(&design(DesignKind::Sobol { scramble: false }, n, 9, 4));
    let other = all_points(&design(DesignKind::Sobol { scramble: true }, n, 10, 4));
    let differ = |a: &[f64], b: &[f64]| a.iter().zip(b).filter(|(x, y)| x != y).count();
    assert!(differ(&pts, &plain) > pts.len() * 9 / 10);
    assert!(differ(&pts, &other) > pts.len() * 9 / 10);
    assert_eq!(pts, all_points(&d), "deterministic");
}

/// The fast path equals the per-index one, bit for bit, from several
/// starts and for odd lengths.
fn check_fast_path(d: &Design) {
    let points = d.points().unwrap();
    for start in [0u64, 1, 1023, 1025] {
        for len in [1u64, 3, 17, 64, 129] {
            if start + len > points {
                continue;
            }
            let mut fast = vec![0.0; (len as usize) * d.dims];
            d.unit_points(start, &mut fast);
            let mut one = vec![0.0; d.dims];
            for (k, row) in fast.chunks_exact(d.dims).enumerate() {
                d.unit_point(start + k as u64, &mut one);
                let (a, b): (Vec<u64>, Vec<u64>) = (
                    row.iter().map(|x| x.to_bits()).collect(),
                    one.iter().map(|x| x.to_bits()).collect(),
                );
                assert_eq!(a, b, "{d:?}: point {} from start {start}", start + k as u64);
            }
        }
    }
}

#[test]
fn unit_points_equals_unit_point() {
    let kinds = [
        DesignKind::Random,
        DesignKind::Lhs,
        DesignKind::Sobol { scramble: true },
        DesignKind::Sobol { scramble: false },
        DesignKind::Saltelli {
            second_order: true,
            scramble: true,
        },
        DesignKind::Saltelli {
            second_order: false,
            scramble: false,
        },
        DesignKind::Morris { levels: 4 },
        DesignKind::Morris { levels: 2 },
    ];
    for kind in kinds {
        for dims in [1, 3, 8] {
            check_fast_path(&design(kind, 2000, 7, dims));
        }
    }
    // All 128 dimensions of the table, near the end of a long sequence.
    let d = design(
        DesignKind::Sobol { scramble: true },
        1 << 32,
        1,
        MAX_SOBOL_DIMS,
    );
    let mut fast = vec![0.0; 5 * MAX_SOBOL_DIMS];
    d.unit_points((1 << 32) - 5, &mut fast);
    let mut one = vec![0.0; MAX_SOBOL_DIMS];
    d.unit_point((1 << 32) - 1, &mut one);
    assert_eq!(&fast[4 * MAX_SOBOL_DIMS..], &one[..]);
}

#[test]
fn saltelli_rows_in_salib_order() {
    let (n, dims) = (16u64, 3usize);
    for scramble in [true, false] {
        let base = all_points(&design(DesignKind::Sobol { scramble }, n, 11, 2 * dims));
        for second_order in [true, false] {
            let d = design(
                DesignKind::Saltelli {
                    second_order,
                    scramble,
                },
                n,
                11,
                dims,
            );
            let step = if second_order { 2 * dims + 2 } else { dims + 2 };
            assert_eq!(d.points(), Some(n * step as u64));
            let pts = all_points(&d);
            for (j, group) in pts.chunks_exact(step * dims).enumerate() {
                let b0 = &base[j * 2 * dims..(j + 1) * 2 * dims];
                let (a, b) = b0.split_at(dims);
                let rows: Vec<&[f64]> = group.chunks_exact(dims).collect();
                assert_eq!(rows[0], a, "A_{j}");
                assert_eq!(rows[step - 1], b, "B_{j}");
                for r in 1..=dims {
                    let mut ab = a.to_vec();
                    ab[r - 1] = b[r - 1];
                    assert_eq!(rows[r], &ab[..], "AB_{j}^{r}");
                    if second_order {
                        let mut ba = b.to_vec();
                        ba[r - 1] = a[r - 1];
                        assert_eq!(rows[dims + r], &ba[..], "BA_{j}^{r}");
                    }
                }
            }
        }
    }
}

#[test]
fn morris_trajectories_step_by_delta_on_the_grid() {
    for levels in [2u32, 4, 6, 10] {
        let (n, dims) = (50u64, 5usize);
        let d = design(DesignKind::Morris { levels }, n, 3, dims);
        assert_eq!(d.points(), Some(n * (dims as u64 + 1)));
        let delta = Design::morris_delta(levels);
        assert_eq!(delta, f64::from(levels) / (2.0 * f64::from(levels - 1)));
        let pts = all_points(&d);
        let top = f64::from(levels - 1);
        let (mut ups, mut downs, mut starts) = (0, 0, std::collections::BTreeSet::new());
        for traj in pts.chunks_exact((dims + 1) * dims) {
            let rows: Vec<&[f64]> = traj.chunks_exact(dims).collect();
            for &u in traj {
                assert!((0.0..=1.0).contains(&u));
                let l = u * top;
                assert!(
                    (l - l.round()).abs() < 1e-12,
                    "{u} off the {levels}-level grid"
                );
            }
            starts.extend(rows[0].iter().map(|u| u.to_bits()));
            let mut moved = vec![false; dims];
            for r in 1..=dims {
                let changed: Vec<usize> = (0..dims)
                    .filter(|&k| rows[r][k] != rows[r - 1][k])
                    .collect();
                assert_eq!(changed.len(), 1, "one coordinate per step");
                let k = changed[0];
                assert!(!moved[k], "dimension {k} moves twice");
                moved[k] = true;
                let diff = rows[r][k] - rows[r - 1][k];
                assert!(
                    (diff.abs() - delta).abs() < 1e-15,
                    "step {diff} vs Δ {delta}"
                );
                if diff > 0.0 { ups += 1 } else { downs += 1 }
            }
        }
        assert!(ups > 0 && downs > 0, "both directions");
        // Row 0 takes every level it may: x* or x* + Δ, x* on p/2 levels.
        if levels > 2 {
            assert!(starts.len() > levels as usize / 2);
        }
    }
    // The orders differ between trajectories.
    let d = design(DesignKind::Morris { levels: 4 }, 20, 1, 6);
    let pts = all_points(&d);
    let orders: std::collections::BTreeSet<Vec<usize>> = pts
        .chunks_exact(7 * 6)
        .map(|t| {
            let rows: Vec<&[f64]> = t.chunks_exact(6).collect();
            (1..=6)
                .map(|r| (0..6).find(|&k| rows[r][k] != rows[r - 1][k]).unwrap())
                .collect()
        })
        .collect();
    assert!(orders.len() > 10);
}

#[test]
fn designs_are_deterministic_and_seeded() {
    let kinds = [
        DesignKind::Random,
        DesignKind::Lhs,
        DesignKind::Sobol { scramble: true },
        DesignKind::Saltelli {
            second_order: true,
            scramble: true,
        },
        DesignKind::Morris { levels: 4 },
    ];
    for kind in kinds {
        let d = design(kind, 64, 123, 4);
        let a = all_points(&d);
        assert_eq!(a, all_points(&d), "{kind:?}");
        let mut tail = vec![0.0; a.len() - 40 * 4];
        d.unit_points(40, &mut tail);
        assert_eq!(&a[40 * 4..], &tail[..], "{kind:?}: independent of start");
        let other = all_points(&design(kind, 64, 124, 4));
        assert_ne!(a, other, "{kind:?}: the seed matters");
    }
}

#[test]
fn point_counts_and_limits() {
    let d = |kind, samples, dims| design(kind, samples, 0, dims);
    let salt = DesignKind::Saltelli {
        second_order: true,
        scramble: true,
    };
    let salt1 = DesignKind::Saltelli {
        second_order: false,
        scramble: true,
    };
    assert_eq!(d(DesignKind::Lhs, 10, 3).points(), Some(10));
    assert_eq!(d(salt, 10, 3).points(), Some(80));
    assert_eq!(d(salt1, 10, 3).points(), Some(50));
    assert_eq!(
        d(DesignKind::Morris { levels: 4 }, 10, 3).points(),
        Some(40)
    );
    assert_eq!(d(salt, u64::MAX / 4, 3).points(), None);
    assert_eq!(
        d(DesignKind::Morris { levels: 4 }, u64::MAX, 1).points(),
        None
    );
    assert_eq!(
        Design::max_samples(DesignKind::Sobol { scramble: true }, 128),
        1 << 32
    );
    assert_eq!(
        Design::max_samples(DesignKind::Sobol { scramble: true }, 129),
        0
    );
    assert_eq!(Design::max_samples(salt, 64), 1 << 32);
    assert_eq!(Design::max_samples(salt, 65), 0);
    assert_eq!(Design::max_samples(DesignKind::Lhs, 1000), 1 << 32);
    assert_eq!(Design::max_samples(DesignKind::Morris { levels: 5 }, 3), 0);
    assert_eq!(Design::max_samples(DesignKind::Morris { levels: 0 }, 3), 0);
    assert_eq!(
        Design::max_samples(DesignKind::Morris { levels: 4 }, 3),
        u64::MAX / 4
    );
    assert_eq!(Design::morris_delta(4), 2.0 / 3.0);
    assert_eq!(Design::morris_delta(2), 1.0);
}
