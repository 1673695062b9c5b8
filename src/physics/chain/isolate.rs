//! The stationary points of |X_j|² isolated on its factored form.
//!
//! The derivation, the numerical care and its limits are in
//! docs/chain-isolate.md.

use super::MAX_DOFS;

/// The most pairs (n poles, n − 1 zeros) and real roots (2n poles, 2n − 2
/// zeros of minors, n links) of one model.
const MAX_PAIRS: usize = 2 * MAX_DOFS;
const MAX_REALS: usize = 5 * MAX_DOFS;

/// Terms evaluated side by side. Each lane keeps its own sums, added up at
/// the end, so that the loops over the terms vectorize (a single running sum
/// would fix the order of the additions and keep them scalar); the order is
/// the same whatever the instruction set, and so are the results.
const LANES: usize = 8;
const PAIR_BLOCKS: usize = MAX_PAIRS / LANES;
const REAL_BLOCKS: usize = MAX_REALS / LANES;
const _: () = assert!(MAX_PAIRS.is_multiple_of(LANES) && MAX_REALS.is_multiple_of(LANES));

/// One value per lane.
type Block = [f64; LANES];

/// The most maxima one model reports (more, and it declines).
const MAX_MAXIMA: usize = 2 * MAX_PAIRS;

/// The most intervals examined before the model gives up.
const BUDGET: usize = 4000;

/// Relative rounding allowed for each term of a sum of terms.
const ROUNDING: f64 = 1e-13;

/// A zero this close (relative) to a pole is taken to cancel it.
const CANCELS: f64 = 1e-8;

/// The conjugate pairs of roots, field by field, [`LANES`] to a block: the
/// term of pair i is ±2(s − a)/((s − a)² + b²), + for a zero (`pos` 1) and −
/// for a pole (`neg` 1). Past the last pair both are 0, and the padding
/// (a = 0, b = 1) keeps every value finite, so those lanes add exactly 0.
#[derive(Clone, Debug)]
struct Pairs {
    a: [Block; PAIR_BLOCKS],
    b: [Block; PAIR_BLOCKS],
    /// b², and the extremes of τ (±1/b) and of τ' (2/b² and −1/(4b²), at
    /// s = a ± √3 b), computed once.
    b2: [Block; PAIR_BLOCKS],
    inv_b: [Block; PAIR_BLOCKS],
    slope_max: [Block; PAIR_BLOCKS],
    slope_min: [Block; PAIR_BLOCKS],
    sqrt3_b: [Block; PAIR_BLOCKS],
    pos: [Block; PAIR_BLOCKS],
    neg: [Block; PAIR_BLOCKS],
    len: usize,
}

/// The real roots, as [`Pairs`]: the term of root i is ±1/(s − ρ), ρ < 0
/// (padding ρ = −1).
#[derive(Clone, Debug)]
struct Reals {
    rho: [Block; REAL_BLOCKS],
    pos: [Block; REAL_BLOCKS],
    neg: [Block; REAL_BLOCKS],
    len: usize,
}

/// Entry i of a field.
#[inline(always)]
fn at(field: &[Block], i: usize) -> f64 {
    field[i / LANES][i % LANES]
}

/// Sets entry i of a field.
fn set(field: &mut [Block], i: usize, value: f64) {
    field[i / LANES][i % LANES] = value;
}

#[inline(always)]
fn min(x: f64, y: f64) -> f64 {
    if x < y { x } else { y }
}

#[inline(always)]
fn max(x: f64, y: f64) -> f64 {
    if x > y { x } else { y }
}

/// Whether [x0, x1] contains c.
#[inline(always)]
fn spans(x0: f64, x1: f64, c: f64) -> bool {
    x0 <= c && c <= x1
}

/// Lower and upper bounds, with the sums of the magnitudes of the terms that
/// make them (for the rounding allowance).
#[derive(Clone, Copy, Debug, Default)]
struct Bounds {
    lo: f64,
    hi: f64,
    lo_mag: f64,
    hi_mag: f64,
}

