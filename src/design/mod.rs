//! Sampled designs: points of the unit cube, computed per index, and the
//! distributions that map them to parameter values.
//!
//! Pure mathematics, knowing nothing of grids, files or threads: the grid
//! parser validates a design against [`Design::max_samples`], and the
//! engine computes each row's coordinates from its index with
//! [`Design::unit_point`] (or a run of them with [`Design::unit_points`]),
//! then the values with [`Dist::quantile`]. Nothing is stored, so a shard
//! starts at any index.
//!
//! - [`DesignKind::Random`]: counter-based uniforms (a SplitMix64 hash of
//!   seed, index and dimension).
//! - [`DesignKind::Lhs`]: Latin hypercube, each dimension's strata hit once,
//!   by Kensler's hash-based permutation (2013) per dimension.
//! - [`DesignKind::Sobol`]: Joe–Kuo direction numbers (new-joe-kuo-6.21201,
//!   as scipy ships them) in Gray-code order, optionally Owen-scrambled by
//!   Burley's hash (2020).
//! - [`DesignKind::Saltelli`]: the A, AB, BA, B matrices of Sobol'
//!   sensitivity indices from a 2D-dimensional Sobol' sequence, in SALib's
//!   row order.
//! - [`DesignKind::Morris`]: elementary-effects trajectories on a p-level
//!   grid.
//!
//! Φ⁻¹ is Wichura's AS 241 and Φ is `libm::erfc` ([`normal_quantile`],
//! [`normal_cdf`]).

mod dist;
mod hash;
mod sobol;
mod sobol_table;
#[cfg(test)]
mod tests;

pub use dist::{Dist, normal_cdf, normal_quantile};

use hash::{TAG_LHS_JITTER, TAG_LHS_PERM, TAG_MORRIS, TAG_MORRIS_ORDER, mix, permute, uniform};
use sobol::Walker;

/// How many dimensions the Sobol' table holds: a Sobol' design takes up to
/// this many, a Saltelli design half of it (its base sequence has 2D).
pub const MAX_SOBOL_DIMS: usize = 128;

/// The kind of a sampled design.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DesignKind {
    /// Independent uniforms, counter-based: point i depends only on (seed,
    /// i).
    Random,
    /// Latin hypercube: in each dimension each of the N strata holds one
    /// point, jittered within it.
    Lhs,
    /// Sobol' points, Owen-scrambled when `scramble`.
    Sobol {
        /// Burley's Owen scramble (the default); plain points start at 0.
        scramble: bool,
    },
    /// Saltelli's scheme for Sobol' indices: N base points, each giving
    /// A, AB¹..ABᴰ, (BA¹..BAᴰ,) B.
    Saltelli {
        /// Include the BA rows (second-order indices).
        second_order: bool,
        /// Scramble the base Sobol' sequence.
        scramble: bool,
    },
    /// Morris trajectories on a `levels`-level grid (even, ≥ 2).
    Morris {
        /// The number of grid levels p.
        levels: u32,
    },
}

/// A sampled design: its kind, N, the seed and the number of dimensions D.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Design {
    /// The kind of design.
    pub kind: DesignKind,
    /// N: points (random, LHS, Sobol'), base points (Saltelli) or
    /// trajectories (Morris).
    pub samples: u64,
    /// The seed of every hash (unused by plain Sobol').
    pub seed: u64,
    /// D, the number of sampled parameters.
    pub dims: usize,
}

/// The number of bits needed for the indices `0..n` (0 for n ≤ 1).
fn index_bits(n: u64) -> u32 {
    64 - n.saturating_sub(1).leading_zeros()
}

impl Design {
    /// Number of design points (rows of the design): N for random/lhs/sobol;
    /// N(2D+2) for saltelli, N(D+2) without second order; N(D+1) for morris
    /// (N trajectories). None on overflow.
    pub fn points(&self) -> Option<u64> {
        match self.kind {
            DesignKind::Random | DesignKind::Lhs | DesignKind::Sobol { .. } => Some(self.samples),
            DesignKind::Saltelli { second_order, .. } => self
                .samples
                .checked_mul(saltelli_step(self.dims, second_order)?),
            DesignKind::Morris { .. } => self
                .samples
                .checked_mul(u64::try_from(self.dims).ok()?.checked_add(1)?),
        }
    }

