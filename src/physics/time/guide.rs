//! Tables of the step response's level crossings in dimensionless time: the
//! first estimates from which a sweep's step metrics refine their roots.
//!
//! In the time `tau = wn t` the step response `y = yf (1 - u)` depends on
//! `zeta` alone (`u'' + 2 zeta u' + u = 0`, `u(0) = 1`, `u'(0) = 0`), and so
//! does the first time `tau_l(zeta)` at which it reaches a level `l yf` with
//! `0 < l < 1`: on `[0, pi/wd]` (or for good, without oscillation) `u`
//! falls monotonically from 1, so `tau_l` is a smooth function of `zeta`,
//! analytic through `zeta = 1` (`u` is analytic in `zeta`). A sweep asks for
//! the same levels (the rise limits, the settling band) of every system, so
//! a table of `tau_l` at a few hundred damping ratios, built once, gives
//! each root an estimate within about 1e-6 relative. The oscillatory
//! settling exit, from the extremum before it, depends on `zeta` and one
//! ratio, and has a two-dimensional table ([`ExitTable`]). Halley's method
//! from these estimates stops after about one evaluation where the
//! closed-form estimates took about three. A table only ever supplies a
//! starting point: every root is still refined inside its proven bracket, so
//! a poor estimate costs time, never accuracy.

use super::basis::{Modes, classify};
use super::metrics::Step;

use super::metrics::{StepLevels, StepResponse, step_metrics_guided};

/// Nodes of a table, equally spaced in `x = zeta / (1 + zeta)`.
const NODES: usize = 257;

/// Nodes each estimate interpolates through (degree `STENCIL - 1`).
const STENCIL: usize = 6;

/// `1 / prod_(i != j) (j - i)` over the stencil's offsets `i, j in 0..6`.
const DENOMINATORS: [f64; STENCIL] = [
    -1.0 / 120.0,
    1.0 / 24.0,
    -1.0 / 12.0,
    1.0 / 12.0,
    -1.0 / 24.0,
    1.0 / 120.0,
];

/// The largest tabulated `x`: `zeta <= 99`. Beyond it the closed-form
/// estimates are used.
const X_MAX: f64 = 0.99;

/// The critical tolerance of the systems the tables are built from (their
/// class near `zeta = 1` only picks the closed form that evaluates them).
const BUILD_TOL: f64 = 1e-12;

/// `tau_l (1 - x)` at the nodes `x_i = i X_MAX / (NODES - 1)` for one level
/// `l`: bounded as `zeta -> inf`, where `tau_l` grows like `2 zeta ln(1/(1-l))`.
#[derive(Clone, Debug, PartialEq)]
struct LevelTable {
    level: f64,
    scaled: Box<[f64; NODES]>,
}

impl LevelTable {
    /// The table of level `l` from its [`LevelTable::values`].
    fn from_values(level: f64, values: Option<Vec<f64>>) -> Option<Self> {
        let scaled = values?.into_boxed_slice().try_into().ok()?;
        Some(Self { level, scaled })
    }

    /// The tabulated values of level `l`, or `None` outside `0 < l < 1`.
    fn values(level: f64) -> Option<Vec<f64>> {
        if !(level > 0.0 && level < 1.0) {
            return None;
        }
        let mut scaled = vec![0.0; NODES];
        for i in 0..NODES {
            let x = i as f64 * (X_MAX / (NODES - 1) as f64);
            let zeta = x / (1.0 - x);
            // Past the first nodes, the polynomial through the last STENCIL
            // ones extrapolated to this one: close enough for one step.
            let guess = (i >= STENCIL).then(|| extrapolate(&scaled[i - STENCIL..i]) / (1.0 - x));
            let tau = unit_step(zeta).level_time(level, guess)?;
            scaled[i] = tau * (1.0 - x);
        }
        Some(scaled)
    }

    /// `tau_l` at `at`, by Lagrange interpolation through the [`STENCIL`]
    /// nodes nearest its `zeta`, in units of `1 / wn`.
    fn time(&self, at: &Position) -> f64 {
        let g = &self.scaled[at.first..at.first + STENCIL];
        let sum: f64 = g.iter().zip(at.weights).map(|(g, w)| g * w).sum();
        sum * at.scale
    }
}