impl Bounds {
    /// Whether 0 is outside the bounds, rounding allowed for.
    fn excludes_zero(&self) -> bool {
        self.lo - ROUNDING * self.lo_mag > 0.0 || self.hi + ROUNDING * self.hi_mag < 0.0
    }
}

/// [`Bounds`] summed lane by lane.
#[derive(Clone, Copy, Default)]
struct LaneBounds {
    lo: Block,
    hi: Block,
    lo_mag: Block,
    hi_mag: Block,
}

impl LaneBounds {
    /// Adds the range (lo, hi) of a term to lane l, with its sign: (lo, hi)
    /// for a zero (pos = 1), (−hi, −lo) for a pole (neg = 1), nothing for
    /// padding.
    #[inline(always)]
    fn add(&mut self, l: usize, (lo, hi): (f64, f64), pos: f64, neg: f64) {
        let (lo, hi) = (pos * lo - neg * hi, pos * hi - neg * lo);
        self.lo[l] += lo;
        self.hi[l] += hi;
        self.lo_mag[l] += lo.abs();
        self.hi_mag[l] += hi.abs();
    }

    /// The lanes' sums, with `first` (added first).
    #[inline(always)]
    fn total(&self, first: Bounds) -> Bounds {
        let mut b = first;
        for l in 0..LANES {
            b.lo += self.lo[l];
            b.hi += self.hi[l];
            b.lo_mag += self.lo_mag[l];
            b.hi_mag += self.hi_mag[l];
        }
        b
    }
}

/// The bounds of one term outside the lanes (the weight's q/s).
fn scalar(lo: f64, hi: f64) -> Bounds {
    Bounds {
        lo,
        hi,
        lo_mag: lo.abs(),
        hi_mag: hi.abs(),
    }
}

/// g(s) = d ln(s^q |X_j|²)/ds as a sum of terms (module doc).
#[derive(Clone, Debug)]
pub(super) struct Model {
    pairs: Pairs,
    reals: Reals,
    q: f64,
    /// q + (roots of A_j) − (roots of B): the limit of s·g(s).
    degree: f64,
}

/// A maximum of u isolated: the interval (s0, s1) and the root of g in it.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(super) struct Maximum {
    pub(super) s0: f64,
    pub(super) s1: f64,
    pub(super) s: f64,
}

impl Model {
    /// The model of u = s^q · (constant), to which [`Model::zero`] and
    /// [`Model::pole`] add the roots.
    pub(super) fn new(q: u32) -> Model {
        let (zero, one) = ([[0.0; LANES]; PAIR_BLOCKS], [[1.0; LANES]; PAIR_BLOCKS]);
        Model {
            pairs: Pairs {
                a: zero,
                b: one,
                b2: one,
                inv_b: one,
                slope_max: [[2.0; LANES]; PAIR_BLOCKS],
                slope_min: [[-0.25; LANES]; PAIR_BLOCKS],
                sqrt3_b: [[3f64.sqrt(); LANES]; PAIR_BLOCKS],
                pos: zero,
                neg: zero,
                len: 0,
            },
            reals: Reals {
                rho: [[-1.0; LANES]; REAL_BLOCKS],
                pos: [[0.0; LANES]; REAL_BLOCKS],
                neg: [[0.0; LANES]; REAL_BLOCKS],
                len: 0,
            },
            q: q as f64,
            degree: q as f64,
        }
    }

    /// A zero λ = re + i im of N_j (of a pair, only the one with im > 0 is
    /// given; one with im < 0 is skipped). False when the model declines it.
    pub(super) fn zero(&mut self, re: f64, im: f64) -> bool {
        self.push(re, im, 1.0)
    }

    /// A pole λ = re + i im of the chain (as for [`Model::zero`]).
    pub(super) fn pole(&mut self, re: f64, im: f64) -> bool {
        self.push(re, im, -1.0)
    }

