//! Closed-form time response of the harmonically driven mass–spring–damper
//! oscillator, and transient and step metrics computed exactly from it.
//!
//! # Model
//!
//! ```text
//! m y'' + c y' + k y = f0 sin(wf t),    y(0) = y0,    y'(0) = v0
//! ```
//!
//! with `m > 0`, `k > 0`, `c >= 0`, `wf >= 0` and finite `f0`, `y0`, `v0`
//! (SI units). Write `wn = sqrt(k/m)`, `zeta = c / (2 sqrt(k m))` and
//! `a = zeta wn = c / (2 m)`. Every solution splits as `y = yp + h`, where `yp`
//! is the particular (steady-state) response and `h` solves the unforced
//! equation:
//!
//! ```text
//! yp(t) = P sin(wf t) + Q cos(wf t) = Y sin(wf t - phi)
//! h(t)  = e^(-a t) [ A C(t) + B S(t) ],    A = h(0),   B = h'(0) + a A
//! ```
//!
//! | class       | condition           | `C(t)`      | `S(t)`          |
//! |-------------|---------------------|-------------|-----------------|
//! | undamped    | `c == 0`            | `cos(wn t)` | `sin(wn t)/wn`  |
//! | critical    | `abs(zeta-1) <= tol`| `1`         | `t`             |
//! | underdamped | `zeta < 1`          | `cos(wd t)` | `sin(wd t)/wd`  |
//! | overdamped  | `zeta > 1`          | `cosh(g t)` | `sinh(g t)/g`   |
//!
//! with `wd = wn sqrt(1 - zeta²)` and `g = wn sqrt(zeta² - 1)`.
//!
//! # Numerical care
//!
//! * `wd` and `g` come from `c² - 4 k m`, evaluated with a compensated product
//!   so that the result is accurate even when `zeta` is within a few ulps of 1.
//! * `S(t)` is evaluated as `sin(wd t)/wd` (or via `expm1`) which tends smoothly
//!   to `t`, so both sides of the critical boundary agree with the critical
//!   formula instead of cancelling.
//! * Overdamped exponentials are combined (`e^(-a t) cosh(g t)` is written as
//!   `e^(-r1 t) (1 + e^(-2 g t)) / 2` with `r1 = wn² / (a + g)`), which neither
//!   overflows nor cancels; strongly overdamped systems switch to the modal form
//!   `d1 e^(-r1 t) + d2 e^(-r2 t)` whose coefficients are then well conditioned.
//! * The undamped driven response is evaluated in a product-to-sum form that is
//!   continuous through resonance `wf = wn` (see [`Response::eval`]).
//!
//! # Metrics
//!
//! All metrics are found by bracketed root finding on the closed forms.
//! Where the closed form gives the bracket (the step response's crossings,
//! the settling exit of an underdamped transient, whose extrema are a
//! geometric sequence), Halley's method refines the root inside it. Otherwise
//! brackets come from an interval subdivision that discards an interval only
//! when a Taylor bound *proves* it cannot matter, so no extremum or threshold
//! crossing is missed, and Brent's method refines them; see
//! [`transient_metrics`] and [`step_metrics`]. None of the metric routines
//! allocate.

/// Default tolerance on `|zeta - 1|` within which the response is treated as
/// critically damped (`zeta = c / (2 sqrt(k m))`).
pub const DEFAULT_CRITICAL_TOL: f64 = 1e-9;

/// Default settling band, as a fraction of the reference amplitude (2 %).
pub const DEFAULT_SETTLING_THRESHOLD: f64 = 0.02;

/// Default rise-time limits `(lo, hi)`: the step response rises from
/// `lo · yf` to `hi · yf`, with `yf = f0 / k`.
pub const DEFAULT_RISE_LIMITS: (f64, f64) = (0.1, 0.9);

/// Subdivision depth cap. `2^-60` of any horizon is below one ulp of it, so
/// intervals that are still undecided at this depth are points in practice.
const MAX_DEPTH: u32 = 60;

/// Intervals examined by one peak search before the rest are settled by
/// their sampled points. The derivative bounds can be loose by many orders of
/// magnitude when the motion is tiny against the force scale (a near-static
/// drive, wf ≈ 1e-9 rad/s, say), and then no test decides and the
/// subdivision would grow exponentially; past this budget every pending
/// interval contributes its endpoints and midpoint instead.
const MAX_NODES: u32 = 1 << 20;

/// Where the fast peak search starts (see `Response::peak_search`): at the
/// first depth whose intervals are at most this many radians of the motion's
/// fastest rate wide. Over a grid of every damping class the first interval
/// is decided at widths of 0.2 to 0.7 rad; starting at 0.5 leaves the fewest
/// nodes (20.8 -> 14.4 a search on the `time_domain` bench grid).
const START_WIDTH: f64 = 0.5;

/// The deepest start of the fast peak search: its spine makes the shifts of
/// every depth above it before the first interval is examined.
const START_MAX_DEPTH: u32 = 24;

/// Depth-first traversal keeps at most one pending sibling per level.
const STACK_LEN: usize = MAX_DEPTH as usize + 4;

/// Relative margin under which two peak values count as equal, so that
/// rounding noise cannot move the reported peak to a later, equal extremum.
const TIE: f64 = 16.0 * f64::EPSILON;

/// Relative allowance for rounding in the values the exclusion tests compare.
const SLACK: f64 = 16.0 * f64::EPSILON;

/// Relative error, in ulps per level of the subdivision, allowed for the
/// peak search's shifted values (see [`Response::peak`]): each shift of the
/// basis and of the drive's rotation rounds by a few ulps of the bounds, and
/// a value at depth `d` is the product of at most `d + 1` of them.
const SHIFT_ULPS: f64 = 16.0;

/// The rounding of a computed `y'`, relative to the bound `M1 >= |y'|` on
/// its interval, at or below which the peak search's Halley iteration stops:
/// the sign of `y'` says nothing about the side of the root there. A start
/// at rest has `y'(0)` of that size, not 0, and without this stop the root
/// search would halve down to the ulps of 0, about 50 evaluations.
const ROOT_NOISE: f64 = 4.0 * f64::EPSILON;

/// Brent's and Halley's methods converge in a handful of steps on these
/// smooth functions; the cap only guards against pathological (e.g. NaN)
/// input.
const ROOT_MAX_ITER: usize = 200;

pub use super::sdof::DampingClass;

mod basis;
mod brent;
mod guide;
mod halley;
mod hermite;
mod metrics;
mod response;
mod shifts;
#[cfg(test)]
mod tests;

pub use basis::{Oscillator, damping_ratio};
pub use guide::{Pieces, Serial, SettlingGuide, StepGuide};
pub use metrics::{
    Step, Transient, step_metrics, transient_metrics, transient_metrics_guided,
    transient_metrics_with,
};
pub use response::Response;
pub use shifts::{BasisShifts, DriveShifts};
