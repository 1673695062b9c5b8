//! The polynomials of the exact peak search, and their real roots.
//!
//! The derivation, the numerical care and its limits are in
//! docs/chain-poly.md.

// Matrix and polynomial algorithms read best with their indices.
#![allow(clippy::needless_range_loop)]

use faer::dyn_stack::MemStack;
use faer::linalg::evd;
use faer::{Par, Spec};

use super::{Chain, ChainWorkspace, Excitation, MAX_DOFS, MAX_PEAK_DEGREE, quartic};

/// Coefficients of a polynomial of degree ≤ 2 [`MAX_DOFS`] (low order first).
const MINOR: usize = 2 * MAX_DOFS + 1;

/// The continuants of one chain and |D|² (or D), in the value or the bound
/// computation ([`Scratch::build`]).
#[derive(Clone, Debug)]
struct Minors {
    /// θ_{i−1} at index i (degree 2i in μ), i = 0..=n.
    theta: [[f64; MINOR]; MAX_DOFS + 1],
    /// φ_i at index i (degree 2(n − i) in μ), i = 0..=n.
    phi: [[f64; MINOR]; MAX_DOFS + 1],
    /// |D(iν)|² (damped) or D(t) (undamped).
    b: [f64; MINOR],
}

impl Default for Minors {
    fn default() -> Self {
        Minors {
            theta: [[0.0; MINOR]; MAX_DOFS + 1],
            phi: [[0.0; MINOR]; MAX_DOFS + 1],
            b: [0.0; MINOR],
        }
    }
}

/// The polynomial scratch of a workspace.
#[derive(Clone, Debug)]
pub(crate) struct Scratch {
    /// The continuants, computed.
    minors: Minors,
    /// The same computation on the absolute values of the inputs with every
    /// subtraction an addition (damped chains only): the sums of the
    /// magnitudes of the terms, which bound the rounding of each coefficient.
    bound_minors: Minors,
    /// A_j or N_j.
    a: [f64; MINOR],
    /// P_j or Q_j.
    pub(crate) p: [f64; MAX_PEAK_DEGREE + 1],
    /// The coefficients of P_j by the bound computation: the computed p_k is
    /// within [`coefficient_error`] · bound_k of the exact one (damped chains).
    pub(crate) p_bound: [f64; MAX_PEAK_DEGREE + 1],
    /// Degree of `p`.
    pub(crate) p_deg: usize,
    /// The companion matrix of `p`.
    pub(crate) hess: Hessenberg,
    /// The roots of `p`: real parts, imaginary parts (in t).
    pub(crate) roots_re: [f64; MAX_PEAK_DEGREE],
    pub(crate) roots_im: [f64; MAX_PEAK_DEGREE],
    /// ω², the unit of t.
    pub(crate) w2: f64,
    undamped: bool,
}

impl Default for Scratch {
    fn default() -> Self {
        Scratch {
            minors: Minors::default(),
            bound_minors: Minors::default(),
            a: [0.0; MINOR],
            p: [0.0; MAX_PEAK_DEGREE + 1],
            p_bound: [0.0; MAX_PEAK_DEGREE + 1],
            p_deg: 0,
            hess: [[0.0; MAX_PEAK_DEGREE]; MAX_PEAK_DEGREE],
            roots_re: [0.0; MAX_PEAK_DEGREE],
            roots_im: [0.0; MAX_PEAK_DEGREE],
            w2: 1.0,
            undamped: false,
        }
    }
}

/// out[..a.len() + b.len() − 1] = a · b.
fn mul(a: &[f64], b: &[f64], out: &mut [f64]) {
    let len = a.len() + b.len() - 1;
    out[..len].fill(0.0);
    for (i, &x) in a.iter().enumerate() {
        for (j, &y) in b.iter().enumerate() {
            out[i + j] += x * y;
        }
    }
}

