//! The roots of real polynomials of degree 4 and 5 without a QR iteration:
//! Ferrari's quartic (through the largest root of its resolvent cubic), and
//! for a quintic one real root by safeguarded Newton and Ferrari on the
//! deflated quartic. Every root is then polished by Newton on the original
//! polynomial (real roots in real arithmetic, so they stay exactly real).
//!
//! These are approximations for the peak search, at a fraction of the cost of
//! the companion matrix's QR for the 2-mass chains: their use is safe
//! because the search either proves from them (Smith's disks,
//! [`super::poly::certified_positive_roots`]) that every stationary point was
//! found, or falls back to the QR roots. A closed form that loses accuracy
//! (close roots, a large spread of magnitudes) only costs that fallback.

use super::poly::quadratic;

/// The roots of p (low order first, degree 4 or 5, p[d] ≠ 0) into re[..d],
/// im[..d], complex pairs as (re, +im), (re, −im) and real roots with im = 0
/// exactly. False when the degree is another or a value is not finite.
pub(crate) fn roots(p: &[f64], re: &mut [f64], im: &mut [f64]) -> bool {
    let d = p.len() - 1;
    let lead = p[d];
    if !(d == 4 || d == 5) || lead == 0.0 || !p.iter().all(|x| x.is_finite()) {
        return false;
    }
    // Monic, low order first.
    let mut q = [0.0; 6];
    for k in 0..=d {
        q[k] = p[k] / lead;
    }
    let quartic_of = if d == 5 {
        let Some(x0) = real_root_of_quintic(&q) else {
            return false;
        };
        (re[4], im[4]) = (x0, 0.0);
        // Deflate: q(x) = (x − x0) r(x), r monic of degree 4.
        let mut r = [0.0; 5];
        r[4] = 1.0;
        for k in (0..4).rev() {
            r[k] = q[k + 1] + x0 * r[k + 1];
        }
        r
    } else {
        [q[0], q[1], q[2], q[3], 1.0]
    };
    ferrari(&quartic_of, re, im);
    for i in 0..d {
        polish(&q[..=d], &mut re[i], &mut im[i]);
    }
    re[..d].iter().chain(&im[..d]).all(|x| x.is_finite())
}

/// The value and derivative of the monic q at x (Horner).
fn eval(q: &[f64], x: f64) -> (f64, f64) {
    let (mut v, mut dv) = (0.0, 0.0);
    for &c in q.iter().rev() {
        dv = dv * x + v;
        v = v * x + c;
    }
    (v, dv)
}

/// A real root of the monic quintic q: Newton kept inside a sign-changing
/// bracket [−R, R] (Cauchy's bound), bisecting where a step would leave it.
fn real_root_of_quintic(q: &[f64]) -> Option<f64> {
    let bound = 1.0 + q[..5].iter().fold(0.0f64, |m, c| m.max(c.abs()));
    let (mut lo, mut hi) = (-bound, bound); // q(lo) < 0 < q(hi)
    let mut x = 0.0;
    for _ in 0..200 {
        let (v, dv) = eval(q, x);
        if v == 0.0 {
            return Some(x);
        }
        if v < 0.0 {
            lo = x;
        } else {
            hi = x;
        }
        let newton = x - v / dv;
        let next = if newton > lo && newton < hi {
            newton
        } else {
            0.5 * (lo + hi)
        };
        if (next - x).abs() <= 4.0 * f64::EPSILON * x.abs() || hi - lo <= f64::EPSILON * x.abs() {
            return Some(next);
        }
        x = next;
    }
    None
}