/// Where one system's damping ratio falls in the level tables, which share
/// their nodes: the stencil's first node and weights, and the factor
/// `1 / ((1 - x) wn)` that turns a tabulated value into a time.
#[derive(Clone, Copy, Debug)]
pub(super) struct Position {
    first: usize,
    weights: [f64; STENCIL],
    scale: f64,
}

impl Position {
    /// The position of damping ratio `zeta` and natural frequency `wn`, or
    /// `None` beyond the tables.
    pub(super) fn new(zeta: f64, wn: f64) -> Option<Self> {
        let x = zeta / (1.0 + zeta);
        if !(0.0..=X_MAX).contains(&x) {
            return None;
        }
        let (first, weights) = stencil(x * ((NODES - 1) as f64 / X_MAX), NODES);
        Some(Self {
            first,
            weights,
            scale: 1.0 / ((1.0 - x) * wn),
        })
    }
}

/// The first of the [`STENCIL`] nodes around position `p` (in node
/// spacings from node 0) of a table of `n` nodes, kept inside it, and their
/// Lagrange weights at `p`.
fn stencil(p: f64, n: usize) -> (usize, [f64; STENCIL]) {
    let first = (p as usize)
        .saturating_sub(STENCIL / 2 - 1)
        .min(n - STENCIL);
    let f = p - first as f64;
    // prod_(i != j) (f - i) / (j - i), from prefix and suffix products of
    // the factors f - i.
    let d: [f64; STENCIL] = std::array::from_fn(|i| f - i as f64);
    let mut left = [1.0; STENCIL];
    let mut right = [1.0; STENCIL];
    for j in 1..STENCIL {
        left[j] = left[j - 1] * d[j - 1];
        right[STENCIL - 1 - j] = right[STENCIL - j] * d[STENCIL - j];
    }
    (
        first,
        std::array::from_fn(|j| left[j] * right[j] * DENOMINATORS[j]),
    )
}

/// Nodes of an exit table along `zeta` in `[0, 1]` and along `v` in `[0, 1]`.
const EXIT_NODES: usize = 33;

/// The oscillatory step response's last exit from a settling band `level`,
/// from the extremum before it (see [`Homog::last_exceedance`]): from an
/// extremum of magnitude `|u_j|` the response is `|u_j|` times the unit step's
/// complement `g(sigma)` of the same `zeta` in `sigma = wn s`, so the exit is
/// where `g = rho = level / |u_j|`, in `[level, 1]`. The table holds
/// `sigma / v` against `zeta` and `v = sqrt(ln(1/rho) / ln(1/level))`, both in
/// `[0, 1]`: smooth, with `sigma ~ sqrt(2 (1 - rho))` near `rho = 1` taken
/// out, and `sqrt(2 ln(1/level))` at `v = 0`.
#[derive(Clone, Debug, PartialEq)]
pub(super) struct ExitTable {
    log: f64,
    scaled: Vec<f64>,
}

impl ExitTable {
    /// How many rows the table of band `level` has: none outside
    /// `0 < level < 1`, where there is no table.
    fn rows(level: f64) -> usize {
        if level > 0.0 && level < 1.0 {
            EXIT_NODES
        } else {
            0
        }
    }

    /// The table of band `level` from its [`ExitTable::rows`] rows (see
    /// [`ExitTable::row`]), or `None` when one is missing (or there are
    /// none).
    fn from_rows(level: f64, rows: impl IntoIterator<Item = Option<Vec<f64>>>) -> Option<Self> {
        let mut scaled = Vec::with_capacity(EXIT_NODES * EXIT_NODES);
        for row in rows {
            scaled.extend(row?);
        }
        (scaled.len() == EXIT_NODES * EXIT_NODES).then(|| Self {
            log: -level.ln(),
            scaled,
        })
    }