/// |p(iν)|² as a polynomial in t = ν², into out[..=deg p] (see the module
/// doc); with `bound`, the sums of the magnitudes of its terms instead
/// (every sign +, for coefficients ≥ 0).
fn abs2_on_axis(p: &[f64], out: &mut [f64], bound: bool) {
    let deg = p.len() - 1;
    let mut e = [0.0; MAX_DOFS + 1];
    let mut o = [0.0; MAX_DOFS + 1];
    for (k, &x) in p.iter().enumerate() {
        let sign = if bound || (k / 2) % 2 == 0 { 1.0 } else { -1.0 };
        if k % 2 == 0 {
            e[k / 2] = sign * x;
        } else {
            o[k / 2] = sign * x;
        }
    }
    let (ne, no) = (deg / 2 + 1, deg.div_ceil(2));
    out[..=deg].fill(0.0);
    for i in 0..ne {
        for j in 0..ne {
            out[i + j] += e[i] * e[j];
        }
    }
    for i in 0..no {
        for j in 0..no {
            out[i + j + 1] += o[i] * o[j];
        }
    }
}

/// The relative size γ_K = K u / (1 − K u) of the rounding of the peak
/// polynomial's coefficients of an n-mass chain: |p̃_k − p_k| ≤ γ_K · bound_k,
/// with bound_k the coefficient of the bound computation ([`Scratch::p_bound`]).
/// K counts the roundings along the deepest chain of operations: a few per
/// input (the scaled d̂_i and ê_i², each a rounded quotient of the chain's
/// values, and ω itself), four per level of the continuant recurrences (a
/// product of sums and a subtraction), and the sums of |·|² on the axis and of
/// A'B − AB'; 20n + 20 is more than that count for every n.
pub(crate) fn coefficient_error(n: usize) -> f64 {
    gamma(20 * n + 20)
}

/// γ_K = K u / (1 − K u), u the unit roundoff (Higham, §3.1).
pub(crate) fn gamma(k: usize) -> f64 {
    let ku = k as f64 * f64::EPSILON / 2.0;
    ku / (1.0 - ku)
}

impl Minors {
    /// The continuants of `chain` in μ (or in t when `undamped`) and B, for
    /// the scale ω² = `w2`; with `bound`, on the magnitudes of the inputs and
    /// with additions for the subtractions (module doc of [`Scratch::build`]).
    fn fill(&mut self, chain: &Chain, w2: f64, undamped: bool, bound: bool) {
        let n = chain.n;
        let w = w2.sqrt();
        let sub = if bound { -1.0 } else { 1.0 };
        // d̂_i and ê_i² as small polynomials (in μ, or in t when undamped).
        let d = |i: usize| -> [f64; 3] {
            let (m, kd, cd) = (chain.m[i], chain.k_diag(i), chain.c_diag(i));
            if undamped {
                [kd / m / w2, -sub, 0.0]
            } else {
                [kd / m / w2, cd / m / w, 1.0]
            }
        };
        let e2 = |i: usize| -> [f64; 3] {
            let s = chain.m[i - 1] * chain.m[i];
            let (k, c) = (chain.k[i] / w2, chain.c[i] / w);
            if undamped {
                [k * k / s, 0.0, 0.0]
            } else {
                [k * k / s, 2.0 * k * c / s, c * c / s]
            }
        };
        // Degrees in the recurrence variable: 2 per row in μ, 1 in t.
        let step = if undamped { 1 } else { 2 };
        let mut tmp = [0.0; MINOR + 2];
        self.theta[0] = [0.0; MINOR];
        self.theta[0][0] = 1.0;
        for i in 0..n {
            let len = step * i + 1; // θ_{i−1}
            mul(&d(i)[..=step], &self.theta[i][..len], &mut tmp);
            let mut next = [0.0; MINOR];
            next[..len + step].copy_from_slice(&tmp[..len + step]);
            if i >= 1 {
                let lp = step * (i - 1) + 1; // θ_{i−2}
                mul(&e2(i)[..=step], &self.theta[i - 1][..lp], &mut tmp);
                for k in 0..lp + step {
                    next[k] -= sub * tmp[k];
                }
            }
            self.theta[i + 1] = next;
        }
        self.phi[n] = [0.0; MINOR];
        self.phi[n][0] = 1.0;
        for i in (0..n).rev() {
            let len = step * (n - 1 - i) + 1; // φ_{i+1}
            mul(&d(i)[..=step], &self.phi[i + 1][..len], &mut tmp);
            let mut next = [0.0; MINOR];
            next[..len + step].copy_from_slice(&tmp[..len + step]);
            if i + 2 <= n {
                let lp = step * (n - 2 - i) + 1; // φ_{i+2}
                mul(&e2(i + 1)[..=step], &self.phi[i + 2][..lp], &mut tmp);
                for k in 0..lp + step {
                    next[k] -= sub * tmp[k];
                }
            }
            self.phi[i] = next;
        }
        let dlen = step * n + 1;
        if undamped {
            self.b[..dlen].copy_from_slice(&self.theta[n][..dlen]);
        } else {
            abs2_on_axis(&self.theta[n][..dlen], &mut self.b, bound);
        }
    }
}

