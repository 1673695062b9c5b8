//! The stationary variances of a long chain without its covariance matrix:
//! each output's transfer from the white input is a rational function
//! N(s)/D(s) with one denominator D for the whole chain, and its variance
//! is the integral (1/2π) ∫ |N(iω)/D(iω)|² dω that Åström's recursion
//! (Introduction to Stochastic Control Theory, 1970, ch. 5) evaluates
//! exactly in O(deg²) operations.
//!
//! The chain's dynamic stiffness T(s) = M s² + C s + K is tridiagonal, so D
//! = det T comes from the three-term recurrence of its leading minors and
//! every numerator from products of leading minors, trailing minors and the
//! links between them (the adjugate of a tridiagonal matrix). For n masses
//! this costs O(n²) per output against the n⁶ of a dense Lyapunov solve.
//!
//! The numerical care: a lightly damped chain's D has coefficients whose
//! rounding alone moves the integral by 1e-8 (the damping lives in small
//! differences of large coefficients), while rounding the numerators is
//! harmless. So D and the Routh-like reduction of D that the recursion
//! shares among all outputs are computed in double-double arithmetic
//! (about 32 digits) and rounded once; each output's own recursion runs in
//! f64. The reduction is also Routh's stability test: every pivot is
//! positive exactly when D is Hurwitz, and a pivot that cancels to within
//! [`PIVOT_CANCELLATION`] of its terms marks an undamped mode (λ_i + λ_j =
//! 0, where the Lyapunov equation is singular too).

// Polynomial algorithms read best with their indices.
#![allow(clippy::needless_range_loop)]

use super::{Input, KanaiTajimi, MAX_STATES};
use crate::physics::chain::MAX_DOFS;

/// A pivot of the reduction smaller than this fraction of the terms it is
/// the difference of is taken as zero: D is not Hurwitz to working
/// precision. (The covariance route's elimination uses the same 1e-12.)
const PIVOT_CANCELLATION: f64 = 1e-12;

/// Half the most coefficients of a numerator, rounded up.
const HALF: usize = MAX_STATES / 2 + 1;

/// Coefficients of the chain's minors: degree ≤ 2 [`MAX_DOFS`].
const MINOR: usize = 2 * MAX_DOFS + 1;

/// A double-double number hi + lo, |lo| ≤ ulp(hi)/2: about 106 bits.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
struct Dd {
    hi: f64,
    lo: f64,
}

/// a + b = s + e exactly.
#[inline(always)]
fn two_sum(a: f64, b: f64) -> (f64, f64) {
    let s = a + b;
    let bb = s - a;
    (s, (a - (s - bb)) + (b - bb))
}

/// a + b = s + e exactly, for |a| ≥ |b|.
#[inline(always)]
fn quick_two_sum(a: f64, b: f64) -> (f64, f64) {
    let s = a + b;
    (s, b - (s - a))
}

/// a b = p + e exactly.
#[inline(always)]
fn two_prod(a: f64, b: f64) -> (f64, f64) {
    let p = a * b;
    (p, a.mul_add(b, -p))
}

impl Dd {
    const ZERO: Dd = Dd { hi: 0.0, lo: 0.0 };

    #[inline(always)]
    fn from(x: f64) -> Dd {
        Dd { hi: x, lo: 0.0 }
    }

    #[inline(always)]
    fn pair((hi, lo): (f64, f64)) -> Dd {
        let (hi, lo) = quick_two_sum(hi, lo);
        Dd { hi, lo }
    }

    #[inline(always)]
    fn add(self, o: Dd) -> Dd {
        let (s, e) = two_sum(self.hi, o.hi);
        let (t, f) = two_sum(self.lo, o.lo);
        let (s, e) = quick_two_sum(s, e + t);
        Dd::pair((s, e + f))
    }

    #[inline(always)]
    fn neg(self) -> Dd {
        Dd {
            hi: -self.hi,
            lo: -self.lo,
        }
    }

    #[inline(always)]
    fn sub(self, o: Dd) -> Dd {
        self.add(o.neg())
    }

    #[inline(always)]
    fn mul(self, o: Dd) -> Dd {
        let (p, e) = two_prod(self.hi, o.hi);
        Dd::pair((p, e + (self.hi * o.lo + self.lo * o.hi)))
    }

    #[inline(always)]
    fn mul_f(self, o: f64) -> Dd {
        let (p, e) = two_prod(self.hi, o);
        Dd::pair((p, e + self.lo * o))
    }