    /// Row `iz` (the damping ratio `iz / (EXIT_NODES - 1)`) of the table of
    /// band `level`, `0 < level < 1`: independent of the other rows.
    fn row(level: f64, iz: usize) -> Option<Vec<f64>> {
        let log = -level.ln();
        let span = (EXIT_NODES - 1) as f64;
        let step = unit_step(iz as f64 / span);
        let mut row = vec![0.0; EXIT_NODES];
        row[0] = (2.0 * log).sqrt();
        for iv in 1..EXIT_NODES {
            let v = iv as f64 / span;
            let rho = (-v * v * log).exp();
            let guess = (iv > STENCIL).then(|| v * extrapolate(&row[iv - STENCIL..iv]));
            row[iv] = step.level_time(1.0 - rho, guess)? / v;
        }
        Some(row)
    }

    /// The estimate of `sigma` for damping ratio `zeta` and
    /// `rho = e^(-decay)`, or `None` outside the table. The caller has
    /// `decay = ln(1/rho)` from the extrema's geometric sequence, without
    /// another logarithm.
    pub(super) fn sigma(&self, zeta: f64, decay: f64) -> Option<f64> {
        let v = (decay / self.log).sqrt();
        if !((0.0..=1.0).contains(&zeta) && (0.0..=1.0).contains(&v)) {
            return None;
        }
        let span = (EXIT_NODES - 1) as f64;
        let (fz, wz) = stencil(zeta * span, EXIT_NODES);
        let (fv, wv) = stencil(v * span, EXIT_NODES);
        // The stencil's block of rows, sliced once.
        let block = &self.scaled[fz * EXIT_NODES + fv..][..(STENCIL - 1) * EXIT_NODES + STENCIL];
        let mut sum = 0.0;
        for (i, wz) in wz.iter().enumerate() {
            let row = &block[i * EXIT_NODES..i * EXIT_NODES + STENCIL];
            let along: f64 = row.iter().zip(wv).map(|(g, w)| g * w).sum();
            sum += wz * along;
        }
        Some(v * sum)
    }
}

/// The value at the next node of the polynomial through equally spaced
/// values `g` (alternating binomial weights: the finite difference of order
/// `g.len()` vanishes).
fn extrapolate(g: &[f64]) -> f64 {
    let n = g.len();
    let mut binomial = 1.0;
    let mut sum = 0.0;
    for (j, &v) in g.iter().rev().enumerate() {
        // The weight of g[n - 1 - j] is (-1)^j C(n, j + 1).
        binomial *= (n - j) as f64 / (j + 1) as f64;
        sum += if j % 2 == 0 { binomial } else { -binomial } * v;
    }
    sum
}

/// The step response of `u'' + 2 zeta u' + u = 0` (`wn = 1`).
fn unit_step(zeta: f64) -> StepResponse {
    let c = 2.0 * zeta;
    StepResponse::new(
        Modes::new(1.0, 1.0, c, classify(1.0, 1.0, c, BUILD_TOL)),
        true,
    )
}

/// How a guide's tables are computed: `map(n, piece)` returns
/// `[piece(0), ..., piece(n - 1)]`, pieces that are independent of each other
/// (a level table, a row of the exit table), each `None` where it cannot be
/// built. The physics builds its tables through it and knows nothing of
/// threads: [`Serial`] is a loop, and the engine runs the pieces on its
/// thread pool (a sweep's tables are its only serial work before the rows).
pub trait Pieces {
    /// The pieces `0..n`, in order.
    fn map(
        &self,
        n: usize,
        piece: &(dyn Fn(usize) -> Option<Vec<f64>> + Sync),
    ) -> Vec<Option<Vec<f64>>>;
}

/// [`Pieces`] one after the other, on the calling thread.
#[derive(Clone, Copy, Debug, Default)]
pub struct Serial;

impl Pieces for Serial {
    fn map(
        &self,
        n: usize,
        piece: &(dyn Fn(usize) -> Option<Vec<f64>> + Sync),
    ) -> Vec<Option<Vec<f64>>> {
        (0..n).map(piece).collect()
    }
}

/// A sweep's rise limits and settling band, with tables of the step
/// response's crossing times of each level in `(0, 1)` they ask for, built
/// once and shared by every system's [`StepGuide::metrics`].
#[derive(Clone, Debug, PartialEq)]
pub struct StepGuide {
    levels: StepLevels,
    tables: Vec<LevelTable>,
    settling: SettlingGuide,
}