impl Scratch {
    /// The continuants of `chain` (module doc): θ and φ in μ (damped) or in t
    /// (undamped, also when asked to leave the dampers out), and B = |D|² or D.
    ///
    /// For a damped chain also the bound computation: the same recurrences on
    /// the magnitudes of the inputs with every subtraction an addition, whose
    /// coefficients are the sums of the magnitudes of the terms of the
    /// computed ones. The rounding error of any coefficient computed by sums
    /// and products is at most γ_K times that sum (Higham, §3.1), which is
    /// what [`Scratch::p_bound`] bounds.
    pub(crate) fn build(&mut self, chain: &Chain, without_dampers: bool) {
        let n = chain.n;
        let mut w2 = 0.0;
        for i in 0..n {
            w2 += (chain.k[i] / chain.m[i]).ln();
        }
        let w2 = (w2 / n as f64).exp();
        self.w2 = w2;
        let undamped = without_dampers || chain.is_undamped();
        self.undamped = undamped;
        self.minors.fill(chain, w2, undamped, false);
        if !undamped {
            self.bound_minors.fill(chain, w2, false, true);
        }
    }

    /// The peak polynomial of mass `j` (0-based) into `p`: P_j (damped) or Q_j
    /// (undamped), with exact zero leading coefficients dropped; for the
    /// weighted amplitude w^q |X_j| (q even, see [`super::weighted_peak`]) the
    /// stationary points of t^q A_j/B, the roots of q A_j B + t P_j (damped),
    /// or of t^{q/2} N_j/D, the roots of (q/2) N_j D + t Q_j (undamped).
    /// For a damped chain also `p_bound`, by the bound computation.
    pub(crate) fn peak_polynomial(&mut self, chain: &Chain, j: usize, q: u32) {
        let (w2, undamped) = (self.w2, self.undamped);
        let deg = polynomial(
            &self.minors,
            chain,
            (j, q),
            (w2, undamped, false),
            &mut self.a,
            &mut self.p,
        );
        if !undamped {
            let bound_deg = polynomial(
                &self.bound_minors,
                chain,
                (j, q),
                (w2, false, true),
                &mut self.a,
                &mut self.p_bound,
            );
            // The bound has no cancellations: its degree is at least p's.
            debug_assert!(bound_deg >= deg);
        }
        self.p_deg = deg;
    }
}