    #[inline(always)]
    fn div(self, o: Dd) -> Dd {
        let q1 = self.hi / o.hi;
        let r = self.sub(o.mul_f(q1));
        let q2 = r.hi / o.hi;
        let r = r.sub(o.mul_f(q2));
        let q3 = r.hi / o.hi;
        let (q1, q2) = quick_two_sum(q1, q2);
        Dd { hi: q1, lo: q2 }.add(Dd::from(q3))
    }
}

/// `out[..a.len() + b.len() − 1] = a · b` (low order first).
#[inline(always)]
fn mul(a: &[f64], b: &[f64], out: &mut [f64]) {
    let len = a.len() + b.len() - 1;
    out[..len].fill(0.0);
    for (i, &x) in a.iter().enumerate() {
        for (o, &y) in out[i..i + b.len()].iter_mut().zip(b) {
            *o = x.mul_add(y, *o);
        }
    }
}

/// `out[..p.len() + 1] = (k + c s) · p`.
#[inline(always)]
fn mul_link(p: &[f64], (k, c): (f64, f64), out: &mut [f64]) {
    out[p.len()] = 0.0;
    out[0] = 0.0;
    for i in (0..p.len()).rev() {
        out[i + 1] = c.mul_add(p[i], out[i + 1]);
        out[i] = k * p[i];
    }
}

/// The chain's minors: θ_i = det of masses 0..i, φ_i = det of masses i..n
/// (θ_0 = φ_n = 1), each of degree 2i and 2(n − i), low order first.
#[derive(Clone, Debug)]
struct Minors {
    theta: [[f64; MINOR]; MAX_DOFS + 1],
    phi: [[f64; MINOR]; MAX_DOFS + 2],
}

/// The per-thread state of the rational route: the state numerators and
/// the denominator's reduction, overwritten per system.
#[derive(Clone, Debug)]
pub(super) struct Rational {
    /// The degree of D: 2n, and 2 more with the filter.
    deg: usize,
    /// Each state's numerator, low order first, of degree < `deg`.
    num: [[f64; MAX_STATES]; MAX_STATES],
    /// The same, high order first and split by parity for the recursion:
    /// `high[i][p][u]` is the coefficient of s^(deg − 1 − (2u + p)).
    high: [[[f64; HALF]; 2]; MAX_STATES],
    /// Per step of the reduction (A_deg down to A_1): 1/a_1, 1/(2 α a_1²),
    /// and A_k's coefficients a_3, a_5, … (high order first) that the
    /// numerators' step subtracts.
    inv_a1: [f64; MAX_STATES],
    gain: [f64; MAX_STATES],
    odd: [[f64; MAX_STATES / 2 + 1]; MAX_STATES],
    minors: Minors,
    /// Scratch polynomials.
    work: [[f64; MAX_STATES + 1]; 3],
}

impl Rational {
    /// An empty workspace.
    pub(super) fn new() -> Box<Rational> {
        Box::new(Rational {
            deg: 0,
            num: [[0.0; MAX_STATES]; MAX_STATES],
            high: [[[0.0; HALF]; 2]; MAX_STATES],
            inv_a1: [0.0; MAX_STATES],
            gain: [0.0; MAX_STATES],
            odd: [[0.0; MAX_STATES / 2 + 1]; MAX_STATES],
            minors: Minors {
                theta: [[0.0; MINOR]; MAX_DOFS + 1],
                phi: [[0.0; MINOR]; MAX_DOFS + 2],
            },
            work: [[0.0; MAX_STATES + 1]; 3],
        })
    }

    /// Sets up the chain (m, k, c) under `input` (and `filter`), in the
    /// states of [`super::Stationary`]. False when D is not Hurwitz: the
    /// chain (or the filter) has no stationary state.
    pub(super) fn solve(
        &mut self,
        mkc: (&[f64], &[f64], &[f64]),
        input: Input,
        filter: Option<KanaiTajimi>,
    ) -> bool {
        solve(self, mkc, input, filter)
    }

