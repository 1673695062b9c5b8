//! Transient and step metrics built on the searches of [`super::Response`].

use super::basis::{Form, Homog, Modes, OscShape, classify, critical_crossing, damping_ratio};
use super::brent::brent;
use super::guide::{Position, SettlingGuide, StepGuide};
use super::halley::halley_bracketed;
use super::response::Response;
use super::shifts::{BasisShifts, DriveShifts};
use crate::physics::sdof::DampingClass;
use std::f64::consts::PI;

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
    transient_metrics_with(
        resp,
        horizon,
        settling_threshold,
        &mut BasisShifts::new(),
        &mut DriveShifts::new(),
    )
}

/// [`transient_metrics`], with the peak search's shifts kept in caches
/// shared by the searches of many rows (see [`Response::peak_with`]).
#[must_use]
pub fn transient_metrics_with(
    resp: &Response,
    horizon: f64,
    settling_threshold: f64,
    basis: &mut BasisShifts,
    drive: &mut DriveShifts,
) -> Transient {
    let settling_time = resp.settling_time(settling_threshold);
    with_peak(resp, horizon, settling_time, basis, drive)
}

/// [`transient_metrics_with`] for the settling band of `guide`, whose table
/// of first estimates the settling exits of decaying oscillations start from
/// (the same values, in fewer evaluations; see [`SettlingGuide`]).
#[must_use]
pub fn transient_metrics_guided(
    resp: &Response,
    horizon: f64,
    guide: &SettlingGuide,
    basis: &mut BasisShifts,
    drive: &mut DriveShifts,
) -> Transient {
    let settling_time = resp.settling_time_guided(guide);
    with_peak(resp, horizon, settling_time, basis, drive)
}

/// The transient metrics of `resp`: its peak search's, and `settling_time`.
fn with_peak(
    resp: &Response,
    horizon: f64,
    settling_time: Option<f64>,
    basis: &mut BasisShifts,
    drive: &mut DriveShifts,
) -> Transient {
    let (peak_displacement, peak_time) = resp.peak_with(horizon, basis, drive);
    Transient {
        peak_displacement,
        peak_time,
        settling_time,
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
/// `y = l · yf`, found by Halley's method on a closed-form bracket where the
/// response is monotone; it is `None` unless `0 <= lo <= hi` and both levels
/// are reached. `settling_time` is the last exit of `|u|` from the band
/// `settling_threshold` (bracketed as in [`Response::settling_time`]), `None` when undamped or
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
    step_metrics_by(m, k, c, f0, tol, rise_limits, settling_threshold, true)
}

/// [`step_metrics`], with the closed-form brackets refined by Halley's
/// method (`fast`) or with the searches (Brent's method on a monotone
/// bracket, and [`Homog::last_exceedance_search`]): the tests compare the two.
///
/// The fast path brackets every crossing in closed form. The step response's
/// complement `u = e^(-a t) (C + a S)` has `u' = -(wn²) e^(-a t) S`, so for
/// the oscillatory classes `u` is monotone between its extrema `j pi / w`,
/// where it is `(-1)^j e^(-a j pi / w)`; the rise levels are on the first
/// half-period, and the settling exit follows the last extremum outside the
/// band (see [`Homog::last_exceedance`]). The other classes decrease
/// monotonically from 1 to 0 and cross each level once, before the time the
/// envelope gives. Each root is refined by Halley's method kept inside its
/// bracket, from the closed-form root of the undecayed oscillation, or of the
/// slowest mode.
#[allow(clippy::too_many_arguments)]
pub(super) fn step_metrics_by(
    m: f64,
    k: f64,
    c: f64,
    f0: f64,
    tol: f64,
    rise_limits: (f64, f64),
    settling_threshold: f64,
    fast: bool,
) -> Step {
    let levels = StepLevels {
        rise_limits,
        settling_threshold,
    };
    step_metrics_guided(m, k, c, f0, tol, &levels, None, fast)
}

/// The rise limits and settling band that define a step's metrics.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct StepLevels {
    pub(super) rise_limits: (f64, f64),
    pub(super) settling_threshold: f64,
}

impl StepLevels {
    /// The level `l` of `y = l yf` at which the critical and overdamped
    /// responses leave the settling band: they rise monotonically to `yf`,
    /// so their exit is their one crossing of `1 - settling_threshold`.
    pub(super) fn monotone_exit(&self) -> f64 {
        1.0 - self.settling_threshold
    }
}