    fn push(&mut self, re: f64, im: f64, sign: f64) -> bool {
        if !(re.is_finite() && im.is_finite()) {
            return false;
        }
        let (pos, neg) = if sign > 0.0 { (1.0, 0.0) } else { (0.0, 1.0) };
        if im > 0.0 {
            let b = 2.0 * re.abs() * im;
            let i = self.pairs.len;
            let p = &mut self.pairs;
            if !(b > 0.0) || i == MAX_PAIRS {
                return false;
            }
            set(&mut p.a, i, im * im - re * re);
            set(&mut p.b, i, b);
            set(&mut p.b2, i, b * b);
            set(&mut p.inv_b, i, 1.0 / b);
            set(&mut p.slope_max, i, 2.0 / (b * b));
            set(&mut p.slope_min, i, -0.25 / (b * b));
            set(&mut p.sqrt3_b, i, 3f64.sqrt() * b);
            set(&mut p.pos, i, pos);
            set(&mut p.neg, i, neg);
            p.len += 1;
            self.degree += 2.0 * sign;
        } else if im == 0.0 {
            let rho = -re * re;
            let i = self.reals.len;
            let r = &mut self.reals;
            if !(rho < 0.0) || i == MAX_REALS {
                return false;
            }
            set(&mut r.rho, i, rho);
            set(&mut r.pos, i, pos);
            set(&mut r.neg, i, neg);
            r.len += 1;
            self.degree += sign;
        }
        true
    }

    /// Whether some zero is within [`CANCELS`] of a pole.
    fn cancels(&self) -> bool {
        let (p, r) = (&self.pairs, &self.reals);
        let near = |x: f64, y: f64, scale: f64| (x - y).abs() <= CANCELS * scale;
        let pair_zeros = (0..p.len).filter(|&i| at(&p.pos, i) > 0.0);
        let real_zeros = (0..r.len).filter(|&i| at(&r.pos, i) > 0.0);
        pair_zeros.clone().any(|z| {
            (0..p.len).filter(|&i| at(&p.neg, i) > 0.0).any(|k| {
                let scale = at(&p.a, k).abs() + at(&p.b, k);
                near(at(&p.a, z), at(&p.a, k), scale) && near(at(&p.b, z), at(&p.b, k), scale)
            })
        }) || real_zeros.clone().any(|z| {
            (0..r.len)
                .filter(|&i| at(&r.neg, i) > 0.0)
                .any(|k| near(at(&r.rho, z), at(&r.rho, k), at(&r.rho, k).abs()))
        })
    }

    /// (g(s), g'(s), the sum of the magnitudes of the terms of g).
    #[inline(always)]
    fn eval(&self, s: f64) -> (f64, f64, f64) {
        let (mut g, mut dg, mut mag) = ([0.0; LANES], [0.0; LANES], [0.0; LANES]);
        let p = &self.pairs;
        for k in 0..p.len.div_ceil(LANES) {
            for l in 0..LANES {
                let (sign, on) = (p.pos[k][l] - p.neg[k][l], p.pos[k][l] + p.neg[k][l]);
                let (x, b2) = (s - p.a[k][l], p.b2[k][l]);
                let r = 1.0 / (x * x + b2);
                let t = 2.0 * x * r;
                g[l] += sign * t;
                dg[l] += sign * 2.0 * (b2 - x * x) * r * r;
                mag[l] += on * t.abs();
            }
        }
        let r = &self.reals;
        for k in 0..r.len.div_ceil(LANES) {
            for l in 0..LANES {
                let (sign, on) = (r.pos[k][l] - r.neg[k][l], r.pos[k][l] + r.neg[k][l]);
                let t = 1.0 / (s - r.rho[k][l]);
                g[l] += sign * t;
                dg[l] -= sign * t * t;
                mag[l] += on * t;
            }
        }
        let (mut g_sum, mut dg_sum, mut mag_sum) = if self.q > 0.0 {
            (self.q / s, -self.q / (s * s), self.q / s)
        } else {
            (0.0, 0.0, 0.0)
        };
        for l in 0..LANES {
            g_sum += g[l];
            dg_sum += dg[l];
            mag_sum += mag[l];
        }
        (g_sum, dg_sum, mag_sum)
    }

    /// The sign of g at s (+1 or −1); `None` within rounding of 0.
    #[inline(always)]
    fn sign_at(&self, s: f64) -> Option<f64> {
        let (g, _, mag) = self.eval(s);
        if g.abs() > ROUNDING * mag {
            Some(g.signum())
        } else {
            None
        }
    }

