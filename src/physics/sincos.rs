//! `sin` and `cos` of one argument together, inlined, for the time-domain
//! searches.
//!
//! The closed forms of the time response need `sin` and `cos` of the same
//! argument at every evaluation, and the C library's `sin`, `cos` and
//! `sincos` are opaque calls that also save, set and restore the rounding
//! mode on every call. This is the FreeBSD (fdlibm) algorithm, shared by both
//! results: Cody and Waite's reduction by `pi/2` in three parts (exact
//! enough for every `|x| < 2^20 pi/2`, with the second and third parts only
//! when cancellation needs them), then the kernels `__kernel_sin` and
//! `__kernel_cos` on `[-pi/4, pi/4]` with the argument's tail. Each result is
//! within 1 ulp of the true value, as the C library's is; larger or
//! non-finite arguments are left to the C library. No FMA is assumed: the
//! kernels were designed for separate multiplies and adds.

/// `2/pi`.
const INV_PIO2: f64 = std::f64::consts::FRAC_2_PI;
/// The first 33 bits of `pi/2`: `n · PIO2_1` is exact for `|n| < 2^20`.
const PIO2_1: f64 = 1.570_796_326_734_125_6;
/// `pi/2 - PIO2_1`.
const PIO2_1T: f64 = 6.077_100_506_506_192e-11;
/// The next 33 bits of `pi/2`.
const PIO2_2: f64 = 6.077_100_506_303_966e-11;
/// `pi/2 - PIO2_1 - PIO2_2`.
const PIO2_2T: f64 = 2.022_266_248_795_950_6e-21;
/// The next 33 bits of `pi/2`.
const PIO2_3: f64 = 2.022_266_248_711_166_5e-21;
/// `pi/2 - PIO2_1 - PIO2_2 - PIO2_3`.
const PIO2_3T: f64 = 8.478_427_660_368_9e-32;
/// Arguments below this use the reduction above: `2^20 pi/2`.
const REDUCE_MAX: f64 = 1_647_099.344_849_586;
/// `1.5 · 2^52`: adding and subtracting it rounds to an integer (ties to
/// even) for magnitudes below `2^51`.
const TO_INT: f64 = 6_755_399_441_055_744.0;

const S1: f64 = -1.666_666_666_666_663_2e-1;
const S2: f64 = 8.333_333_333_322_49e-3;
const S3: f64 = -1.984_126_982_985_795e-4;
const S4: f64 = 2.755_731_370_707_006_8e-6;
const S5: f64 = -2.505_076_025_340_686_3e-8;
const S6: f64 = 1.589_690_995_211_55e-10;

const C1: f64 = 4.166_666_666_666_66e-2;
const C2: f64 = -1.388_888_888_887_411e-3;
const C3: f64 = 2.480_158_728_947_673e-5;
const C4: f64 = -2.755_731_435_139_066_3e-7;
const C5: f64 = 2.087_572_321_298_175e-9;
const C6: f64 = -1.135_964_755_778_819_5e-11;

/// `(sin x, cos x)`, as `f64::sin_cos(x)` (each within 1 ulp).
#[inline(always)]
#[must_use]
pub fn sin_cos(x: f64) -> (f64, f64) {
    if x.is_nan() || x.abs() >= REDUCE_MAX {
        return x.sin_cos();
    }
    let (n, y0, y1) = reduce(x);
    let (s, c) = (kernel_sin(y0, y1), kernel_cos(y0, y1));
    // The quadrant by selects and sign flips, not branches: n is as random
    // as the arguments.
    let odd = n & 1 != 0;
    let (sin, cos) = if odd { (c, s) } else { (s, c) };
    let flip =
        |v: f64, negative: i64| f64::from_bits(v.to_bits() ^ (((negative & 2) as u64) << 62));
    (flip(sin, n), flip(cos, n + 1))
}