    #[inline(always)]
    fn solve_inline(
        &mut self,
        (m, k, c): (&[f64], &[f64], &[f64]),
        input: Input,
        filter: Option<KanaiTajimi>,
    ) -> bool {
        let n = m.len();
        let link = |i: usize| if i < n { (k[i], c[i]) } else { (0.0, 0.0) };
        let d = self.minors(m, k, c);
        let shape = filter.map(|kt| [kt.wg * kt.wg, 2.0 * kt.zeta_g * kt.wg]);
        let deg = 2 * n + if filter.is_some() { 2 } else { 0 };
        self.deg = deg;
        for row in &mut self.num[..2 * n + 2] {
            row.fill(0.0);
        }
        match input {
            Input::Force { mass } => self.adjugate_column(n, mass, &link, false),
            Input::BaseAcceleration => self.ground(n, m, &link, shape, &d),
            Input::BaseVelocity => {
                // y = −T⁻¹ M ι s w (relative), v = T⁻¹ e_1 (k_1 + c_1 s) w.
                self.ground(n, m, &link, None, &d);
                for j in 0..n {
                    self.num[j].copy_within(0..deg - 1, 1);
                    self.num[j][0] = 0.0;
                }
                self.adjugate_column(n, 0, &link, true);
            }
        }
        let mut dd = [Dd::ZERO; MAX_STATES + 1];
        match shape {
            None => dd[..=deg].copy_from_slice(&d[..=deg]),
            Some([w2, d1]) => {
                for i in 0..=2 * n {
                    dd[i] = dd[i].add(d[i].mul_f(w2));
                    dd[i + 1] = dd[i + 1].add(d[i].mul_f(d1));
                    dd[i + 2] = dd[i + 2].add(d[i]);
                }
            }
        }
        let states = 2 * n + if filter.is_some() { 2 } else { 0 };
        for (num, high) in self.num[..states].iter().zip(&mut self.high) {
            for (j, &x) in num[..deg].iter().rev().enumerate() {
                high[j % 2][j / 2] = x;
            }
        }
        self.reduce(&mut dd[..=deg])
    }

    /// The minors (θ in double-double for D = θ_n, which it returns; the
    /// others rounded).
    #[inline(always)]
    fn minors(&mut self, m: &[f64], k: &[f64], c: &[f64]) -> [Dd; MINOR] {
        let n = m.len();
        let link = |i: usize| if i < n { (k[i], c[i]) } else { (0.0, 0.0) };
        // Mass i's diagonal m s² + (c_i + c_{i+1}) s + (k_i + k_{i+1}) and
        // link i's square (k_i + c_i s)², exactly.
        let diag = |i: usize| {
            let ((kb, cb), (ka, ca)) = (link(i), link(i + 1));
            [
                Dd::pair(two_sum(kb, ka)),
                Dd::pair(two_sum(cb, ca)),
                Dd::from(m[i]),
            ]
        };
        let square = |i: usize| {
            let (kl, cl) = link(i);
            let kc = Dd::pair(two_prod(kl, cl));
            [
                Dd::pair(two_prod(kl, kl)),
                kc.add(kc),
                Dd::pair(two_prod(cl, cl)),
            ]
        };
        let mut prev = [Dd::ZERO; MINOR];
        let mut cur = [Dd::ZERO; MINOR];
        cur[0] = Dd::from(1.0);
        let mn = &mut self.minors;
        mn.theta[0][0] = 1.0;
        for i in 0..n {
            let (p, q) = (diag(i), square(i));
            let mut next = [Dd::ZERO; MINOR];
            for d in 0..=2 * i {
                for (t, &pt) in p.iter().enumerate() {
                    next[d + t] = next[d + t].add(cur[d].mul(pt));
                }
            }
            if i > 0 {
                for d in 0..=2 * i - 2 {
                    for (t, &qt) in q.iter().enumerate() {
                        next[d + t] = next[d + t].sub(prev[d].mul(qt));
                    }
                }
            }
            prev = cur;
            cur = next;
            for d in 0..=2 * i + 2 {
                mn.theta[i + 1][d] = cur[d].hi;
            }
        }
        mn.phi[n][0] = 1.0;
        for i in (0..n).rev() {
            let p = diag(i).map(|x| x.hi);
            let q = square(i + 1).map(|x| x.hi);
            let len = 2 * (n - i) + 1;
            let mut next = [0.0; MINOR];
            mul(&p, &mn.phi[i + 1][..len - 2], &mut self.work[0]);
            next[..len].copy_from_slice(&self.work[0][..len]);
            if i + 1 < n {
                mul(&q, &mn.phi[i + 2][..len - 4], &mut self.work[0]);
                for (x, w) in next.iter_mut().zip(&self.work[0][..len - 2]) {
                    *x -= w;
                }
            }
            mn.phi[i][..len].copy_from_slice(&next[..len]);
        }
        cur
    }

