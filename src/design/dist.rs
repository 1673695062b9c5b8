//! Distributions of sampled parameters, by inverse CDF.
//!
//! A design gives points of the unit cube; each coordinate becomes a
//! parameter value through [`Dist::quantile`], the inverse CDF. The standard
//! normal quantile Φ⁻¹ is Wichura's algorithm AS 241 (PPND16, about 1e-16
//! relative) polished by one Newton step; the CDF Φ is `libm::erfc` (Φ(x) = erfc(−x/√2)/2), accurate in
//! both tails.

/// A distribution of one sampled parameter: the inverse CDF maps a point of
/// the unit cube to a value.
///
/// The parameters are expected valid (the grid parser checks them): `min <
/// max` (positive for `LogUniform`), `sd > 0`, `sigma > 0`, `min <= mode <=
/// max`, and for `TruncNormal` finite bounds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Dist {
    /// Uniform on `[min, max]`.
    Uniform {
        /// Lower bound.
        min: f64,
        /// Upper bound.
        max: f64,
    },
    /// Log-uniform on `[min, max]` (`0 < min < max`): ln x is uniform.
    LogUniform {
        /// Lower bound, positive.
        min: f64,
        /// Upper bound.
        max: f64,
    },
    /// Normal with the given mean and standard deviation.
    Normal {
        /// Mean.
        mean: f64,
        /// Standard deviation, positive.
        sd: f64,
    },
    /// Log-normal: ln x is normal with mean `mu` and standard deviation
    /// `sigma`.
    LogNormal {
        /// Mean of ln x.
        mu: f64,
        /// Standard deviation of ln x, positive.
        sigma: f64,
    },
    /// The normal (`mean`, `sd`) conditioned on `[min, max]`.
    TruncNormal {
        /// Mean of the untruncated normal.
        mean: f64,
        /// Standard deviation of the untruncated normal, positive.
        sd: f64,
        /// Lower bound.
        min: f64,
        /// Upper bound.
        max: f64,
    },
    /// Triangular on `[min, max]` with its peak at `mode`.
    Triangular {
        /// Lower bound.
        min: f64,
        /// The mode, in `[min, max]`.
        mode: f64,
        /// Upper bound.
        max: f64,
    },
}

/// The smallest coordinate an unbounded distribution sees, 2⁻⁵³: a unit
/// coordinate of exactly 0 (or 1) maps to Φ⁻¹(2⁻⁵³) ≈ −8.21 (or +8.21)
/// instead of an infinity.
const U_MIN: f64 = 1.0 / (1u64 << 53) as f64;
/// The largest coordinate an unbounded distribution sees, 1 − 2⁻⁵³.
const U_MAX: f64 = 1.0 - U_MIN;

impl Dist {
    /// The inverse CDF at `u` in `[0, 1]`, accurate to a few ulps.
    ///
    /// Bounded distributions clamp the value into their support. The
    /// unbounded ones (normal, lognormal) first clamp `u` into
    /// `[2⁻⁵³, 1 − 2⁻⁵³]`, so that a coordinate of exactly 0 or 1 (the first
    /// point of an unscrambled Sobol' sequence, the edges of a Morris grid)
    /// gives a finite value, about ±8.21 standard deviations out.
    pub fn quantile(&self, u: f64) -> f64 {
        match *self {
            Dist::Uniform { min, max } => (min + u * (max - min)).clamp(min, max),
            Dist::LogUniform { min, max } => {
                if u <= 0.0 {
                    return min;
                }
                if u >= 1.0 {
                    return max;
                }
                let (a, b) = (min.ln(), max.ln());
                (a + u * (b - a)).exp().clamp(min, max)
            }
            Dist::Normal { mean, sd } => mean + sd * normal_quantile(u.clamp(U_MIN, U_MAX)),
            Dist::LogNormal { mu, sigma } => {
                (mu + sigma * normal_quantile(u.clamp(U_MIN, U_MAX))).exp()
            }
            Dist::TruncNormal { mean, sd, min, max } => {
                let (alpha, beta) = ((min - mean) / sd, (max - mean) / sd);
                let z = if alpha > 0.0 {
                    // Both bounds in the upper tail: solve the mirrored
                    // problem on [−β, −α], whose Φ values are small and
                    // exact, so nothing near 1 is subtracted.
                    let (pa, pb) = (normal_cdf(-beta), normal_cdf(-alpha));
                    -normal_quantile(pb - u * (pb - pa))
                } else {
                    let (pa, pb) = (normal_cdf(alpha), normal_cdf(beta));
                    normal_quantile(pa + u * (pb - pa))
                };
                let x = mean + sd * z;
                if x.is_nan() {
                    // No representable mass between the bounds (both beyond
                    // ~38 sd on one side): fall back to the interval itself.
                    return (min + u * (max - min)).clamp(min, max);
                }
                x.clamp(min, max)
            }
            Dist::Triangular { min, mode, max } => {
                let width = max - min;
                let c = (mode - min) / width;
                let x = if u < c {
                    min + (u * width * (mode - min)).sqrt()
                } else {
                    max - ((1.0 - u) * width * (max - mode)).sqrt()
                };
                x.clamp(min, max)
            }
        }
    }

