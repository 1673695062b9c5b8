//! The peak search's exclusion tests from an interval's end data alone: the
//! cubic Hermite interpolant `H` of `y` and `y'` at both ends, and the
//! remainder of its error from a bound of `|y''''|` on the interval.
//!
//! On `[t0, t1]`, `h = t1 - t0`, the error `e = y - H` vanishes with `e'` at
//! both ends. With `M4 >= |y''''|` on the interval, the remainder of
//! interpolation (a `C^n` function with `n` zeros `z_i`, counted with
//! multiplicity, is `g^(n)(eta) / n! · prod (t - z_i)` at every `t`) gives:
//!
//! * `|e| <= M4 (t - t0)² (t1 - t)² / 24 <= M4 h⁴ / 384`;
//! * `e'` vanishes at `t0`, `t1` and, by Rolle, at some `xi` between, and
//!   `(e')''' = y''''` (`H` is a cubic), so
//!   `|e'| <= M4 / 6 · |(t - t0)(t - xi)(t - t1)| <= 2 M4 h³ / 81` (the
//!   largest `u (1 - u) max(u, 1 - u)` on `[0, 1]` is `4/27`);
//! * `e''` vanishes once on each side of `xi`, so `|e''| <= M4 h² / 2`.
//!
//! The end data carry errors of at most `ey` (values) and `ev` (slopes),
//! which move `H` by at most `ey + ev h / 4`, `H'` by `3 ey / h + ev` and
//! `H''` by `12 ey / h² + 6 ev / h` (the sums of the absolute Hermite basis
//! functions and of their derivatives). So `H`, a cubic whose extrema are in
//! closed form, proves what `y` does on the whole interval without any value
//! inside it: the tests are those of the midpoint verdict (no stationary
//! point, below the peak, `y'` monotone), of fourth order in `h` where the
//! midpoint's are of second.

use super::SLACK;

use super::response::Verdict;

/// `y` and `y'` at both ends of an interval, `[y(t0), y'(t0), y(t1), y'(t1)]`,
/// each value known within `err[0]` and each slope within `err[1]`.
#[derive(Clone, Copy, Debug)]
pub(super) struct Ends {
    pub(super) data: [f64; 4],
    pub(super) err: [f64; 2],
}

/// What the end data of an interval of width `h`, with `m4 >= |y''''|` on
/// it, prove (see the module's documentation): [`Verdict::Drop`] when `y'`
/// has no zero in it, or when `|y|` stays at or below `peak`, or below
/// `floor`, on it; [`Verdict::Monotone`] when `y''` has no zero in it;
/// [`Verdict::Halve`] otherwise. The flag is true when the data's errors
/// outweigh the remainder, so that halving cannot make these tests pass.
#[inline(always)]
pub(super) fn end_verdict(h: f64, ends: &Ends, m4: f64, peak: f64, floor: f64) -> (Verdict, bool) {
    let [y0, v0, y1, v1] = ends.data;
    let [ey, ev] = ends.err;
    // H(t0 + u h) = y0 + w0 u + a2 u² + a3 u³.
    let (w0, w1) = (v0 * h, v1 * h);
    let a2 = 3.0 * (y1 - y0) - 2.0 * w0 - w1;
    let a3 = 2.0 * (y0 - y1) + w0 + w1;
    let e4 = m4 * (h * h) * (h * h);
    // Rounding of the coefficients and of their evaluations, with room.
    let slack = 8.0 * SLACK * (y0.abs() + w0.abs() + a2.abs() + a3.abs());
    let limited = 3.0 * ey > e4 * (2.0 / 81.0);
    if !(e4.is_finite() && slack.is_finite()) {
        return (Verdict::Halve, true);
    }
    // No zero of y': H' = (w0 + 2 a2 u + 3 a3 u²) / h keeps its sign, with
    // room for the errors, at both ends and at its vertex if inside.
    if (v0 < 0.0) == (v1 < 0.0) && v0 != 0.0 && v1 != 0.0 {
        let room = (e4 * (2.0 / 81.0) + 3.0 * ey + slack) / h + ev;
        if v0.abs().min(v1.abs()) > room {
            let clear = if a2 * a3 < 0.0 && a2.abs() < 3.0 * a3.abs() {
                let u = -a2 / (3.0 * a3);
                let dv = (w0 + u * (2.0 * a2 + 3.0 * a3 * u)) / h;
                (dv < 0.0) == (v0 < 0.0) && dv.abs() > room
            } else {
                true
            };
            if clear {
                return (Verdict::Drop, limited);
            }
        }
    }
    // |y| <= max |H| + room: its largest end value first, then its extrema
    // (the roots of H', by the stable quadratic formula) only if that passes.
    let room = e4 / 384.0 + ey + 0.25 * ev * h + slack;
    let below = |x: f64| x <= peak || x < floor;
    if below(y0.abs().max(y1.abs()) + room) {
        let at = |u: f64| {
            if u > 0.0 && u < 1.0 {
                (y0 + u * (w0 + u * (a2 + u * a3))).abs()
            } else {
                0.0
            }
        };
        let disc = a2 * a2 - 3.0 * w0 * a3;
        let inner = if disc >= 0.0 {
            let q = -(a2 + disc.sqrt().copysign(a2));
            let first = if a3 != 0.0 { at(q / (3.0 * a3)) } else { 0.0 };
            let second = if q != 0.0 { at(w0 / q) } else { 0.0 };
            first.max(second)
        } else {
            0.0
        };
        if below(inner + room) {
            return (Verdict::Drop, limited);
        }
    }
    // No zero of y'': H'' = (2 a2 + 6 a3 u) / h² keeps its sign at both ends.
    let (c0, c1) = (2.0 * a2, 2.0 * a2 + 6.0 * a3);
    if (c0 < 0.0) == (c1 < 0.0) {
        let room = 0.5 * e4 + 12.0 * ey + 6.0 * ev * h + 2.0 * slack;
        if c0.abs().min(c1.abs()) > room {
            return (Verdict::Monotone, limited);
        }
    }
    (Verdict::Halve, limited)
}