    /// Column `f` of T's adjugate into the displacement numerators (or,
    /// with `velocity`, times the ground link into the velocity ones; else
    /// the velocities are s times the displacements).
    #[inline(always)]
    fn adjugate_column(
        &mut self,
        n: usize,
        f: usize,
        link: &dyn Fn(usize) -> (f64, f64),
        velocity: bool,
    ) {
        let mn = &self.minors;
        let [u, v, w] = &mut self.work;
        let put = |j: usize, p: &[f64], num: &mut [[f64; MAX_STATES]; MAX_STATES]| {
            if velocity {
                let row = &mut num[n + j];
                row.fill(0.0);
                mul_link(p, link(0), row);
            } else {
                num[j][..p.len()].copy_from_slice(p);
                num[n + j][1..=p.len()].copy_from_slice(p);
            }
        };
        // j ≤ f: θ_j · Π_{i=j+1..f} link_i · φ_{f+1}.
        let mut len = 2 * (n - f - 1) + 1;
        u[..len].copy_from_slice(&mn.phi[f + 1][..len]);
        for j in (0..=f).rev() {
            if j < f {
                mul_link(&u[..len], link(j + 1), v);
                u[..=len].copy_from_slice(&v[..=len]);
                len += 1;
            }
            mul(&mn.theta[j][..2 * j + 1], &u[..len], w);
            put(j, &w[..2 * j + len], &mut self.num);
        }
        // j > f: θ_f · Π_{i=f+1..j} link_i · φ_{j+1}.
        let mut len = 2 * f + 1;
        u[..len].copy_from_slice(&mn.theta[f][..len]);
        for j in f + 1..n {
            mul_link(&u[..len], link(j), v);
            u[..=len].copy_from_slice(&v[..=len]);
            len += 1;
            let tail = 2 * (n - j - 1) + 1;
            mul(&u[..len], &mn.phi[j + 1][..tail], w);
            put(j, &w[..len + tail - 1], &mut self.num);
        }
    }

    /// The relative displacements and velocities under a ground
    /// acceleration (shaped by `shape` = [ω_g², 2ζ_g ω_g], whose filter
    /// states it also sets, with D): y_j = −Σ_l m_l adj_jl · a_g.
    #[inline(always)]
    fn ground(
        &mut self,
        n: usize,
        m: &[f64],
        link: &dyn Fn(usize) -> (f64, f64),
        shape: Option<[f64; 2]>,
        d: &[Dd; MINOR],
    ) {
        let mn = &self.minors;
        // R_j = m_j φ_{j+1} + link_{j+1} R_{j+1}, built downwards.
        let mut r = [0.0; MINOR];
        let mut r_len = 0;
        let mut rs = [[0.0; MINOR]; MAX_DOFS + 1];
        let mut rs_len = [0usize; MAX_DOFS + 1];
        for j in (0..n).rev() {
            let len = 2 * (n - j - 1) + 1;
            let mut next = [0.0; MINOR];
            if r_len > 0 {
                mul_link(&r[..r_len], link(j + 1), &mut next);
            }
            for (x, p) in next.iter_mut().zip(&mn.phi[j + 1][..len]) {
                *x = m[j].mul_add(*p, *x);
            }
            r_len = len;
            r = next;
            rs[j] = r;
            rs_len[j] = r_len;
        }
        // L_j = link_j L_{j−1} + m_j θ_j, upwards; y_j = −(φ_{j+1} L_j + θ_j link_{j+1} R_{j+1}).
        let [l, t, w] = &mut self.work;
        let mut l_len = 0;
        let mut y = [0.0; MAX_STATES];
        for j in 0..n {
            let len = 2 * j + 1;
            t[..len].fill(0.0);
            if l_len > 0 {
                mul_link(&l[..l_len], link(j), t);
            }
            for (x, p) in t[..len].iter_mut().zip(&mn.theta[j][..len]) {
                *x = m[j].mul_add(*p, *x);
            }
            l[..len].copy_from_slice(&t[..len]);
            l_len = len;
            let tail = 2 * (n - j - 1) + 1;
            mul(&l[..len], &mn.phi[j + 1][..tail], w);
            let deg = len + tail - 1;
            y[..deg].copy_from_slice(&w[..deg]);
            if j + 1 < n {
                let rl = rs_len[j + 1];
                mul_link(&rs[j + 1][..rl], link(j + 1), t);
                mul(&mn.theta[j][..len], &t[..=rl], w);
                for (x, v) in y.iter_mut().zip(&w[..len + rl]) {
                    *x += v;
                }
            }
            let row = &mut self.num[j];
            match shape {
                None => {
                    for (o, x) in row.iter_mut().zip(&y[..deg]) {
                        *o = -x;
                    }
                }
                Some([w2, d1]) => {
                    // a_g = (ω_g² + 2ζ_g ω_g s)/D_f · w.
                    for i in 0..deg {
                        row[i] = -(y[i] * w2);
                    }
                    for i in 0..deg {
                        row[i + 1] -= y[i] * d1;
                    }
                }
            }
            let (ys, vs) = self.num.split_at_mut(n);
            vs[j][0] = 0.0;
            vs[j][1..].copy_from_slice(&ys[j][..MAX_STATES - 1]);
        }
        if shape.is_some() {
            // x_f = −w/D_f and v_f = s x_f, over D D_f.
            let deg = 2 * n;
            for i in 0..=deg {
                self.num[2 * n][i] = -d[i].hi;
                self.num[2 * n + 1][i + 1] = -d[i].hi;
            }
        }
    }