/// The four roots of the monic quartic x⁴ + b x³ + c x² + d x + e
/// (r = [e, d, c, b, 1]) by Ferrari: with x = y − b/4, the depressed
/// y⁴ + P y² + Q y + R is (y² + P/2 + m)² − 2m (y − Q/(4m))² for a root m > 0
/// of the resolvent 8m³ + 8P m² + (2P² − 8R) m − Q², so it factors into
/// y² ± sqrt(2m) y + P/2 + m ∓ Q/(2 sqrt(2m)). Q = 0 is a quadratic in y².
fn ferrari(r: &[f64; 5], re: &mut [f64], im: &mut [f64]) {
    let (e, d, c, b) = (r[0], r[1], r[2], r[3]);
    let shift = -b / 4.0;
    let b2 = b * b;
    let p = c - 3.0 * b2 / 8.0;
    let q = d - b * c / 2.0 + b2 * b / 8.0;
    let rr = e - b * d / 4.0 + b2 * c / 16.0 - 3.0 * b2 * b2 / 256.0;
    let m = largest_real_root_of_cubic(p, p * p / 4.0 - rr, -q * q / 8.0);
    if m > 0.0 && q != 0.0 {
        let s = (2.0 * m).sqrt();
        let t = q / (2.0 * s);
        quadratic(1.0, s, p / 2.0 + m - t, &mut re[0..2], &mut im[0..2]);
        quadratic(1.0, -s, p / 2.0 + m + t, &mut re[2..4], &mut im[2..4]);
    } else {
        // y⁴ + P y² + R: y² = z for the roots z of z² + P z + R.
        let (mut zr, mut zi) = ([0.0; 2], [0.0; 2]);
        quadratic(1.0, p, rr, &mut zr, &mut zi);
        for k in 0..2 {
            let (sr, si) = complex_sqrt(zr[k], zi[k]);
            (re[2 * k], im[2 * k]) = (sr, si);
            (re[2 * k + 1], im[2 * k + 1]) = (-sr, -si);
        }
    }
    for x in &mut re[..4] {
        *x += shift;
    }
}

/// The principal square root of x + i y.
fn complex_sqrt(x: f64, y: f64) -> (f64, f64) {
    let r = (x * x + y * y).sqrt();
    let a = (0.5 * (r + x.abs())).sqrt();
    if a == 0.0 {
        return (0.0, 0.0);
    }
    if x >= 0.0 {
        (a, y / (2.0 * a))
    } else {
        (y.abs() / (2.0 * a), if y >= 0.0 { a } else { -a })
    }
}

/// The largest real root of m³ + a m² + b m + c (by Cardano or the
/// trigonometric form), polished by two Newton steps.
fn largest_real_root_of_cubic(a: f64, b: f64, c: f64) -> f64 {
    let p = b - a * a / 3.0;
    let q = 2.0 * a * a * a / 27.0 - a * b / 3.0 + c;
    let disc = (q / 2.0) * (q / 2.0) + (p / 3.0) * (p / 3.0) * (p / 3.0);
    let t = if disc > 0.0 {
        let u = (-q / 2.0 - if q >= 0.0 { 1.0 } else { -1.0 } * disc.sqrt()).cbrt();
        if u == 0.0 { 0.0 } else { u - p / (3.0 * u) }
    } else if p < 0.0 {
        let k = 2.0 * (-p / 3.0).sqrt();
        let cos = (3.0 * q / (p * k)).clamp(-1.0, 1.0);
        k * (cos.acos() / 3.0).cos()
    } else {
        0.0
    };
    let mut m = t - a / 3.0;
    for _ in 0..2 {
        let v = ((m + a) * m + b) * m + c;
        let dv = (3.0 * m + 2.0 * a) * m + b;
        if dv != 0.0 {
            m -= v / dv;
        }
    }
    m
}

/// Newton steps on the monic q from (re, im), kept while |q| decreases; a
/// real root stays real.
fn polish(q: &[f64], re: &mut f64, im: &mut f64) {
    let value = |x: f64, y: f64| {
        // q and q' at x + i y.
        let (mut vr, mut vi, mut dr, mut di) = (0.0, 0.0, 0.0, 0.0);
        for &c in q.iter().rev() {
            (dr, di) = (dr * x - di * y + vr, dr * y + di * x + vi);
            (vr, vi) = (vr * x - vi * y + c, vr * y + vi * x);
        }
        (vr, vi, dr, di)
    };
    let (mut vr, mut vi, mut dr, mut di) = value(*re, *im);
    for _ in 0..4 {
        let den = dr * dr + di * di;
        if !(den > 0.0) {
            return;
        }
        // step = v / v'
        let (sr, si) = ((vr * dr + vi * di) / den, (vi * dr - vr * di) / den);
        let (x, y) = (*re - sr, if *im == 0.0 { 0.0 } else { *im - si });
        let next = value(x, y);
        if !(next.0.hypot(next.1) < vr.hypot(vi)) {
            return;
        }
        (*re, *im) = (x, y);
        (vr, vi, dr, di) = next;
    }
}