/// A sweep's settling band, with the table of first estimates of the
/// oscillatory exits from it (`ExitTable`), built once and shared by every
/// row's settling time: the step response's (see [`StepGuide`]) and the
/// transient's, whose homogeneous part has the same shape from each of its
/// extrema (see `Homog::last_exceedance`). An estimate only picks where
/// the bracketed refinement starts, never what it returns.
#[derive(Clone, Debug, PartialEq)]
pub struct SettlingGuide {
    threshold: f64,
    exit: Option<ExitTable>,
}

impl SettlingGuide {
    /// The guide of the band `threshold` (relative, as in
    /// [`Response::settling_time`](super::Response::settling_time)); its table, for `0 < threshold < 1`,
    /// takes about a thousand root refinements to build.
    #[must_use]
    pub fn new(threshold: f64) -> Self {
        Self::new_with(threshold, &Serial)
    }

    /// [`SettlingGuide::new`], its table's rows computed by `pieces`.
    #[must_use]
    pub fn new_with(threshold: f64, pieces: &dyn Pieces) -> Self {
        let rows = ExitTable::rows(threshold);
        Self::from_rows(
            threshold,
            pieces.map(rows, &|iz| ExitTable::row(threshold, iz)),
        )
    }

    /// The guide of band `threshold` from its exit table's rows.
    fn from_rows(threshold: f64, rows: impl IntoIterator<Item = Option<Vec<f64>>>) -> Self {
        Self {
            threshold,
            exit: ExitTable::from_rows(threshold, rows),
        }
    }

    /// The band.
    #[must_use]
    pub fn threshold(&self) -> f64 {
        self.threshold
    }

    /// The table of the oscillatory exits, if the band has one.
    pub(super) fn exit(&self) -> Option<&ExitTable> {
        self.exit.as_ref()
    }
}

impl StepGuide {
    /// The guide of the metrics [`step_metrics`](super::step_metrics) computes with these
    /// `rise_limits` and `settling_threshold`: tables for the two rise
    /// levels and for the level `1 - settling_threshold` where the
    /// monotone responses leave the band. Building them takes a few hundred
    /// root refinements per level.
    #[must_use]
    pub fn new(rise_limits: (f64, f64), settling_threshold: f64) -> Self {
        Self::new_with(rise_limits, settling_threshold, &Serial)
    }

    /// [`StepGuide::new`], its tables (each level's, each row of the exit
    /// table's) computed by `pieces`, in one call.
    #[must_use]
    pub fn new_with(rise_limits: (f64, f64), settling_threshold: f64, pieces: &dyn Pieces) -> Self {
        let levels = StepLevels {
            rise_limits,
            settling_threshold,
        };
        let mut distinct: Vec<f64> = Vec::new();
        for l in [rise_limits.0, rise_limits.1, levels.monotone_exit()] {
            if !distinct.contains(&l) {
                distinct.push(l);
            }
        }
        let band = settling_threshold;
        let rows = ExitTable::rows(band);
        let mut built = pieces
            .map(distinct.len() + rows, &|i| match distinct.get(i) {
                Some(&l) => LevelTable::values(l),
                None => ExitTable::row(band, i - distinct.len()),
            })
            .into_iter();
        let tables = distinct
            .iter()
            .zip(built.by_ref())
            .filter_map(|(&l, values)| LevelTable::from_values(l, values))
            .collect();
        Self {
            levels,
            tables,
            settling: SettlingGuide::from_rows(band, built),
        }
    }

    /// [`step_metrics`](super::step_metrics) of one system with this guide's limits and band: the
    /// same roots, refined from the tables' estimates.
    #[must_use]
    pub fn metrics(&self, m: f64, k: f64, c: f64, f0: f64, tol: f64) -> Step {
        step_metrics_guided(m, k, c, f0, tol, &self.levels, Some(self), true)
    }

    /// The settling band and its table of the oscillatory exits.
    #[must_use]
    pub fn settling(&self) -> &SettlingGuide {
        &self.settling
    }

    /// The tabulated estimate of the first time at which the step response
    /// of the system at `at` reaches `l yf`, if `l` has a table.
    pub(super) fn guess(&self, l: f64, at: &Position) -> Option<f64> {
        let table = self.tables.iter().find(|t| t.level == l)?;
        Some(table.time(at))
    }
}
