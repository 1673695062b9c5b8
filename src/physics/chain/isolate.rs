//! The stationary points of |X_j|² isolated on its factored form.
//!
//! With the poles λ of the chain (the roots of D = det Z(λ)) and the zeros of
//! N_j (the roots of the minors and links it is made of, [`super::poly`]),
//! every factor of |X_j(w)|² = |N_j(iw)|² / |D(iw)|² is simple on s = w²:
//!
//! ```text
//! a real root λ = x:             |iw − x|² = s − ρ,               ρ = −x²,
//! a pair λ, λ̄ = x ± iy (y > 0):  |iw − λ|² |iw − λ̄|² = (s − a)² + b²,   a = y² − x²,  b = 2|x| y,
//! ```
//!
//! so the logarithmic derivative of u = s^q |X_j|² is a short sum of simple
//! terms, each cheap and accurate to a few ulps:
//!
//! ```text
//! g(s) = d ln u / ds = q/s + Σ_zeros τ(s) − Σ_poles τ(s),
//! τ(s) = 2(s − a) / ((s − a)² + b²)  (pair),   1/(s − ρ)  (real root).
//! ```
//!
//! g has the sign of P_j on s > 0 (u > 0 there, the factors do not vanish),
//! so its roots are the stationary points. They are **isolated** by interval
//! bounds: over an interval each term's range is known in closed form (τ of a
//! pair is monotone but for its extremes ±1/b at s = a ± b, its derivative but
//! for 2/b² at s = a and −1/(4b²) at s = a ± √3 b; a real root's τ and τ' are
//! monotone), so the sum of the ranges bounds g and g'. An interval where the
//! bound of g excludes 0 holds no stationary point; one where the bound of
//! g' excludes 0 holds one exactly when g changes sign between its ends. Other
//! intervals are halved, starting from the breakpoints a − b, a, a + b of
//! every pair (τ is monotone between a ± b, steepest at a). Beyond some S ≥ 4 max(|a| + b, |ρ|) (doubled until it works)
//! the sign of s·g, which tends to q + deg A_j − deg B < 0, is bounded the
//! same way.
//!
//! Each interval holding a maximum yields the root of g in it (Newton kept in
//! the interval); [`super::peaks`] polishes it on the exact response and
//! checks that it stays there. The model is as accurate as its poles and
//! zeros: the poles from faer's eigensolver on the state matrix (backward
//! stable: a few ulps of |λ| each), the zeros of a minor from the companion
//! matrix of its continuant in μ (`poly::minor_roots`), where a lightly
//! damped pair is 2ω apart, not clustered as it is in s. The count it gives
//! is exact for the model; the tests compare it with the search from every
//! source and with dense scans. Where it could mislead, it declines: an undamped
//! pole or zero (b = 0), a zero within 1e−8 of a pole (a mode that mass j
//! does not feel, which cancels), an interval narrower than rounding, an end
//! where g is within rounding of 0, or a supremum at w → ∞ (q + deg A_j −
//! deg B ≥ 0). Then the peak search takes its other sources.

use super::MAX_DOFS;

/// The most pairs (n poles, n − 1 zeros) and real roots (2n poles, 2n − 2
/// zeros of minors, n links) of one model.
const MAX_PAIRS: usize = 2 * MAX_DOFS;
const MAX_REALS: usize = 5 * MAX_DOFS;

/// The most intervals examined before the model gives up.
const BUDGET: usize = 4000;

/// Relative rounding allowed for each term of a sum of terms.
const ROUNDING: f64 = 1e-13;

/// A zero this close (relative) to a pole is taken to cancel it.
const CANCELS: f64 = 1e-8;

/// A conjugate pair of roots: sign · 2(s − a)/((s − a)² + b²).
#[derive(Clone, Copy, Debug, Default)]
struct Pair {
    a: f64,
    b: f64,
    sign: f64,
    /// b², and the extremes of τ (±1/b) and of τ' (2/b² and −1/(4b²), at
    /// s = a ± √3 b), computed once.
    b2: f64,
    inv_b: f64,
    slope_max: f64,
    slope_min: f64,
    sqrt3_b: f64,
}

/// A real root: sign / (s − ρ), ρ < 0.
#[derive(Clone, Copy, Debug, Default)]
struct Real {
    rho: f64,
    sign: f64,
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
    fn add(&mut self, (lo, hi): (f64, f64), sign: f64) {
        let (lo, hi) = if sign > 0.0 { (lo, hi) } else { (-hi, -lo) };
        self.lo += lo;
        self.hi += hi;
        self.lo_mag += lo.abs();
        self.hi_mag += hi.abs();
    }

    /// Whether 0 is outside the bounds, rounding allowed for.
    fn excludes_zero(&self) -> bool {
        self.lo - ROUNDING * self.lo_mag > 0.0 || self.hi + ROUNDING * self.hi_mag < 0.0
    }
}