/// `x = n pi/2 + y0 + y1` with `|y0 + y1| <= pi/4` (slightly more when `x`
/// is within rounding of an odd multiple of `pi/4`), `|y1| <= ulp(y0)/2`;
/// for `|x| < 2^20 pi/2` (fdlibm's `__ieee754_rem_pio2`, medium case).
#[inline]
fn reduce(x: f64) -> (i64, f64, f64) {
    let f = (x * INV_PIO2 + TO_INT) - TO_INT;
    let exponent = |v: f64| ((v.to_bits() >> 52) & 0x7ff) as i64;
    let j = exponent(x);
    let mut r = x - f * PIO2_1;
    // The first round is good to 85 bits.
    let mut w = f * PIO2_1T;
    let mut y0 = r - w;
    // One more round: subtract the next part of f pi/2 from r exactly,
    // carrying what rounding and the part's tail leave in w.
    let round = |r: f64, part: f64, tail: f64| {
        let w = f * part;
        let next = r - w;
        (next, f * tail - ((r - next) - w))
    };
    if j - exponent(y0) > 16 {
        // Cancellation took more than 16 bits: the second round, 118 bits.
        (r, w) = round(r, PIO2_2, PIO2_2T);
        y0 = r - w;
        if j - exponent(y0) > 49 {
            // The third round, 151 bits, covers every argument.
            (r, w) = round(r, PIO2_3, PIO2_3T);
            y0 = r - w;
        }
    }
    let y1 = (r - y0) - w;
    (f as i64, y0, y1)
}

/// `sin(x + y)` for `|x| <= pi/4`, `|y| <= ulp(x)/2` (fdlibm's `__kernel_sin`).
#[inline]
fn kernel_sin(x: f64, y: f64) -> f64 {
    let z = x * x;
    let w = z * z;
    let r = S2 + z * (S3 + z * S4) + z * w * (S5 + z * S6);
    let v = z * x;
    x - ((z * (0.5 * y - v * r) - y) - v * S1)
}

/// `cos(x + y)` for `|x| <= pi/4`, `|y| <= ulp(x)/2` (fdlibm's `__kernel_cos`).
#[inline]
fn kernel_cos(x: f64, y: f64) -> f64 {
    let z = x * x;
    let w = z * z;
    let r = z * (C1 + z * (C2 + z * C3)) + w * w * (C4 + z * (C5 + z * C6));
    let hz = 0.5 * z;
    let w = 1.0 - hz;
    w + (((1.0 - w) - hz) + (z * r - x * y))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Distance in units in the last place between two finite doubles.
    fn ulps(a: f64, b: f64) -> u64 {
        let key = |x: f64| {
            let bits = x.to_bits() as i64;
            if bits < 0 { i64::MIN - bits } else { bits }
        };
        key(a).abs_diff(key(b))
    }

    /// xorshift64*, seeded: the same arguments every run.
    fn next(state: &mut u64) -> f64 {
        *state ^= *state >> 12;
        *state ^= *state << 25;
        *state ^= *state >> 27;
        let u = state.wrapping_mul(0x2545_F491_4F6C_DD1D);
        (u >> 11) as f64 / (1u64 << 53) as f64
    }

    #[test]
    fn agrees_with_the_c_library_within_one_ulp_each() {
        // Both are within 1 ulp of the truth, so within 2 of each other; in
        // practice most agree exactly. Arguments of every magnitude up to the
        // reduction's limit, both signs, and right at multiples of pi/4 and
        // pi/2, where the reduction cancels and sin or cos is near 0.
        let mut state = 0x5EED_51C0_u64;
        let (mut exact, mut total) = (0u64, 0u64);
        let mut check = |x: f64| {
            let (s, c) = sin_cos(x);
            let (ls, lc) = x.sin_cos();
            assert!(ulps(s, ls) <= 2, "sin({x:e}) = {s:e}, C library {ls:e}");
            assert!(ulps(c, lc) <= 2, "cos({x:e}) = {c:e}, C library {lc:e}");
            exact += u64::from(s == ls) + u64::from(c == lc);
            total += 2;
        };
        for _ in 0..400_000 {
            let u = next(&mut state);
            let magnitude = 10f64.powf(-12.0 + 18.3 * next(&mut state));
            check(if u < 0.5 { magnitude } else { -magnitude });
        }
        for k in 1..200_000i64 {
            let x = k as f64 * std::f64::consts::FRAC_PI_4;
            for x in [x, f64::from_bits(x.to_bits() + 1), -x] {
                check(x);
            }
        }
        // 1e6 multiples of pi/2 (the cancelling ones), far up the range.
        for k in (0..1_000_000i64).step_by(997) {
            check(k as f64 * std::f64::consts::FRAC_PI_2);
        }
        for x in [0.0, -0.0, 1e-310, REDUCE_MAX * 0.999_999, 2e6, 1e300] {
            check(x);
        }
        // The fdlibm kernels round correctly almost always.
        assert!(exact * 100 > total * 90, "{exact} of {total} exact");
    }

    #[test]
    fn non_finite_arguments_give_nan() {
        for x in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            let (s, c) = sin_cos(x);
            assert!(s.is_nan() && c.is_nan());
        }
    }
}