    /// The cumulative distribution function at `x`.
    pub fn cdf(&self, x: f64) -> f64 {
        match *self {
            Dist::Uniform { min, max } => ((x - min) / (max - min)).clamp(0.0, 1.0),
            Dist::LogUniform { min, max } => {
                if x <= min {
                    0.0
                } else {
                    ((x.ln() - min.ln()) / (max.ln() - min.ln())).clamp(0.0, 1.0)
                }
            }
            Dist::Normal { mean, sd } => normal_cdf((x - mean) / sd),
            Dist::LogNormal { mu, sigma } => {
                if x <= 0.0 {
                    0.0
                } else {
                    normal_cdf((x.ln() - mu) / sigma)
                }
            }
            Dist::TruncNormal { mean, sd, min, max } => {
                if x <= min {
                    return 0.0;
                }
                if x >= max {
                    return 1.0;
                }
                let (alpha, beta, z) = ((min - mean) / sd, (max - mean) / sd, (x - mean) / sd);
                let f = if alpha > 0.0 {
                    let (pa, pb) = (normal_cdf(-beta), normal_cdf(-alpha));
                    (pb - normal_cdf(-z)) / (pb - pa)
                } else {
                    let (pa, pb) = (normal_cdf(alpha), normal_cdf(beta));
                    (normal_cdf(z) - pa) / (pb - pa)
                };
                if f.is_nan() {
                    (x - min) / (max - min)
                } else {
                    f.clamp(0.0, 1.0)
                }
            }
            Dist::Triangular { min, mode, max } => {
                if x <= min {
                    0.0
                } else if x >= max {
                    1.0
                } else if x <= mode {
                    (x - min) * (x - min) / ((max - min) * (mode - min))
                } else {
                    1.0 - (max - x) * (max - x) / ((max - min) * (max - mode))
                }
            }
        }
    }

    /// The support `(lo, hi)`; infinite for the normal, `(0, ∞)` for the
    /// lognormal.
    pub fn support(&self) -> (f64, f64) {
        match *self {
            Dist::Uniform { min, max }
            | Dist::LogUniform { min, max }
            | Dist::TruncNormal { min, max, .. }
            | Dist::Triangular { min, max, .. } => (min, max),
            Dist::Normal { .. } => (f64::NEG_INFINITY, f64::INFINITY),
            Dist::LogNormal { .. } => (0.0, f64::INFINITY),
        }
    }

    /// The distribution's name as grids spell it: `"uniform"`,
    /// `"loguniform"`, `"normal"`, `"lognormal"`, `"truncnormal"`,
    /// `"triangular"`.
    pub fn name(&self) -> &'static str {
        match self {
            Dist::Uniform { .. } => "uniform",
            Dist::LogUniform { .. } => "loguniform",
            Dist::Normal { .. } => "normal",
            Dist::LogNormal { .. } => "lognormal",
            Dist::TruncNormal { .. } => "truncnormal",
            Dist::Triangular { .. } => "triangular",
        }
    }
}

/// Standard normal CDF Φ(x) = erfc(−x/√2)/2 (`libm::erfc`, accurate in the
/// lower tail down to the underflow near x = −38).
pub fn normal_cdf(x: f64) -> f64 {
    0.5 * libm::erfc(-x * FRAC_1_SQRT_2)
}

/// 1/√2.
const FRAC_1_SQRT_2: f64 = std::f64::consts::FRAC_1_SQRT_2;
/// 1/√(2π).
const FRAC_1_SQRT_2PI: f64 = 0.398_942_280_401_432_7;

/// Evaluates the polynomial with coefficients `c` (constant term first) at
/// `x` by Horner's rule.
fn horner(c: &[f64; 8], x: f64) -> f64 {
    c.iter().rev().fold(0.0, |acc, &k| acc * x + k)
}