/// g(s) = d ln(s^q |X_j|²)/ds as a sum of terms (module doc).
#[derive(Clone, Debug)]
pub(super) struct Model {
    pairs: [Pair; MAX_PAIRS],
    np: usize,
    reals: [Real; MAX_REALS],
    nr: usize,
    q: f64,
    /// q + (roots of A_j) − (roots of B): the limit of s·g(s).
    degree: f64,
}

/// A maximum of u isolated: the interval (s0, s1) and the root of g in it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Maximum {
    pub(super) s0: f64,
    pub(super) s1: f64,
    pub(super) s: f64,
}

impl Model {
    /// The model of u = s^q · (constant), to which [`Model::zero`] and
    /// [`Model::pole`] add the roots.
    pub(super) fn new(q: u32) -> Model {
        Model {
            pairs: [Pair::default(); MAX_PAIRS],
            np: 0,
            reals: [Real::default(); MAX_REALS],
            nr: 0,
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
        if im > 0.0 {
            let b = 2.0 * re.abs() * im;
            if !(b > 0.0) || self.np == MAX_PAIRS {
                return false;
            }
            self.pairs[self.np] = Pair {
                a: im * im - re * re,
                b,
                sign,
                b2: b * b,
                inv_b: 1.0 / b,
                slope_max: 2.0 / (b * b),
                slope_min: -0.25 / (b * b),
                sqrt3_b: 3f64.sqrt() * b,
            };
            self.np += 1;
            self.degree += 2.0 * sign;
        } else if im == 0.0 {
            let rho = -re * re;
            if !(rho < 0.0) || self.nr == MAX_REALS {
                return false;
            }
            self.reals[self.nr] = Real { rho, sign };
            self.nr += 1;
            self.degree += sign;
        }
        true
    }

    /// Whether some zero is within [`CANCELS`] of a pole.
    fn cancels(&self) -> bool {
        let pairs = &self.pairs[..self.np];
        let reals = &self.reals[..self.nr];
        let near = |x: f64, y: f64, scale: f64| (x - y).abs() <= CANCELS * scale;
        pairs.iter().filter(|z| z.sign > 0.0).any(|z| {
            pairs.iter().filter(|p| p.sign < 0.0).any(|p| {
                let scale = p.a.abs() + p.b;
                near(z.a, p.a, scale) && near(z.b, p.b, scale)
            })
        }) || reals.iter().filter(|z| z.sign > 0.0).any(|z| {
            reals
                .iter()
                .filter(|p| p.sign < 0.0)
                .any(|p| near(z.rho, p.rho, p.rho.abs()))
        })
    }

    /// (g(s), g'(s), the sum of the magnitudes of the terms of g).
    fn eval(&self, s: f64) -> (f64, f64, f64) {
        let (mut g, mut dg, mut mag) = if self.q > 0.0 {
            (self.q / s, -self.q / (s * s), self.q / s)
        } else {
            (0.0, 0.0, 0.0)
        };
        for p in &self.pairs[..self.np] {
            let x = s - p.a;
            let r = 1.0 / (x * x + p.b2);
            let t = 2.0 * x * r;
            g += p.sign * t;
            dg += p.sign * 2.0 * (p.b2 - x * x) * r * r;
            mag += t.abs();
        }
        for p in &self.reals[..self.nr] {
            let t = 1.0 / (s - p.rho);
            g += p.sign * t;
            dg -= p.sign * t * t;
            mag += t;
        }
        (g, dg, mag)
    }

    /// The sign of g at s (+1 or −1); `None` within rounding of 0.
    fn sign_at(&self, s: f64) -> Option<f64> {
        let (g, _, mag) = self.eval(s);
        if g.abs() > ROUNDING * mag {
            Some(g.signum())
        } else {
            None
        }
    }

    /// Bounds of g and of g' over [s0, s1] (0 ≤ s0 < s1 < ∞).
    fn bounds(&self, s0: f64, s1: f64) -> [Bounds; 3] {
        let (mut g, mut dg, mut sg) = (Bounds::default(), Bounds::default(), Bounds::default());
        sg.add((self.q, self.q), 1.0);
        if self.q > 0.0 {
            let (inv0, inv1) = (1.0 / s0, 1.0 / s1);
            g.add((self.q * inv1, self.q * inv0), 1.0);
            dg.add((-self.q * inv0 * inv0, -self.q * inv1 * inv1), 1.0);
        }
        for p in &self.pairs[..self.np] {
            let (x0, x1, b, b2) = (s0 - p.a, s1 - p.a, p.b, p.b2);
            let (r0, r1) = (1.0 / (x0 * x0 + b2), 1.0 / (x1 * x1 + b2));
            let (t0, t1) = (2.0 * x0 * r0, 2.0 * x1 * r1);
            let (mut lo, mut hi) = (t0.min(t1), t0.max(t1));
            if x0 <= b && b <= x1 {
                hi = p.inv_b;
            }
            if x0 <= -b && -b <= x1 {
                lo = -p.inv_b;
            }
            g.add((lo, hi), p.sign);
            // s·τ = 2x²/(x² + b²) + a·τ: the first part is 2 − 2b² r,
            // monotone in |x|.
            let (p0, p1) = (2.0 - 2.0 * b2 * r0, 2.0 - 2.0 * b2 * r1);
            let (plo, phi) = if x0 <= 0.0 && 0.0 <= x1 {
                (0.0, p0.max(p1))
            } else {
                (p0.min(p1), p0.max(p1))
            };
            let (alo, ahi) = if p.a >= 0.0 {
                (p.a * lo, p.a * hi)
            } else {
                (p.a * hi, p.a * lo)
            };
            sg.add((plo + alo, phi + ahi), p.sign);
            let (d0, d1) = (
                2.0 * (b2 - x0 * x0) * r0 * r0,
                2.0 * (b2 - x1 * x1) * r1 * r1,
            );
            let (mut lo, mut hi) = (d0.min(d1), d0.max(d1));
            if x0 <= 0.0 && 0.0 <= x1 {
                hi = p.slope_max;
            }
            let c = p.sqrt3_b;
            if (x0 <= c && c <= x1) || (x0 <= -c && -c <= x1) {
                lo = p.slope_min;
            }
            dg.add((lo, hi), p.sign);
        }
        for p in &self.reals[..self.nr] {
            let (t0, t1) = (1.0 / (s0 - p.rho), 1.0 / (s1 - p.rho));
            g.add((t1, t0), p.sign);
            dg.add((-t0 * t0, -t1 * t1), p.sign);
            // s/(s − ρ) increases (ρ < 0).
            sg.add((s0 * t0, s1 * t1), p.sign);
        }
        [g, dg, sg]
    }

    /// Whether the mean-value form g(m) + g'([s0, s1])·[−h, h] (m the
    /// midpoint, h the half-width) excludes 0: much tighter than the sum of
    /// the terms' ranges on a short interval, where they nearly cancel.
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
        let mut sg = Bounds::default();
        sg.add((self.q, self.q), 1.0);
        for p in &self.pairs[..self.np] {
            // s·τ = 2x²/(x² + b²) + a·2x/(x² + b²), x = s − a ≥ x0 > b.
            let (x0, b2) = (s_tail - p.a, p.b * p.b);
            let r = 1.0 / (x0 * x0 + b2);
            let c0 = 2.0 * x0 * r;
            let (lo, hi) = (2.0 * x0 * x0 * r, 2.0);
            let (alo, ahi) = ((p.a * c0).min(0.0), (p.a * c0).max(0.0));
            sg.add((lo + alo, hi + ahi), p.sign);
        }
        for p in &self.reals[..self.nr] {
            // s/(s − ρ) increases from s_tail/(s_tail − ρ) to 1 (ρ < 0).
            sg.add((s_tail / (s_tail - p.rho), 1.0), p.sign);
        }
        sg.hi + ROUNDING * sg.hi_mag < 0.0
    }

