//! Closed-form time response of the harmonically driven mass–spring–damper
//! oscillator, and transient and step metrics computed exactly from it.
//!
//! The model, the closed forms of each damping class, the numerical care
//! near the class boundaries and how each metric is found are in
//! docs/time-domain-algorithms.md.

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
/// at rest has `y'(0)` of that size, not 0, and without this test the root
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