/// P_j (or Q_j) of mass j with weight q (`what`) from `minors` into `p`, with
/// `a` as scratch; `how` = (ω², undamped, bound). Returns the degree.
fn polynomial(
    minors: &Minors,
    chain: &Chain,
    what: (usize, u32),
    how: (f64, bool, bool),
    a_poly: &mut [f64; MINOR],
    p: &mut [f64; MAX_PEAK_DEGREE + 1],
) -> usize {
    let ((j, q), (w2, undamped, bound)) = (what, how);
    let n = chain.n;
    let w = w2.sqrt();
    let sub = if bound { -1.0 } else { 1.0 };
    let step = if undamped { 1 } else { 2 };
    let (f, base) = match chain.excitation {
        Excitation::Force { mass } => (mass - 1, false),
        Excitation::Base => (0, true),
    };
    let (a, b) = (j.min(f), j.max(f));
    // N_j in μ (or t): θ_{a−1} φ_{b+1} Π ê_i (ê_i linear in μ; constant in t).
    let mut num = [0.0; MINOR];
    let mut tmp = [0.0; MINOR + 2];
    let lt = step * a + 1;
    let lp = step * (n - 1 - b) + 1;
    mul(&minors.theta[a][..lt], &minors.phi[b + 1][..lp], &mut tmp);
    let mut len = lt + lp - 1;
    num[..len].copy_from_slice(&tmp[..len]);
    let mut factor = |num: &mut [f64; MINOR], len: &mut usize, k: f64, c: f64| {
        if undamped {
            for x in &mut num[..*len] {
                *x *= k;
            }
        } else {
            mul(&[k, c], &num[..*len], &mut tmp);
            *len += 1;
            num[..*len].copy_from_slice(&tmp[..*len]);
        }
    };
    for i in a + 1..=b {
        let s = (chain.m[i - 1] * chain.m[i]).sqrt();
        factor(&mut num, &mut len, chain.k[i] / w2 / s, chain.c[i] / w / s);
    }
    if base {
        let m = chain.m[0];
        factor(&mut num, &mut len, chain.k[0] / w2 / m, chain.c[0] / w / m);
    }
    // Drop exact zero leading coefficients (a ground damper c_1 = 0, …).
    while len > 1 && num[len - 1] == 0.0 {
        len -= 1;
    }
    let dlen = step * n + 1;
    if undamped {
        a_poly[..len].copy_from_slice(&num[..len]);
    } else {
        abs2_on_axis(&num[..len], a_poly, bound);
    }
    let (alen, blen, bp) = (len, dlen, &minors.b);
    // P = A' B − A B' (the same with N, D when undamped).
    let deg = alen + blen - 3;
    p[..=deg].fill(0.0);
    for i in 1..alen {
        for k in 0..blen {
            p[i - 1 + k] += i as f64 * a_poly[i] * bp[k];
        }
    }
    for i in 0..alen {
        for k in 1..blen {
            p[i + k - 1] -= sub * (k as f64 * a_poly[i] * bp[k]);
        }
    }
    let mut deg = deg;
    if q > 0 {
        // p ← t p + weight · A B (one degree more).
        let weight = if undamped { q / 2 } else { q } as f64;
        for k in (0..=deg).rev() {
            p[k + 1] = p[k];
        }
        p[0] = 0.0;
        deg += 1;
        for i in 0..alen {
            for k in 0..blen {
                p[i + k] += weight * a_poly[i] * bp[k];
            }
        }
    }
    while deg > 0 && p[deg] == 0.0 {
        deg -= 1;
    }
    deg
}