    /// Bounds of g, of g' and of s·g over [s0, s1] (0 ≤ s0 < s1 < ∞).
    #[inline(always)]
    fn bounds(&self, s0: f64, s1: f64) -> [Bounds; 3] {
        let (mut g, mut dg, mut sg) = (
            LaneBounds::default(),
            LaneBounds::default(),
            LaneBounds::default(),
        );
        let p = &self.pairs;
        for k in 0..p.len.div_ceil(LANES) {
            for l in 0..LANES {
                let (a, b, b2) = (p.a[k][l], p.b[k][l], p.b2[k][l]);
                let (pos, neg) = (p.pos[k][l], p.neg[k][l]);
                let (x0, x1) = (s0 - a, s1 - a);
                let (r0, r1) = (1.0 / (x0 * x0 + b2), 1.0 / (x1 * x1 + b2));
                let (t0, t1) = (2.0 * x0 * r0, 2.0 * x1 * r1);
                // τ is monotone but for its extremes ±1/b at x = ±b.
                let hi = if spans(x0, x1, b) {
                    p.inv_b[k][l]
                } else {
                    max(t0, t1)
                };
                let lo = if spans(x0, x1, -b) {
                    -p.inv_b[k][l]
                } else {
                    min(t0, t1)
                };
                g.add(l, (lo, hi), pos, neg);
                // s·τ = 2x²/(x² + b²) + a·τ: the first part is 2 − 2b² r,
                // monotone in |x|, least (0) at x = 0.
                let (p0, p1) = (2.0 - 2.0 * b2 * r0, 2.0 - 2.0 * b2 * r1);
                let across = spans(x0, x1, 0.0);
                let plo = if across { 0.0 } else { min(p0, p1) };
                let (alo, ahi) = (a * lo, a * hi);
                sg.add(
                    l,
                    (plo + min(alo, ahi), max(p0, p1) + max(alo, ahi)),
                    pos,
                    neg,
                );
                // τ' is monotone but for its extremes 2/b² at x = 0 and
                // −1/(4b²) at x = ±√3 b.
                let (d0, d1) = (
                    2.0 * (b2 - x0 * x0) * r0 * r0,
                    2.0 * (b2 - x1 * x1) * r1 * r1,
                );
                let hi = if across {
                    p.slope_max[k][l]
                } else {
                    max(d0, d1)
                };
                let c = p.sqrt3_b[k][l];
                let lo = if spans(x0, x1, c) || spans(x0, x1, -c) {
                    p.slope_min[k][l]
                } else {
                    min(d0, d1)
                };
                dg.add(l, (lo, hi), pos, neg);
            }
        }
        let r = &self.reals;
        for k in 0..r.len.div_ceil(LANES) {
            for l in 0..LANES {
                let (rho, pos, neg) = (r.rho[k][l], r.pos[k][l], r.neg[k][l]);
                let (t0, t1) = (1.0 / (s0 - rho), 1.0 / (s1 - rho));
                g.add(l, (t1, t0), pos, neg);
                dg.add(l, (-t0 * t0, -t1 * t1), pos, neg);
                // s/(s − ρ) increases (ρ < 0).
                sg.add(l, (s0 * t0, s1 * t1), pos, neg);
            }
        }
        let (g0, dg0) = if self.q > 0.0 {
            let (inv0, inv1) = (1.0 / s0, 1.0 / s1);
            (
                scalar(self.q * inv1, self.q * inv0),
                scalar(-self.q * inv0 * inv0, -self.q * inv1 * inv1),
            )
        } else {
            (Bounds::default(), Bounds::default())
        };
        [g.total(g0), dg.total(dg0), sg.total(scalar(self.q, self.q))]
    }