    /// The maxima of u on s > 0, in ascending order, to `out`; `None` when
    /// the model declines (module doc), and then `out` may have had some.
    pub(super) fn maxima(&self, mut out: impl FnMut(Maximum)) -> Option<()> {
        if self.degree >= 0.0 || self.cancels() {
            return None;
        }
        let mut reach = 0.0f64;
        for p in &self.pairs[..self.np] {
            reach = reach.max(p.a.abs() + p.b);
        }
        for p in &self.reals[..self.nr] {
            reach = reach.max(-p.rho);
        }
        // The bound tightens as s_tail grows (each term tends to its limit).
        let mut s_tail = 4.0 * reach;
        if !(s_tail > 0.0 && s_tail.is_finite()) {
            return None;
        }
        let mut doublings = 0;
        while !self.tail_negative(s_tail) {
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
        for p in &self.pairs[..self.np] {
            for s in [p.a - p.b, p.a, p.a + p.b] {
                if s > 0.0 && s < s_tail {
                    breaks[nb] = s;
                    nb += 1;
                }
            }
        }
        let breaks = &mut breaks[..nb];
        breaks.sort_unstable_by(f64::total_cmp);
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
                let [g, dg, sg] = self.bounds(s0, s1);
                if g.excludes_zero()
                    || sg.excludes_zero()
                    || self.mean_value_excludes_zero(s0, s1, &dg)
                {
                    continue;
                }
                if dg.excludes_zero() {
                    // g is monotone: one root when its ends differ in sign.
                    let (g0, g1) = (self.sign_at(s0)?, self.sign_at(s1)?);
                    if g0 > 0.0 && g1 < 0.0 {
                        out(Maximum {
                            s0,
                            s1,
                            s: self.root(s0, s1),
                        });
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
        Some(())
    }

    /// The root of g in (s0, s1), where g(s0) > 0 > g(s1): Newton, bisecting
    /// whenever it would leave the shrinking bracket.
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
