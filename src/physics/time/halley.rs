//! Halley's method kept inside a bracket: the refinement of the fast paths,
//! whose brackets come from closed forms.

use super::ROOT_MAX_ITER;

/// The root of `f` in the bracket `[lo, hi]` (either order), on which `f`
/// changes sign once, by Halley's method from `guess`; `fd(t)` returns
/// `[f, f', f'', f''']` at `t` and `lo_negative` tells the sign of `f` at
/// `lo`. The closed forms give the derivatives from the basis values that
/// give `f`, so a step costs one evaluation, as a Newton step would.
///
/// `noise` is what the rounding of the computed `f` may reach: at or below
/// it the sign of `f` says nothing about the side of the root, so the
/// iteration stops at the first `t` with `|f(t)| <= noise` (0: only at an
/// exact zero).
///
/// Every evaluation shrinks the bracket to the side of the root, and a
/// step that would leave it (or is not finite) is replaced by the
/// bisection of what is left. So the result always lies in the bracket, the
/// iteration cannot diverge, and near a simple root it converges
/// cubically. It stops once a Newton step is below two ulps of the iterate,
/// as Brent's method does, or when the bracket is that narrow, or after a
/// Halley step `s` whose own error, `(c2² + |c3|) |s|³` with
/// `c2 = f''/(2f')` and `c3 = f'''/(6f')` (the leading term of Halley's
/// error), is below half an ulp of the result: then evaluating once more
/// could only confirm it.
pub(super) fn halley_bracketed(
    fd: impl Fn(f64) -> [f64; 4],
    lo: f64,
    hi: f64,
    lo_negative: bool,
    guess: f64,
    noise: f64,
) -> f64 {
    let (mut neg, mut pos) = if lo_negative { (lo, hi) } else { (hi, lo) };
    let inside = |t: f64, neg: f64, pos: f64| t > neg.min(pos) && t < neg.max(pos);
    let mut t = if inside(guess, neg, pos) {
        guess
    } else {
        0.5 * (lo + hi)
    };
    for _ in 0..ROOT_MAX_ITER {
        let [f, d, d2, d3] = fd(t);
        if f.abs() <= noise {
            return t;
        }
        if f < 0.0 {
            neg = t;
        } else {
            pos = t;
        }
        // The Newton step, stretched by Halley's factor 1 / (1 - f f'' / (2 f'²))
        // only while that is a correction: far from the root, where f' is
        // small against f f'', the factor could shrink the step to nothing.
        let newton = f / d;
        if newton.abs() <= 2.0 * f64::EPSILON * t.abs() + f64::MIN_POSITIVE {
            return t;
        }
        let c2 = 0.5 * d2 / d;
        let x = newton * c2;
        let halley = x.abs() < 0.5;
        let step = if halley { newton / (1.0 - x) } else { newton };
        let mut next = t - step;
        if !inside(next, neg, pos) {
            next = 0.5 * (neg + pos);
        } else if halley {
            let error = (c2 * c2 + (d3 / (6.0 * d)).abs()) * step.abs().powi(3);
            if error <= 0.5 * f64::EPSILON * next.abs() {
                return next;
            }
        }
        if (pos - neg).abs() <= 4.0 * f64::EPSILON * next.abs() + f64::MIN_POSITIVE {
            return next;
        }
        t = next;
    }
    t
}