    /// Åström's reduction of D (high order first once reversed), shared by
    /// every numerator: A_{k−1} = (A_k − α_k s Ã_k)/… with α_k = a_0/a_1,
    /// kept per step. False when a pivot is not positive (D not Hurwitz).
    #[inline(always)]
    fn reduce(&mut self, d: &mut [Dd]) -> bool {
        let deg = d.len() - 1;
        d.reverse();
        let a = d;
        if a[0].hi.is_nan() || a[0].hi <= 0.0 {
            return false;
        }
        for step in 0..deg {
            let k = deg - step;
            let a1 = a[1];
            if !(a1.hi > 0.0 && a1.hi.is_finite()) {
                return false;
            }
            let alpha = a[0].div(a1);
            if !(alpha.hi > 0.0 && alpha.hi.is_finite()) {
                return false;
            }
            self.inv_a1[step] = Dd::from(1.0).div(a1).hi;
            self.gain[step] = Dd::from(1.0).div(alpha.mul(a1).mul(a1).mul_f(2.0)).hi;
            for (t, o) in self.odd[step].iter_mut().enumerate() {
                *o = if 2 * t < k { a[2 * t + 1].hi } else { 0.0 };
            }
            // A_{k−1}: a_1, a_2 − α a_3, a_3, a_4 − α a_5, …
            for i in 0..k {
                a[i] = if i % 2 == 0 {
                    a[i + 1]
                } else if i + 2 <= k {
                    let (x, y) = (a[i + 1], alpha.mul(a[i + 2]));
                    let r = x.sub(y);
                    if i == 1 && r.hi.abs() <= PIVOT_CANCELLATION * x.hi.abs().max(y.hi.abs()) {
                        return false;
                    }
                    r
                } else {
                    a[i + 1]
                };
            }
        }
        true
    }

    /// (1/2π) ∫ |N(iω)/D(iω)|² dω for the numerator Σ_i c_i N_i over the
    /// states: the variance per unit white-noise intensity.
    pub(super) fn variance(&self, c: &[f64]) -> f64 {
        variance(self, c)
    }

    #[inline(always)]
    fn variance_inline(&self, c: &[f64]) -> f64 {
        let deg = self.deg;
        // B high order first, split by parity: h[p][u] is b at 2u + p.
        let mut h = [[0.0; HALF]; 2];
        for (i, &ci) in c.iter().enumerate() {
            if ci == 0.0 {
                continue;
            }
            for (hp, np) in h.iter_mut().zip(&self.high[i]) {
                for (x, &y) in hp.iter_mut().zip(np) {
                    *x = ci.mul_add(y, *x);
                }
            }
        }
        let mut sum = 0.0;
        for step in 0..deg {
            let (p, u0) = (step % 2, step / 2);
            let bs = h[p][u0];
            sum += bs * bs * self.gain[step];
            let beta = bs * self.inv_a1[step];
            // B_{k−1}: b_2, b_3 − β a_3, b_4, b_5 − β a_5, …: the entries of
            // b at step + 2, step + 4, … (this step's parity) lose β a_3, β a_5, ….
            let count = (deg - step - 1) / 2;
            let odd = &self.odd[step][1..=count];
            for (x, &a) in h[p][u0 + 1..=u0 + count].iter_mut().zip(odd) {
                *x = (-beta).mul_add(a, *x);
            }
        }
        sum
    }
}

/// [`Rational::solve`], compiled for FMA where the machine has it (the
/// double-double products are fused multiply-adds).
#[multiversion::multiversion(targets("x86_64+avx2+fma"))]
fn solve(
    r: &mut Rational,
    mkc: (&[f64], &[f64], &[f64]),
    input: Input,
    filter: Option<KanaiTajimi>,
) -> bool {
    r.solve_inline(mkc, input, filter)
}

/// [`Rational::variance`], compiled for FMA where the machine has it.
#[multiversion::multiversion(targets("x86_64+avx2+fma"))]
fn variance(r: &Rational, c: &[f64]) -> f64 {
    r.variance_inline(c)
}