/// [`step_metrics_by`], with the first estimates of its roots read from a
/// [`StepGuide`]'s tables where it has one for the level.
#[allow(clippy::too_many_arguments)]
pub(super) fn step_metrics_guided(
    m: f64,
    k: f64,
    c: f64,
    f0: f64,
    tol: f64,
    levels: &StepLevels,
    guide: Option<&StepGuide>,
    fast: bool,
) -> Step {
    if f0 == 0.0 || !f0.is_finite() {
        return Step::default();
    }
    let class = classify(m, k, c, tol);
    let modes = Modes::new(m, k, c, class);
    let yf = (f0 / k).abs();
    let step = StepResponse::new(modes, fast);
    let (u, first_peak) = (&step.u, step.first_peak);
    // The table's estimate of where y first reaches l yf, if it has one.
    // (One position in the tables serves every level.)
    let at = guide.and_then(|g| Some((g, Position::new(damping_ratio(m, k, c), (k / m).sqrt())?)));
    let guess = |l: f64| at.and_then(|(g, at)| g.guess(l, &at));
    let level_time = |l: f64| step.level_time(l, guess(l));
    let (lo, hi) = levels.rise_limits;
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
    let threshold = levels.settling_threshold;
    let settling_time = if class == DampingClass::Undamped || threshold.is_nan() || threshold <= 0.0
    {
        None
    } else {
        Some(if fast {
            match (modes.form, first_peak) {
                // u' = -(wn²/w) e^(-a t) sin(w t): the first extremum after
                // 0 is the first peak.
                (Form::Osc { w }, Some((tp, over))) => u.last_exceedance_from(
                    threshold,
                    w,
                    (tp, -over),
                    guide.and_then(|g| g.settling().exit()),
                ),
                (Form::Osc { .. }, None) => u.last_exceedance(threshold),
                // u decreases from 1 to 0: the exit is its one crossing (at
                // 0 for a band of 1 or more, a level of 0 or less).
                _ => {
                    let l = levels.monotone_exit();
                    level_time(l).unwrap_or(0.0)
                }
            }
        } else {
            u.last_exceedance_search(threshold)
        })
    };
    Step {
        rise_time,
        peak: Some(peak),
        peak_time,
        overshoot: Some(overshoot),
        settling_time,
    }
}

/// The step response's complement `u` (from `u(0) = 1`, `u'(0) = 0`) with
/// its first peak `(pi / w, e^(-a pi / w))` for the oscillatory classes,
/// and the method its crossings are refined by.
pub(super) struct StepResponse {
    pub(super) u: Homog,
    pub(super) first_peak: Option<(f64, f64)>,
    pub(super) fast: bool,
}

impl StepResponse {
    /// The step response of `modes`, refined by Halley's method (`fast`) or
    /// by Brent's.
    pub(super) fn new(modes: Modes, fast: bool) -> Self {
        // First peak of the oscillatory classes, u(pi/w) = -e^(-a pi / w).
        let first_peak = match modes.form {
            Form::Osc { w } if w > 0.0 => Some((PI / w, (-modes.a * PI / w).exp())),
            _ => None,
        };
        Self {
            u: Homog::new(modes, 1.0, 0.0),
            first_peak,
            fast,
        }
    }

    /// The first time the normalised response `1 - u` reaches level `l`
    /// (`None` when it never does), refined from `guess` when one is given,
    /// else from the closed-form estimates.
    pub(super) fn level_time(&self, l: f64, guess: Option<f64>) -> Option<f64> {
        let Self {
            u,
            first_peak,
            fast,
        } = self;
        let (modes, fast) = (&u.modes, *fast);
        if !l.is_finite() {
            return None;
        }
        if l <= 0.0 {
            return Some(0.0);
        }
        // y / yf - l, zero where the normalised response reaches level l.
        let f = |t: f64| (1.0 - l) - u.value(0, modes.basis(t));
        let fd = |t: f64| {
            let [v, d, d2, d3] = u.derivatives(t);
            [(1.0 - l) - v, -d, -d2, -d3]
        };
        if let Some((tp, over)) = *first_peak {
            // Strictly increasing on [0, pi/w]: y' = yf (wn²/w) e^(-at) sin(w t).
            if l > 1.0 + over {
                return None;
            }
            // f(tp) = over - (l - 1) > 0 below the overshoot's level, so
            // only levels above 1 need it evaluated.
            let fp = if fast && l <= 1.0 { 1.0 } else { f(tp) };
            if fp <= 0.0 {
                return Some(tp);
            }
            if !fast {
                return Some(brent(f, 0.0, tp, -l, fp));
            }
            let guess = guess.unwrap_or_else(|| {
                let Form::Osc { w } = modes.form else {
                    unreachable!("only oscillations have a first peak")
                };
                OscShape::new(modes.a, w).crossing(1.0 - l)
            });
            return Some(halley_bracketed(fd, 0.0, tp, true, guess, 0.0));
        }
        if l >= 1.0 {
            return None;
        }
        // Monotone approach to 1: once the envelope of u is below 1 - l the
        // level has been passed, which closes the bracket.
        let mut hi = u.envelope_time(1.0 - l);
        if fast && hi.is_finite() {
            let guess = guess.unwrap_or_else(|| monotone_crossing(modes, u.coef[0][0], 1.0 - l));
            return Some(halley_bracketed(fd, 0.0, hi, true, guess, 0.0));
        }
        let mut fh = f(hi);
        while fh < 0.0 && hi.is_finite() {
            hi *= 2.0;
            fh = f(hi);
        }
        Some(brent(f, 0.0, hi, -l, fh))
    }
}

/// A first estimate of where a monotone decay `u` (of the critical or an
/// overdamped class, from `u(0) = 1`, `u'(0) = 0`) crosses `level` in
/// `(0, 1)`. For the modal form, the slowest mode alone,
/// `c1 e^(-r1 t) = level`; otherwise the critical shape `(1 + x) e^(-x)`,
/// `x = a t` (see [`critical_crossing`]).
fn monotone_crossing(modes: &Modes, c1: f64, level: f64) -> f64 {
    match modes.form {
        Form::Modal { r1, .. } => (c1 / level).ln() / r1,
        _ => critical_crossing(level) / modes.a,
    }
}