/// The number of real positive roots of the exact peak polynomial P_j, when
/// the computed roots (`roots_re/roots_im`) prove it; `None` when they do
/// not. For a damped chain, after [`Scratch::peak_polynomial`] and [`roots`].
///
/// The proof is B. T. Smith's inclusion theorem (1970; the Gerschgorin
/// theorem for the Weierstrass iteration): for distinct approximations z_i of
/// the d roots of P, the disks |z − z_i| ≤ d |W_i|, W_i = P(z_i) / (p_d Π_{j≠i}
/// (z_i − z_j)), contain every root of P, and each connected union of m
/// disks contains exactly m roots. Here |P(z_i)| is bounded above by the
/// computed value plus the rounding of the coefficients ([`coefficient_error`]
/// of the bound computation) and of Horner's rule, and |p_d| below, so the
/// disks hold for the exact P of the chain.
///
/// A disk that touches the half-line t ≥ 0 must be isolated, centred on the
/// real axis and lie in t > 0: its one root is then real (its conjugate is in
/// the same disk) and positive. The disks that touch no t ≥ 0 hold no
/// positive real root, whatever their overlaps. So the count is the number of
/// disks of the first kind, and `None` is returned as soon as one disk that
/// touches t ≥ 0 is not of that kind (a cluster: a lightly damped mode, or a
/// near double root).
pub(crate) fn certified_positive_roots(s: &Scratch, n: usize) -> Option<usize> {
    let d = s.p_deg;
    if d == 0 || s.undamped {
        return None;
    }
    let bound = |k: usize| s.p_bound[k].max(s.p[k].abs());
    let lead = s.p[d].abs() - coefficient_error(n) * bound(d);
    if !(lead > 0.0) {
        return None;
    }
    // The rounding of the coefficients and of Horner's rule together.
    let eval_error = gamma(20 * n + 20 + 4 * d + 8);
    let slack = 1.0 + gamma(4 * d + 8);
    let z = |i: usize| (s.roots_re[i], s.roots_im[i]);
    let mut radius = [0.0; MAX_PEAK_DEGREE];
    for i in 0..d {
        let (re, im) = z(i);
        let (mut pr, mut pi) = (s.p[d], 0.0);
        let modulus = (re * re + im * im).sqrt();
        let mut sum = bound(d);
        for k in (0..d).rev() {
            (pr, pi) = (pr * re - pi * im + s.p[k], pr * im + pi * re);
            sum = sum * modulus + bound(k);
        }
        let mut prod = 1.0;
        for j in (0..d).filter(|&j| j != i) {
            let (rj, ij) = z(j);
            let (dr, di) = (re - rj, im - ij);
            prod *= (dr * dr + di * di).sqrt();
        }
        // A product that underflows or overflows proves nothing.
        if !(prod > 0.0 && prod.is_finite() && modulus.is_finite()) {
            return None;
        }
        radius[i] =
            d as f64 * ((pr * pr + pi * pi).sqrt() + eval_error * sum) / (lead * prod) * slack;
        if !radius[i].is_finite() {
            return None;
        }
    }
    let mut count = 0;
    for i in 0..d {
        let (re, im) = z(i);
        let dist = if re >= 0.0 {
            im.abs()
        } else {
            (re * re + im * im).sqrt()
        };
        if dist > radius[i] {
            continue; // no positive real root in this disk
        }
        let isolated = (0..d).filter(|&j| j != i).all(|j| {
            let (dr, di) = (re - z(j).0, im - z(j).1);
            (dr * dr + di * di).sqrt() > (radius[i] + radius[j]) * slack
        });
        if im != 0.0 || re - radius[i] <= 0.0 || !isolated {
            return None;
        }
        count += 1;
    }
    Some(count)
}

/// An upper Hessenberg matrix of the largest companion degree, row-major.
pub(crate) type Hessenberg = [[f64; MAX_PEAK_DEGREE]; MAX_PEAK_DEGREE];

/// The roots of `ws.poly.p` (degree `ws.poly.p_deg`) into `roots_re/roots_im`,
/// as the eigenvalues of its balanced companion matrix: by [`hqr`], or, should
/// that not converge, by faer's general eigensolver. Returns how many (`None`
/// when neither converges).
pub(crate) fn roots(ws: &mut ChainWorkspace) -> Option<usize> {
    let s = &mut *ws.poly;
    let d = s.p_deg;
    if roots_into(&s.p[..=d], &mut s.hess, &mut s.roots_re, &mut s.roots_im) {
        return Some(d);
    }
    roots_by_faer(ws)
}

/// The roots of `p` (degree p.len() − 1, leading coefficient non-zero) into
/// `re`, `im`: closed forms up to degree 2, else the eigenvalues of the
/// balanced companion matrix by [`hqr`]; false when that does not converge.
fn roots_into(p: &[f64], hess: &mut Hessenberg, re: &mut [f64], im: &mut [f64]) -> bool {
    let d = p.len() - 1;
    match d {
        0 => true,
        1 => {
            (re[0], im[0]) = (-p[0] / p[1], 0.0);
            true
        }
        2 => {
            quadratic(p[2], p[1], p[0], re, im);
            true
        }
        _ => {
            companion(p, hess);
            balance(hess, d);
            hqr(hess, d, re, im)
        }
    }
}

