//! Sobol' points in 32 bits, plain or Owen-scrambled, one at a time or as
//! a run of consecutive indices.
//!
//! Point n is x_n = XOR over the set bits k of gray(n) = n ^ (n >> 1) of the
//! direction numbers v_k (Joe–Kuo new-joe-kuo-6.21201, [`super::sobol_table`]):
//! scipy's order, so the plain points equal
//! `scipy.stats.qmc.Sobol(d, scramble=False)`'s. Consecutive points differ in
//! one Gray-code bit, so a run costs one XOR per coordinate per step. The
//! scramble is Burley's hash-based Owen scramble, seeded per dimension; a
//! scrambled run keeps its fractions bit-reversed (one reversal fewer) and
//! scrambles a whole point in SIMD.

use super::MAX_SOBOL_DIMS;
use super::hash::{TAG_SOBOL, laine_karras, mix, owen_scramble};
use super::sobol_table::SOBOL_V;

/// The direction numbers transposed, `BY_BIT[k][d]`: the numbers one step
/// XORs into a point lie contiguous.
static BY_BIT: [[u32; MAX_SOBOL_DIMS]; 32] = transpose(&SOBOL_V, false);
/// The same with each number's bits reversed: a scrambled walker keeps its
/// fractions reversed, which saves one of the scramble's two reversals.
static BY_BIT_REVERSED: [[u32; MAX_SOBOL_DIMS]; 32] = transpose(&SOBOL_V, true);

const fn transpose(v: &[[u32; 32]; MAX_SOBOL_DIMS], reverse: bool) -> [[u32; MAX_SOBOL_DIMS]; 32] {
    let mut t = [[0; MAX_SOBOL_DIMS]; 32];
    let mut d = 0;
    while d < MAX_SOBOL_DIMS {
        let mut k = 0;
        while k < 32 {
            t[k][d] = if reverse {
                v[d][k].reverse_bits()
            } else {
                v[d][k]
            };
            k += 1;
        }
        d += 1;
    }
    t
}

/// 2⁻³².
const TWO_M32: f64 = 1.0 / (1u64 << 32) as f64;

/// The 32-bit fraction of dimension `d` of plain point `n` (`n < 2³²`).
#[inline]
pub(super) fn plain(n: u64, d: usize) -> u32 {
    debug_assert!(n < 1 << 32);
    let mut g = n ^ (n >> 1);
    let mut x = 0;
    while g != 0 {
        x ^= SOBOL_V[d][g.trailing_zeros() as usize];
        g &= g - 1;
    }
    x
}

/// The scramble seed of dimension `d`.
#[inline]
pub(super) fn scramble_seed(seed: u64, d: usize) -> u32 {
    mix(seed ^ TAG_SOBOL, d as u64, 0) as u32
}

/// A 32-bit fraction as a unit coordinate: plain `x · 2⁻³²` (exactly
/// scipy's), scrambled `(owen(x) + 0.5) · 2⁻³²`, never 0 or 1.
#[inline]
pub(super) fn to_unit(x: u32, scramble: Option<u32>) -> f64 {
    match scramble {
        None => f64::from(x) * TWO_M32,
        Some(s) => (f64::from(owen_scramble(x, s)) + 0.5) * TWO_M32,
    }
}

/// The unit coordinate of a bit-reversed fraction, scrambled: equal to
/// `to_unit(x.reverse_bits(), Some(seed))`.
#[inline(always)]
fn scrambled_unit(reversed: u32, seed: u32) -> f64 {
    (f64::from(laine_karras(reversed, seed).reverse_bits()) + 0.5) * TWO_M32
}

/// A Sobol' sequence positioned at one index: the 32-bit fractions of its
/// first `dims` coordinates, advanced by Gray code.
pub(super) struct Walker {
    /// The current index.
    n: u64,
    /// How many coordinates.
    dims: usize,
    /// The fractions of point `n`, bit-reversed when scrambled.
    x: [u32; MAX_SOBOL_DIMS],
    /// The scramble seeds (unused when plain).
    seeds: [u32; MAX_SOBOL_DIMS],
    /// Whether to scramble.
    scramble: bool,
}

impl Walker {
    /// The walker at point `n` of a `dims`-dimensional sequence.
    pub(super) fn new(dims: usize, scramble: bool, seed: u64, n: u64) -> Walker {
        assert!(dims <= MAX_SOBOL_DIMS, "Sobol' dimensions beyond the table");
        let mut w = Walker {
            n,
            dims,
            x: [0; MAX_SOBOL_DIMS],
            seeds: [0; MAX_SOBOL_DIMS],
            scramble,
        };
        for d in 0..dims {
            w.x[d] = plain(n, d);
            if scramble {
                w.x[d] = w.x[d].reverse_bits();
                w.seeds[d] = scramble_seed(seed, d);
            }
        }
        w
    }

    /// Moves to the next index: one XOR per coordinate.
    #[inline]
    pub(super) fn advance(&mut self) {
        self.n += 1;
        let k = self.n.trailing_zeros() as usize;
        let table = if self.scramble {
            &BY_BIT_REVERSED
        } else {
            &BY_BIT
        };
        let v = &table[k][..self.dims];
        for (x, v) in self.x[..self.dims].iter_mut().zip(v) {
            *x ^= v;
        }
    }

    /// Coordinate `d` of the current point in the unit interval.
    #[inline]
    pub(super) fn coord(&self, d: usize) -> f64 {
        if self.scramble {
            scrambled_unit(self.x[d], self.seeds[d])
        } else {
            f64::from(self.x[d]) * TWO_M32
        }
    }

    /// All coordinates of the current point into `out` (`out.len() ==
    /// dims`).
    #[inline]
    pub(super) fn write(&self, out: &mut [f64]) {
        let x = &self.x[..self.dims];
        if self.scramble {
            scrambled_row(x, &self.seeds[..self.dims], out);
        } else {
            for (o, &x) in out.iter_mut().zip(x) {
                *o = f64::from(x) * TWO_M32;
            }
        }
    }
}

/// Scrambled unit coordinates of bit-reversed fractions: a branch-free loop
/// the compiler turns into SIMD code (the bit reversals and the
/// Laine–Karras multiplications across the dimensions), compiled for AVX2
/// too and chosen at run time; the same integer operations and exact
/// conversions in every version, so the same bits.
#[multiversion::multiversion(targets("x86_64+avx512f+avx512vl", "x86_64+avx2"))]
fn scrambled_row(reversed: &[u32], seeds: &[u32], out: &mut [f64]) {
    for ((o, &x), &s) in out.iter_mut().zip(reversed).zip(seeds) {
        *o = scrambled_unit(x, s);
    }
}