    /// Whether the mean-value form g(m) + g'([s0, s1])·[−h, h] (m the
    /// midpoint, h the half-width) excludes 0: much tighter than the sum of
    /// the terms' ranges on a short interval, where they nearly cancel.
    #[inline(always)]
    fn mean_value_excludes_zero(&self, s0: f64, s1: f64, dg: &Bounds) -> bool {
        let (m, h) = (0.5 * (s0 + s1), 0.5 * (s1 - s0));
        let (g, _, mag) = self.eval(m);
        let slope = (dg.lo - ROUNDING * dg.lo_mag)
            .abs()
            .max((dg.hi + ROUNDING * dg.hi_mag).abs());
        // h·slope rounds once more: a relative allowance covers it.
        g.abs() - ROUNDING * mag > h * slope * (1.0 + 1e-12)
    }

    /// Whether s·g(s) < 0 on [s_tail, ∞), bounded term by term (module doc).
    fn tail_negative(&self, s_tail: f64) -> bool {
        let mut sg = LaneBounds::default();
        let p = &self.pairs;
        for k in 0..p.len.div_ceil(LANES) {
            for l in 0..LANES {
                // s·τ = 2x²/(x² + b²) + a·2x/(x² + b²), x = s − a ≥ x0 > b.
                let (a, x0, b2) = (p.a[k][l], s_tail - p.a[k][l], p.b2[k][l]);
                let r = 1.0 / (x0 * x0 + b2);
                let c0 = 2.0 * x0 * r;
                let (alo, ahi) = (min(a * c0, 0.0), max(a * c0, 0.0));
                let range = (2.0 * x0 * x0 * r + alo, 2.0 + ahi);
                sg.add(l, range, p.pos[k][l], p.neg[k][l]);
            }
        }
        let r = &self.reals;
        for k in 0..r.len.div_ceil(LANES) {
            for l in 0..LANES {
                // s/(s − ρ) increases from s_tail/(s_tail − ρ) to 1 (ρ < 0).
                let range = (s_tail / (s_tail - r.rho[k][l]), 1.0);
                sg.add(l, range, r.pos[k][l], r.neg[k][l]);
            }
        }
        let sg = sg.total(scalar(self.q, self.q));
        sg.hi + ROUNDING * sg.hi_mag < 0.0
    }

    /// The maxima of u on s > 0, in ascending order, to `out`; `None`, and
    /// nothing to `out`, when the model declines (module doc).
    pub(super) fn maxima(&self, mut out: impl FnMut(Maximum)) -> Option<()> {
        let mut found = [Maximum::default(); MAX_MAXIMA];
        let count = maxima_into(self, &mut found)?;
        found[..count].iter().for_each(|&m| out(m));
        Some(())
    }

    /// The root of g in (s0, s1), where g(s0) > 0 > g(s1): Newton, bisecting
    /// whenever it would leave the shrinking bracket.
    #[inline(always)]
    fn root(&self, mut s0: f64, mut s1: f64) -> f64 {
        let mut s = 0.5 * (s0 + s1);
        for _ in 0..200 {
            let (g, dg, _) = self.eval(s);
            let newton = s - g / dg;
            // Converged when Newton's own step is below rounding (the
            // computed g at the root has a random sign).
            if g == 0.0 || (newton - s).abs() <= 1e-15 * s {
                return newton;
            }
            if g > 0.0 {
                s0 = s;
            } else {
                s1 = s;
            }
            s = if newton > s0 && newton < s1 {
                newton
            } else {
                0.5 * (s0 + s1)
            };
            if s1 - s0 <= 1e-15 * s1 {
                return s;
            }
        }
        s
    }
}