/// The roots λ of a principal minor of the dynamic stiffness: the
/// determinant of the block of the first `len` masses (`leading`, θ_{len−1})
/// or of the masses from `len` on (φ_len), into `roots_re/roots_im` (rad/s),
/// from the companion matrix of its continuant in μ (monic; λ = ω μ).
/// Returns how many (2 per mass); `None` when the QR iteration does not
/// converge. After [`Scratch::build`] of a damped chain.
pub(crate) fn minor_roots(ws: &mut ChainWorkspace, leading: bool, len: usize) -> Option<usize> {
    let s = &mut *ws.poly;
    debug_assert!(!s.undamped);
    let p = if leading {
        &s.minors.theta[len]
    } else {
        &s.minors.phi[len]
    };
    let d = p.iter().rposition(|&x| x != 0.0).unwrap_or(0);
    if !roots_into(&p[..=d], &mut s.hess, &mut s.roots_re, &mut s.roots_im) {
        return None;
    }
    let w = s.w2.sqrt();
    for r in 0..d {
        s.roots_re[r] *= w;
        s.roots_im[r] *= w;
    }
    Some(d)
}

/// [`roots`], with the closed forms of [`super::quartic`] for degrees 4 and 5
/// (approximations that the search proves or replaces by [`roots`]'s).
/// Returns how many and whether they came from the closed forms.
pub(crate) fn fast_roots(ws: &mut ChainWorkspace) -> Option<(usize, bool)> {
    let s = &mut *ws.poly;
    let d = s.p_deg;
    if (d == 4 || d == 5) && quartic::roots(&s.p[..=d], &mut s.roots_re, &mut s.roots_im) {
        return Some((d, true));
    }
    roots(ws).map(|r| (r, false))
}

/// The roots of a x² + b x + c (a ≠ 0) into re[..2], im[..2], without the
/// cancellation of the textbook formula: q = −(b + sign(b) sqrt(b² − 4ac))/2,
/// x = q/a and c/q for real roots; −b/2a ± i sqrt(4ac − b²)/2|a| otherwise.
pub(super) fn quadratic(a: f64, b: f64, c: f64, re: &mut [f64], im: &mut [f64]) {
    let disc = b * b - 4.0 * a * c;
    if disc >= 0.0 {
        let q = -0.5 * (b + b.signum() * disc.sqrt());
        let (x1, x2) = (q / a, if q == 0.0 { 0.0 } else { c / q });
        (re[0], re[1], im[0], im[1]) = (x1, x2, 0.0, 0.0);
    } else {
        let (mid, half) = (-b / (2.0 * a), (-disc).sqrt() / (2.0 * a.abs()));
        (re[0], re[1], im[0], im[1]) = (mid, mid, half, -half);
    }
}

/// The roots of `ws.poly.p` by faer's general eigensolver on the balanced
/// companion matrix.
pub(crate) fn roots_by_faer(ws: &mut ChainWorkspace) -> Option<usize> {
    let s = &mut *ws.poly;
    let d = s.p_deg;
    companion(&s.p[..=d], &mut s.hess);
    balance(&mut s.hess, d);
    let mut a = ws.square.as_mut().submatrix_mut(0, 0, d, d);
    for i in 0..d {
        for j in 0..d {
            a[(i, j)] = s.hess[i][j];
        }
    }
    evd::evd_real(
        ws.square.as_ref().submatrix(0, 0, d, d),
        faer::ColMut::from_slice_mut(&mut s.roots_re[..d]).as_diagonal_mut(),
        faer::ColMut::from_slice_mut(&mut s.roots_im[..d]).as_diagonal_mut(),
        None,
        None,
        Par::Seq,
        MemStack::new(&mut ws.buffer),
        Spec::default(),
    )
    .ok()
    .map(|()| d)
}

/// The Frobenius companion matrix of p (low order first, degree d = len − 1)
/// into a[..d][..d]: first row −p_{d−1..0}/p_d, ones below the diagonal.
pub(crate) fn companion(p: &[f64], a: &mut Hessenberg) {
    let d = p.len() - 1;
    let lead = p[d];
    for row in &mut a[..d] {
        row[..d].fill(0.0);
    }
    for k in 0..d {
        a[0][k] = -p[d - 1 - k] / lead;
        if k + 1 < d {
            a[k + 1][k] = 1.0;
        }
    }
}