    /// The largest N the kind supports with `dims` dimensions: 2³² for
    /// LHS and Sobol' (indices fit 32 bits) and for Saltelli's base points,
    /// less if the point count would overflow `u64`; 0 when the kind cannot
    /// take `dims` at all (beyond [`MAX_SOBOL_DIMS`], or Morris levels odd
    /// or below 2).
    pub fn max_samples(kind: DesignKind, dims: usize) -> u64 {
        const SOBOL_MAX: u64 = 1 << 32;
        match kind {
            DesignKind::Random => u64::MAX,
            DesignKind::Lhs => SOBOL_MAX,
            DesignKind::Sobol { .. } => {
                if dims <= MAX_SOBOL_DIMS {
                    SOBOL_MAX
                } else {
                    0
                }
            }
            DesignKind::Saltelli { second_order, .. } => match saltelli_step(dims, second_order) {
                Some(step) if dims <= MAX_SOBOL_DIMS / 2 => SOBOL_MAX.min(u64::MAX / step),
                _ => 0,
            },
            DesignKind::Morris { levels } => {
                let rows = u64::try_from(dims).ok().and_then(|d| d.checked_add(1));
                match rows {
                    Some(rows) if levels >= 2 && levels % 2 == 0 => u64::MAX / rows,
                    _ => 0,
                }
            }
        }
    }

    /// The Morris step in the unit cube, Δ = p / (2(p − 1)) (SALib's): half
    /// the levels, p/2 grid steps.
    pub fn morris_delta(levels: u32) -> f64 {
        f64::from(levels) / (2.0 * (f64::from(levels) - 1.0))
    }

    /// The unit-cube coordinates of design point i (out.len() == dims).
    ///
    /// # Panics
    ///
    /// If `out.len() != dims`, or `i` is not below [`Design::points`] for a
    /// design within [`Design::max_samples`].
    pub fn unit_point(&self, i: u64, out: &mut [f64]) {
        self.check(i, out.len());
        let dims = self.dims;
        match self.kind {
            DesignKind::Random => {
                for (d, o) in out.iter_mut().enumerate() {
                    *o = uniform(mix(self.seed, i, d as u64));
                }
            }
            DesignKind::Lhs => {
                let lhs = Lhs::new(self);
                for (d, o) in out.iter_mut().enumerate() {
                    *o = lhs.coord(i, d, lhs.perm_seed(d));
                }
            }
            DesignKind::Sobol { scramble } => {
                for (d, o) in out.iter_mut().enumerate() {
                    let s = scramble.then(|| sobol::scramble_seed(self.seed, d));
                    *o = sobol::to_unit(sobol::plain(i, d), s);
                }
            }
            DesignKind::Saltelli {
                second_order,
                scramble,
            } => {
                let step = saltelli_step(dims, second_order).expect("checked");
                let (j, r) = (i / step, (i % step) as usize);
                let row = SaltelliRow::new(r, dims, second_order);
                for (c, o) in out.iter_mut().enumerate() {
                    let d = row.source(c, dims);
                    let s = scramble.then(|| sobol::scramble_seed(self.seed, d));
                    *o = sobol::to_unit(sobol::plain(j, d), s);
                }
            }
            DesignKind::Morris { levels } => {
                let rows = dims as u64 + 1;
                let mut traj = Trajectory::new(levels, dims);
                traj.load(self.seed, i / rows);
                traj.write_row((i % rows) as usize, out);
            }
        }
    }

