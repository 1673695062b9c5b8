//! Transient and step metrics built on the searches of [`super::Response`].

use super::*;

/// Transient metrics of the total response `y(t)` (see [`transient_metrics`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Transient {
    /// `max |y(t)|` over `t in [0, horizon]`.
    pub peak_displacement: f64,
    /// Earliest `t in [0, horizon]` with `|y(t)| = peak_displacement`.
    pub peak_time: f64,
    /// Smallest `T >= 0` with `|y - yp| <= threshold · S` for all `t >= T`
    /// (see [`Response::settling_time`]).
    pub settling_time: Option<f64>,
}

/// Peak displacement `max |y(t)|` on `[0, horizon]`, its earliest time, and
/// the settling time of `|y(t) - yp(t)| <= settling_threshold · S`.
///
/// The peak is the largest of `|y|` at `0`, at `horizon` and at interior zeros
/// of `y'`. Zeros are isolated by halving `[0, horizon]`; on an interval with
/// midpoint `tm` and half-width `r`, with `M2 >= |y''|` and `M3 >= |y'''|`
/// bounded from the amplitudes and exponential envelopes of each closed-form
/// term:
///
/// * `|y'(tm)| > r M2` proves `y'` has no zero there, so it is discarded;
/// * `|y(tm)| + r |y'(tm)| + r² M2 / 2 <= best` proves it cannot hold a larger
///   peak, so it is discarded;
/// * `|y''(tm)| > r M3` proves `y'` strictly monotone there, so a sign change
///   brackets its single zero, which Brent's method refines to machine
///   precision.
///
/// Otherwise the interval is halved (depth capped at 60, below one ulp of the
/// horizon). The bounds shrink with the interval, so each simple extremum is
/// isolated after a few halvings and the work is proportional to the number of
/// extrema that could compete for the peak. A non-positive or NaN `horizon`
/// gives the value at `t = 0`; `horizon` must not be infinite.
#[must_use]
pub fn transient_metrics(resp: &Response, horizon: f64, settling_threshold: f64) -> Transient {
    let (peak_displacement, peak_time) = resp.peak(horizon);
    Transient {
        peak_displacement,
        peak_time,
        settling_time: resp.settling_time(settling_threshold),
    }
}

/// Step-response metrics (python-control `step_info` definitions, in
/// continuous time and exact); see [`step_metrics`].
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Step {
    /// Time from first reaching `lo · yf` to first reaching `hi · yf`.
    pub rise_time: Option<f64>,
    /// `sup |y(t)|` over `t >= 0`.
    pub peak: Option<f64>,
    /// Time of the peak; `None` when the supremum is only approached
    /// (critically damped and overdamped responses are monotone).
    pub peak_time: Option<f64>,
    /// `100 (peak - |yf|) / |yf|` percent; 0 for monotone responses.
    pub overshoot: Option<f64>,
    /// Smallest `T` with `|y(t) - yf| <= threshold |yf|` for all `t >= T`.
    pub settling_time: Option<f64>,
}

/// Metrics of the step response `m y'' + c y' + k y = f0`, `y(0) = y'(0) = 0`,
/// whose final value is `yf = f0 / k` and which reads
/// `y(t) = yf [1 - u(t)]`, `u = e^(-a t) [C(t) + a S(t)]`.
///
/// * Underdamped: `peak = |yf| (1 + e^(-zeta pi / sqrt(1 - zeta²)))` at
///   `t = pi / wd`, the first and largest maximum.
/// * Undamped: `peak = 2 |yf|` at `pi / wn`, overshoot 100 %, never settles.
/// * Critical and overdamped: monotone, `peak = |yf|` (a supremum),
///   `peak_time = None`, overshoot 0.
///
/// `rise_time` is `t(hi) - t(lo)` where `t(l)` is the first time with
/// `y = l · yf`, found by Brent's method on a bracket where the response is
/// monotone; it is `None` unless `0 <= lo <= hi` and both levels are reached.
/// `settling_time` is the last exit of `|u|` from the band `settling_threshold`
/// (see [`Response::settling_time`] for the search), `None` when undamped or
/// when the threshold is not positive. Everything is `None` when `f0 == 0` or
/// `f0` is not finite.
#[must_use]
pub fn step_metrics(
    m: f64,
    k: f64,
    c: f64,
    f0: f64,
    tol: f64,
    rise_limits: (f64, f64),
    settling_threshold: f64,
) -> Step {
    if f0 == 0.0 || !f0.is_finite() {
        return Step::default();
    }
    let class = classify(m, k, c, tol);
    let modes = Modes::new(m, k, c, class);
    let u = Homog::new(modes, 1.0, 0.0);
    let yf = (f0 / k).abs();
    // First peak of the oscillatory classes: u(pi/w) = -e^(-a pi / w).
    let first_peak = match modes.form {
        Form::Osc { w } if w > 0.0 => Some((PI / w, (-modes.a * PI / w).exp())),
        _ => None,
    };
    let level_time = |l: f64| -> Option<f64> {
        if !l.is_finite() {
            return None;
        }
        if l <= 0.0 {
            return Some(0.0);
        }
        // y / yf - l, zero where the normalised response reaches level l.
        let f = |t: f64| (1.0 - l) - u.value(0, modes.basis(t));
        if let Some((tp, over)) = first_peak {
            // Strictly increasing on [0, pi/w]: y' = yf (wn²/w) e^(-at) sin(w t).
            if l > 1.0 + over {
                return None;
            }
            let fp = f(tp);
            return Some(if fp <= 0.0 {
                tp
            } else {
                brent(f, 0.0, tp, -l, fp)
            });
        }
        if l >= 1.0 {
            return None;
        }
        // Monotone approach to 1: once the envelope of u is below 1 - l the
        // level has been passed, which closes the bracket.
        let mut hi = u.envelope_time(1.0 - l);
        let mut fh = f(hi);
        while fh < 0.0 && hi.is_finite() {
            hi *= 2.0;
            fh = f(hi);
        }
        Some(brent(f, 0.0, hi, -l, fh))
    };
    let (lo, hi) = rise_limits;
    let rise_time = if (0.0..=hi).contains(&lo) {
        match (level_time(lo), level_time(hi)) {
            (Some(a), Some(b)) => Some(b - a),
            _ => None,
        }
    } else {
        None
    };
    let (peak, peak_time, overshoot) = match first_peak {
        Some((tp, over)) => (yf * (1.0 + over), Some(tp), 100.0 * over),
        None => (yf, None, 0.0),
    };
    let settling_time = if class == DampingClass::Undamped
        || settling_threshold.is_nan()
        || settling_threshold <= 0.0
    {
        None
    } else {
        Some(u.last_exceedance(settling_threshold))
    };
    Step {
        rise_time,
        peak: Some(peak),
        peak_time,
        overshoot: Some(overshoot),
        settling_time,
    }
}