/// LAPACK `gebal`'s scaling (no permutations) of a[..d][..d]: D⁻¹ A D with D
/// a diagonal of powers of 2 that gives each row and column a similar 1-norm.
/// Exact in floating point, it leaves the eigenvalues alone and makes them
/// better conditioned (a companion matrix's rows and columns differ by many
/// orders of magnitude).
pub(crate) fn balance(a: &mut Hessenberg, d: usize) {
    for _ in 0..100 {
        let mut changed = false;
        for i in 0..d {
            let mut col = 0.0;
            let mut row = 0.0;
            for k in 0..d {
                if k != i {
                    col += a[k][i].abs();
                    row += a[i][k].abs();
                }
            }
            if col == 0.0 || row == 0.0 {
                continue;
            }
            let total = col + row;
            let mut f = 1.0;
            let (mut c, mut r) = (col, row);
            while c < r / 2.0 {
                c *= 2.0;
                r /= 2.0;
                f *= 2.0;
            }
            while c >= r * 2.0 {
                c /= 2.0;
                r *= 2.0;
                f /= 2.0;
            }
            if c + r < 0.95 * total {
                changed = true;
                let g = 1.0 / f; // a power of 2: exact
                for k in 0..d {
                    a[i][k] *= g;
                    a[k][i] *= f;
                }
            }
        }
        if !changed {
            break;
        }
    }
}