    /// Consecutive points start, start+1, ... into out (row-major, out.len()
    /// a multiple of dims): the fast path, equal to unit_point for each i
    /// bit for bit. Sobol' and Saltelli advance by Gray code, one XOR per
    /// coordinate per step; Morris computes each trajectory once.
    ///
    /// # Panics
    ///
    /// As [`Design::unit_point`], for each of the points; or if `out.len()`
    /// is not a multiple of `dims`.
    pub fn unit_points(&self, start: u64, out: &mut [f64]) {
        let dims = self.dims;
        if dims == 0 {
            return;
        }
        assert_eq!(out.len() % dims, 0, "out is not a whole number of points");
        let count = (out.len() / dims) as u64;
        if count == 0 {
            return;
        }
        let last = start.checked_add(count - 1).expect("index overflow");
        self.check(last, dims);
        let rows = out.chunks_exact_mut(dims);
        match self.kind {
            DesignKind::Random | DesignKind::Lhs => {
                if self.kind == DesignKind::Lhs {
                    let lhs = Lhs::new(self);
                    let seeds: Vec<u32> = (0..dims).map(|d| lhs.perm_seed(d)).collect();
                    for (i, row) in (start..).zip(rows) {
                        for (d, (o, &p)) in row.iter_mut().zip(&seeds).enumerate() {
                            *o = lhs.coord(i, d, p);
                        }
                    }
                } else {
                    for (i, row) in (start..).zip(rows) {
                        self.unit_point(i, row);
                    }
                }
            }
            DesignKind::Sobol { scramble } => {
                let mut w = Walker::new(dims, scramble, self.seed, start);
                for (k, row) in rows.enumerate() {
                    if k > 0 {
                        w.advance();
                    }
                    w.write(row);
                }
            }
            DesignKind::Saltelli {
                second_order,
                scramble,
            } => {
                let step = saltelli_step(dims, second_order).expect("checked");
                let mut w = Walker::new(2 * dims, scramble, self.seed, start / step);
                let mut r = (start % step) as usize;
                for row in rows {
                    if r == step as usize {
                        w.advance();
                        r = 0;
                    }
                    let src = SaltelliRow::new(r, dims, second_order);
                    for (c, o) in row.iter_mut().enumerate() {
                        *o = w.coord(src.source(c, dims));
                    }
                    r += 1;
                }
            }
            DesignKind::Morris { levels } => {
                let n_rows = dims as u64 + 1;
                let mut traj = Trajectory::new(levels, dims);
                let (mut t, mut r) = (start / n_rows, (start % n_rows) as usize);
                traj.load(self.seed, t);
                for row in rows {
                    if r == n_rows as usize {
                        t += 1;
                        r = 0;
                        traj.load(self.seed, t);
                    }
                    traj.write_row(r, row);
                    r += 1;
                }
            }
        }
    }

    /// Panics unless `len == dims`, N is supported and `i` is a point.
    fn check(&self, i: u64, len: usize) {
        assert_eq!(len, self.dims, "a point has dims coordinates");
        assert!(
            self.samples <= Design::max_samples(self.kind, self.dims),
            "N beyond the design's maximum"
        );
        let points = self.points().expect("within max_samples");
        assert!(i < points, "point {i} of {points}");
    }
}

/// The rows per base point of a Saltelli design: 2D + 2, or D + 2 without
/// second order.
fn saltelli_step(dims: usize, second_order: bool) -> Option<u64> {
    let d = u64::try_from(dims).ok()?;
    if second_order {
        d.checked_mul(2)?.checked_add(2)
    } else {
        d.checked_add(2)
    }
}

/// Which matrix row r of a Saltelli group draws from: A (the base point's
/// first D coordinates) or B (its last D), with one coordinate swapped.
struct SaltelliRow {
    /// Whether the row is B-based (BA or B).
    from_b: bool,
    /// The coordinate taken from the other matrix, if any.
    swapped: Option<usize>,
}

impl SaltelliRow {
    /// Row `r` of a group in SALib's order: A, AB¹..ABᴰ, BA¹..BAᴰ (with
    /// second order), B.
    fn new(r: usize, dims: usize, second_order: bool) -> SaltelliRow {
        let last = if second_order { 2 * dims + 1 } else { dims + 1 };
        match r {
            0 => SaltelliRow {
                from_b: false,
                swapped: None,
            },
            _ if r == last => SaltelliRow {
                from_b: true,
                swapped: None,
            },
            _ if r <= dims => SaltelliRow {
                from_b: false,
                swapped: Some(r - 1),
            },
            _ => SaltelliRow {
                from_b: true,
                swapped: Some(r - dims - 1),
            },
        }
    }