/// AS 241's central region, |p − 0.5| ≤ 0.425.
#[allow(clippy::excessive_precision)] // AS 241's published digits
const A: [f64; 8] = [
    3.3871328727963666080e0,
    1.3314166789178437745e2,
    1.9715909503065514427e3,
    1.3731693765509461125e4,
    4.5921953931549871457e4,
    6.7265770927008700853e4,
    3.3430575583588128105e4,
    2.5090809287301226727e3,
];
#[allow(clippy::excessive_precision)] // AS 241's published digits
const B: [f64; 8] = [
    1.0,
    4.2313330701600911252e1,
    6.8718700749205790830e2,
    5.3941960214247511077e3,
    2.1213794301586595867e4,
    3.9307895800092710610e4,
    2.8729085735721942674e4,
    5.2264952788528545610e3,
];
/// AS 241's intermediate tail, r = √(−ln min(p, 1−p)) ≤ 5.
#[allow(clippy::excessive_precision)] // AS 241's published digits
const C: [f64; 8] = [
    1.42343711074968357734e0,
    4.63033784615654529590e0,
    5.76949722146069140550e0,
    3.64784832476320460504e0,
    1.27045825245236838258e0,
    2.41780725177450611770e-1,
    2.27238449892691845833e-2,
    7.74545014278341407640e-4,
];
#[allow(clippy::excessive_precision)] // AS 241's published digits
const D: [f64; 8] = [
    1.0,
    2.05319162663775882187e0,
    1.67638483018380384940e0,
    6.89767334985100004550e-1,
    1.48103976427480074590e-1,
    1.51986665636164571966e-2,
    5.47593808499534494600e-4,
    1.05075007164441684324e-9,
];
/// AS 241's far tail, r > 5.
#[allow(clippy::excessive_precision)] // AS 241's published digits
const E: [f64; 8] = [
    6.65790464350110377720e0,
    5.46378491116411436990e0,
    1.78482653991729133580e0,
    2.96560571828504891230e-1,
    2.65321895265761230930e-2,
    1.24266094738807843860e-3,
    2.71155556874348757815e-5,
    2.01033439929228813265e-7,
];
#[allow(clippy::excessive_precision)] // AS 241's published digits
const F: [f64; 8] = [
    1.0,
    5.99832206555887937690e-1,
    1.36929880922735805310e-1,
    1.48753612908506148525e-2,
    7.86869131145613259100e-4,
    1.84631831751005468180e-5,
    1.42151175831644588870e-7,
    2.04426310338993978564e-15,
];

/// Standard normal quantile Φ⁻¹(p), by Wichura's AS 241 (PPND16, about
/// 1e-16 relative) and one Newton step on libm's `erf` (centre) or `erfc`
/// (tails), which halves the rounding error of evaluating AS 241's rational
/// functions in f64 (4.4 ulps at worst over 8000 sampled p against a
/// 60-digit reference, 2.6 after the step). −∞ at 0, +∞ at 1, NaN outside
/// `[0, 1]`. Public: the sensitivity bootstrap needs z = Φ⁻¹(0.5 + conf/2).
pub fn normal_quantile(p: f64) -> f64 {
    if !(0.0..=1.0).contains(&p) {
        return f64::NAN;
    }
    let q = p - 0.5;
    if q.abs() <= 0.425 {
        let r = 0.180625 - q * q;
        let z = q * horner(&A, r) / horner(&B, r);
        // One Newton step on Φ(z) − 1/2 = erf(z/√2)/2 = q, exact near the
        // centre (q is exact).
        return z - (0.5 * libm::erf(z * FRAC_1_SQRT_2) - q) / density(z);
    }
    // 1 − p is exact for p ≥ 0.5 (Sterbenz).
    let tail = if q < 0.0 { p } else { 1.0 - p };
    if tail == 0.0 {
        return if q < 0.0 {
            f64::NEG_INFINITY
        } else {
            f64::INFINITY
        };
    }
    let r = (-tail.ln()).sqrt();
    let z = if r <= 5.0 {
        let r = r - 1.6;
        horner(&C, r) / horner(&D, r)
    } else {
        let r = r - 5.0;
        horner(&E, r) / horner(&F, r)
    };
    // z ≥ 0 with Φ(−z) = tail; refined on the tail's side, where erfc is
    // accurate, unless the tail is near underflow.
    let z = if tail >= 1e-300 {
        z + (0.5 * libm::erfc(z * FRAC_1_SQRT_2) - tail) / density(z)
    } else {
        z
    };
    if q < 0.0 { -z } else { z }
}

/// The standard normal density φ(z).
fn density(z: f64) -> f64 {
    (-0.5 * z * z).exp() * FRAC_1_SQRT_2PI
}