/// The eigenvalues of the upper Hessenberg a[..d][..d] (overwritten) into
/// wr, wi, by the implicit Francis double-shift QR iteration without the
/// Schur vectors (EISPACK's `hqr`): deflation when a subdiagonal entry is
/// negligible next to its diagonal neighbours, a double step from the
/// bottom 2 × 2 block's eigenvalues started where two consecutive
/// subdiagonals are small, and ad hoc shifts after 10 and 20 idle iterations.
/// Complex pairs come out as (re, +im), (re, −im); real eigenvalues with im
/// exactly 0. Returns false when an eigenvalue takes more than 60 iterations.
///
/// faer's general eigensolver computes the same eigenvalues (the tests check
/// it), but for these small matrices its per-call overhead is most of the cost
/// of a system: about 4 µs for d = 5 and 130 µs for d = 29 against a
/// fraction of that here.
pub(crate) fn hqr(a: &mut Hessenberg, d: usize, wr: &mut [f64], wi: &mut [f64]) -> bool {
    let mut norm = 0.0;
    for i in 0..d {
        for j in i.saturating_sub(1)..d {
            norm += a[i][j].abs();
        }
    }
    let sign = |x: f64, of: f64| if of >= 0.0 { x.abs() } else { -x.abs() };
    // The active block is rows/columns l..=nn; t accumulates ad hoc shifts.
    let mut nn = d;
    let mut t = 0.0;
    while nn > 0 {
        let e = nn - 1; // the last index of the active block
        let mut its = 0;
        loop {
            // The lowest l ≤ e with a negligible a[l][l−1] (or l = 0).
            let mut l = e;
            while l > 0 {
                let mut s = a[l - 1][l - 1].abs() + a[l][l].abs();
                if s == 0.0 {
                    s = norm;
                }
                if a[l][l - 1].abs() + s == s {
                    a[l][l - 1] = 0.0;
                    break;
                }
                l -= 1;
            }
            let mut x = a[e][e];
            if l == e {
                // A 1 × 1 block: one real eigenvalue.
                wr[e] = x + t;
                wi[e] = 0.0;
                nn -= 1;
                break;
            }
            let mut y = a[e - 1][e - 1];
            let mut w = a[e][e - 1] * a[e - 1][e];
            if l + 1 == e {
                // A 2 × 2 block: a real pair or a complex pair.
                let p = 0.5 * (y - x);
                let q = p * p + w;
                let z = q.abs().sqrt();
                x += t;
                if q >= 0.0 {
                    let z = p + sign(z, p);
                    wr[e - 1] = x + z;
                    wr[e] = if z != 0.0 { x - w / z } else { x + z };
                    wi[e - 1] = 0.0;
                    wi[e] = 0.0;
                } else {
                    wr[e - 1] = x + p;
                    wr[e] = x + p;
                    wi[e - 1] = z;
                    wi[e] = -z;
                }
                nn -= 2;
                break;
            }
            if its == 60 {
                return false;
            }
            if its == 10 || its == 20 || its == 30 || its == 40 || its == 50 {
                // An ad hoc shift, to break a cycle.
                t += x;
                for i in 0..=e {
                    a[i][i] -= x;
                }
                let s = a[e][e - 1].abs() + a[e - 1][e - 2].abs();
                x = 0.75 * s;
                y = x;
                w = -0.4375 * s * s;
            }
            its += 1;
            // Where to start the double step: two consecutive small subdiagonals.
            let mut m = e - 2;
            let (mut p, mut q, mut r);
            loop {
                let z = a[m][m];
                let r0 = x - z;
                let s0 = y - z;
                p = (r0 * s0 - w) / a[m + 1][m] + a[m][m + 1];
                q = a[m + 1][m + 1] - z - r0 - s0;
                r = a[m + 2][m + 1];
                let inv = 1.0 / (p.abs() + q.abs() + r.abs());
                p *= inv;
                q *= inv;
                r *= inv;
                if m == l {
                    break;
                }
                let u = a[m][m - 1].abs() * (q.abs() + r.abs());
                let v = p.abs() * (a[m - 1][m - 1].abs() + z.abs() + a[m + 1][m + 1].abs());
                if u + v == v {
                    break;
                }
                m -= 1;
            }
            for i in m + 2..=e {
                a[i][i - 2] = 0.0;
                if i != m + 2 {
                    a[i][i - 3] = 0.0;
                }
            }
            // The double QR step on rows l..=e and columns m..=e.
            for k in m..e {
                if k != m {
                    p = a[k][k - 1];
                    q = a[k + 1][k - 1];
                    r = if k + 1 != e { a[k + 2][k - 1] } else { 0.0 };
                    x = p.abs() + q.abs() + r.abs();
                    if x != 0.0 {
                        let inv = 1.0 / x;
                        p *= inv;
                        q *= inv;
                        r *= inv;
                    }
                }
                let s = sign((p * p + q * q + r * r).sqrt(), p);
                if s == 0.0 {
                    continue;
                }
                if k == m {
                    if l != m {
                        a[k][k - 1] = -a[k][k - 1];
                    }
                } else {
                    a[k][k - 1] = -s * x;
                }
                p += s;
                let inv_s = 1.0 / s;
                x = p * inv_s;
                y = q * inv_s;
                let z = r * inv_s;
                let inv_p = 1.0 / p;
                q *= inv_p;
                r *= inv_p;
                // Rows k, k+1 (and k+2): a loop over whole rows, SIMD code.
                let (upper, lower) = a.split_at_mut(k + 1);
                let row0 = &mut upper[k][k..=e];
                let (row1, lower) = lower.split_first_mut().expect("k + 1 ≤ e");
                let row1 = &mut row1[k..=e];
                if k + 1 != e {
                    let row2 = &mut lower[0][k..=e];
                    for ((a0, a1), a2) in row0.iter_mut().zip(row1).zip(row2) {
                        let h = *a0 + q * *a1 + r * *a2;
                        *a2 -= h * z;
                        *a1 -= h * y;
                        *a0 -= h * x;
                    }
                } else {
                    for (a0, a1) in row0.iter_mut().zip(row1) {
                        let h = *a0 + q * *a1;
                        *a1 -= h * y;
                        *a0 -= h * x;
                    }
                }
                for i in l..=e.min(k + 3) {
                    let mut h = x * a[i][k] + y * a[i][k + 1];
                    if k + 1 != e {
                        h += z * a[i][k + 2];
                        a[i][k + 2] -= h * r;
                    }
                    a[i][k + 1] -= h * q;
                    a[i][k] -= h;
                }
            }
        }
    }
    true
}