    /// The dimension of the 2D-dimensional base point that coordinate `c`
    /// takes.
    #[inline]
    fn source(&self, c: usize, dims: usize) -> usize {
        if self.from_b != (self.swapped == Some(c)) {
            dims + c
        } else {
            c
        }
    }
}

/// A Latin hypercube of N strata per dimension.
struct Lhs {
    /// N.
    n: u64,
    /// The design's seed.
    seed: u64,
    /// Bits of jitter: 50 − ⌈log₂ N⌉, so that stratum + jitter is exact
    /// in f64 and its quotient by N stays inside the stratum.
    jitter_bits: u32,
}

impl Lhs {
    fn new(design: &Design) -> Lhs {
        Lhs {
            n: design.samples,
            seed: design.seed,
            jitter_bits: 50 - index_bits(design.samples),
        }
    }

    /// The seed of dimension d's permutation.
    #[inline]
    fn perm_seed(&self, d: usize) -> u32 {
        mix(self.seed ^ TAG_LHS_PERM, d as u64, 0) as u32
    }

    /// Coordinate d of point i: (π_d(i) + jitter) / N, the jitter centred
    /// on a grid of 2^-jitter_bits so it is never 0 or 1.
    #[inline]
    fn coord(&self, i: u64, d: usize, perm_seed: u32) -> f64 {
        let stratum = permute(i as u32, self.n, perm_seed);
        let h = mix(self.seed ^ TAG_LHS_JITTER, i, d as u64);
        let b = self.jitter_bits;
        let jitter = ((h >> (64 - b)) as f64 + 0.5) / (1u64 << b) as f64;
        (f64::from(stratum) + jitter) / self.n as f64
    }
}

/// One Morris trajectory: its start levels, directions and the order its
/// dimensions move in.
struct Trajectory {
    /// p − 1, the grid's last level.
    top: u32,
    /// p/2: the step Δ in levels.
    half: u32,
    /// Row 0's level per dimension.
    start: Vec<u32>,
    /// Whether each dimension moves up (+Δ).
    up: Vec<bool>,
    /// The dimension moving at step r + 1 is `order[r]`.
    order: Vec<usize>,
}

impl Trajectory {
    fn new(levels: u32, dims: usize) -> Trajectory {
        Trajectory {
            top: levels - 1,
            half: levels / 2,
            start: vec![0; dims],
            up: vec![false; dims],
            order: vec![0; dims],
        }
    }

    /// Loads trajectory t: x*_k uniform on the p/2 levels of linspace(0, 1
    /// − Δ, p/2), a direction per dimension, an order from Kensler's
    /// permutation.
    fn load(&mut self, seed: u64, t: u64) {
        let dims = self.start.len();
        for k in 0..dims {
            let h = mix(seed ^ TAG_MORRIS, t, k as u64);
            let star = (((h >> 32) * u64::from(self.half)) >> 32) as u32;
            let up = h & 1 == 1;
            self.up[k] = up;
            self.start[k] = if up { star } else { star + self.half };
        }
        let p = mix(seed ^ TAG_MORRIS_ORDER, t, 0) as u32;
        for (m, o) in self.order.iter_mut().enumerate() {
            *o = permute(m as u32, dims as u64, p) as usize;
        }
    }

    /// Row r (0..=D): row 0 moved, one dimension after another, by ±Δ.
    fn write_row(&self, r: usize, out: &mut [f64]) {
        let top = f64::from(self.top);
        for (o, &l) in out.iter_mut().zip(&self.start) {
            *o = f64::from(l) / top;
        }
        for &k in &self.order[..r] {
            let l = if self.up[k] {
                self.start[k] + self.half
            } else {
                self.start[k] - self.half
            };
            out[k] = f64::from(l) / top;
        }
    }
}