/// [`Model::maxima`] into `found`, with their number: compiled for AVX-512
/// and AVX2 besides the baseline, chosen at run time, so that the terms'
/// loops run eight or four lanes at a time (same results: the same operations
/// in the same order, no fused multiply-adds).
#[multiversion::multiversion(targets("x86_64+avx512f+avx512dq+avx512vl", "x86_64+avx2"))]
fn maxima_into(model: &Model, found: &mut [Maximum; MAX_MAXIMA]) -> Option<usize> {
    if model.degree >= 0.0 || model.cancels() {
        return None;
    }
    let (p, r) = (&model.pairs, &model.reals);
    let mut reach = 0.0f64;
    for i in 0..p.len {
        reach = reach.max(at(&p.a, i).abs() + at(&p.b, i));
    }
    for i in 0..r.len {
        reach = reach.max(-at(&r.rho, i));
    }
    // The bound tightens as s_tail grows (each term tends to its limit).
    let mut s_tail = 4.0 * reach;
    if !(s_tail > 0.0 && s_tail.is_finite()) {
        return None;
    }
    let mut doublings = 0;
    while !model.tail_negative(s_tail) {
        doublings += 1;
        if doublings > 12 {
            return None;
        }
        s_tail *= 2.0;
    }
    // The breakpoints, ascending: the intervals start between them.
    let mut breaks = [0.0; 3 * MAX_PAIRS + 1];
    let mut nb = 0;
    breaks[nb] = s_tail;
    nb += 1;
    for i in 0..p.len {
        let (a, b) = (at(&p.a, i), at(&p.b, i));
        for s in [a - b, a, a + b] {
            if s > 0.0 && s < s_tail {
                breaks[nb] = s;
                nb += 1;
            }
        }
    }
    let breaks = &mut breaks[..nb];
    breaks.sort_unstable_by(f64::total_cmp);
    let mut count = 0;
    let mut stack = [(0.0, 0.0); 128];
    let mut budget = BUDGET;
    let mut start = 0.0;
    for &end in breaks.iter() {
        if end <= start {
            continue;
        }
        stack[0] = (start, end);
        let mut top = 1;
        while top > 0 {
            top -= 1;
            let (s0, s1) = stack[top];
            budget = budget.checked_sub(1)?;
            let [g, dg, sg] = model.bounds(s0, s1);
            if g.excludes_zero()
                || sg.excludes_zero()
                || model.mean_value_excludes_zero(s0, s1, &dg)
            {
                continue;
            }
            if dg.excludes_zero() {
                // g is monotone: one root when its ends differ in sign.
                let (g0, g1) = (model.sign_at(s0)?, model.sign_at(s1)?);
                if g0 > 0.0 && g1 < 0.0 {
                    *found.get_mut(count)? = Maximum {
                        s0,
                        s1,
                        s: model.root(s0, s1),
                    };
                    count += 1;
                }
                continue;
            }
            // Halved, or geometrically where it spans decades (the tail).
            let mid = if s1 > 4.0 * s0 && s0 > 0.0 {
                (s0 * s1).sqrt()
            } else {
                0.5 * (s0 + s1)
            };
            if !(mid > s0 && mid < s1) || s1 - s0 <= ROUNDING * s1 || top + 2 > stack.len() {
                return None;
            }
            // The left half on top: the maxima come out ascending.
            stack[top] = (mid, s1);
            stack[top + 1] = (s0, mid);
            top += 2;
        }
        start = end;
    }
    Some(count)
}

#[cfg(test)]
mod tests {
    use super::super::tests::Rng;
    use super::*;
    use faer::c64;

    /// ln u(s) straight from the factors (not from their derivatives), at a
    /// complex s for the complex-step derivative.
    fn ln_u(roots: &[(f64, f64, f64)], q: u32, s: c64) -> c64 {
        let mut v = s.ln() * q as f64;
        for &(re, im, sign) in roots {
            let factor = if im > 0.0 {
                let (a, b) = (im * im - re * re, 2.0 * re.abs() * im);
                (s - a) * (s - a) + b * b
            } else {
                s + re * re
            };
            v += factor.ln() * sign;
        }
        v
    }

    /// d ln u/ds by the complex step: exact to rounding, and independent of
    /// the model's sum of terms.
    fn slope(roots: &[(f64, f64, f64)], q: u32, s: f64) -> f64 {
        let h = 1e-20 * s;
        ln_u(roots, q, c64::new(s, h)).im / h
    }

    /// The local maxima of ln u on a dense logarithmic grid of s, refined by
    /// bisection on the sign of the complex-step slope: an independent count
    /// and location.
    fn scanned_maxima(roots: &[(f64, f64, f64)], q: u32) -> Vec<f64> {
        let points = 100_000;
        let s_at = |i: usize| 1e-3 * (1e6f64).powf(i as f64 / points as f64);
        let v: Vec<f64> = (0..=points)
            .map(|i| ln_u(roots, q, c64::new(s_at(i), 0.0)).re)
            .collect();
        let mut out = vec![];
        for i in 1..points {
            if v[i] > v[i - 1] && v[i] >= v[i + 1] {
                let (mut lo, mut hi) = (s_at(i - 1), s_at(i + 1));
                for _ in 0..100 {
                    let mid = 0.5 * (lo + hi);
                    if slope(roots, q, mid) > 0.0 {
                        lo = mid;
                    } else {
                        hi = mid;
                    }
                }
                out.push(0.5 * (lo + hi));
            }
        }
        out
    }

    #[test]
    fn the_maxima_of_random_models_match_a_dense_scan() {
        // Seeded models of 1 to 6 pole pairs (ζ from 1e−3 to 0.5, some real
        // poles), fewer zeros (pairs and real ones), q = 0 or 2: the isolated
        // maxima are those a dense scan of u itself finds, to 1e−12; a model
        // that declines is counted, and must be rare.
        let mut rng = Rng(0x5eed);
        let (mut checked, mut declined) = (0, 0);
        for case in 0..300 {
            let mut roots = vec![];
            let poles = 1 + case % 6;
            let mut model = Model::new(if case % 5 == 4 { 2 } else { 0 });
            for sign in [-1.0, 1.0] {
                let count = if sign < 0.0 { poles } else { case % poles };
                for _ in 0..count {
                    let w = 0.2 + 3.0 * rng.uniform(0.0, 1.0);
                    let zeta = 10f64.powf(-3.0 + 2.7 * rng.uniform(0.0, 1.0));
                    let (re, im) = (-zeta * w, w * (1.0 - zeta * zeta).sqrt());
                    roots.push((re, im, sign));
                    if sign < 0.0 {
                        assert!(model.pole(re, im));
                    } else {
                        assert!(model.zero(re, im));
                    }
                }
                if rng.uniform(0.0, 1.0) < 0.5 {
                    let re = -0.5 - 5.0 * rng.uniform(0.0, 1.0);
                    roots.push((re, 0.0, sign));
                    assert!(if sign < 0.0 {
                        model.pole(re, 0.0)
                    } else {
                        model.zero(re, 0.0)
                    });
                }
            }
            let mut found = vec![];
            if model.maxima(|x| found.push(x)).is_none() {
                // A supremum at w → ∞ is declined by design; count the rest.
                if model.degree < 0.0 {
                    declined += 1;
                }
                continue;
            }
            let q = model.q as u32;
            let scanned = scanned_maxima(&roots, q);
            let what = format!(
                "case {case}: {found:?} vs {scanned:?} {:?} {:?} {:?}",
                found.iter().map(|x| model.eval(x.s)).collect::<Vec<_>>(),
                scanned
                    .iter()
                    .map(|&x| (model.eval(x), slope(&roots, q, x)))
                    .collect::<Vec<_>>(),
                roots
            );
            assert_eq!(found.len(), scanned.len(), "{what}");
            for (x, &s) in found.iter().zip(&scanned) {
                assert!(x.s0 < x.s && x.s < x.s1, "{what}");
                assert!((x.s - s).abs() <= 1e-12 * s, "{what}");
            }
            checked += 1;
        }
        assert!(
            declined * 20 < checked,
            "declined {declined}, checked {checked}"
        );
    }

    #[test]
    fn the_model_declines_what_it_cannot_decide() {
        // An undamped pole.
        assert!(!Model::new(0).pole(0.0, 1.0));
        // A zero on a pole.
        let mut model = Model::new(0);
        assert!(model.pole(-0.01, 1.0) && model.pole(-0.02, 2.0) && model.zero(-0.01, 1.0));
        assert!(model.maxima(|_| {}).is_none());
        // A limit at w → ∞ (a weight as strong as the poles).
        let mut model = Model::new(2);
        assert!(model.pole(-0.01, 1.0));
        assert!(model.maxima(|_| {}).is_none());
        // A maximum exactly on a breakpoint (one pole pair: at s = a, where g
        // is 0 within rounding).
        let mut model = Model::new(0);
        assert!(model.pole(-0.05, 1.0));
        assert!(model.maxima(|_| {}).is_none());
    }
}
