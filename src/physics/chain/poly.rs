//! The polynomials of the exact peak search, and their real roots.
//!
//! With λ = ω μ (ω = (Π k_i/m_i)^{1/(2n)}, the geometric mean of the natural
//! frequencies, so that the coefficients stay near 1) and the symmetric
//! scaling S = M^{-1/2}/ω, the dynamic stiffness becomes the tridiagonal
//! matrix polynomial Ẑ(μ) = S (λ² M + λ C + K) S with
//!
//! ```text
//! d̂_i(μ) = μ² + μ c_ii/(m_i ω) + k_ii/(m_i ω²)          (diagonal, monic)
//! ê_i(μ) = (k_i + ω μ c_i) / (ω² sqrt(m_{i−1} m_i))       (−Ẑ_{i−1,i}, i ≥ 1)
//! ```
//!
//! Its leading and trailing principal minors follow the continuant recurrences
//!
//! ```text
//! θ_{−1} = 1, θ_0 = d̂_0, θ_i = d̂_i θ_{i−1} − ê_i² θ_{i−2}        (rows 0..=i)
//! φ_n = 1, φ_{n−1} = d̂_{n−1}, φ_i = d̂_i φ_{i+1} − ê_{i+1}² φ_{i+2} (rows i..n)
//! ```
//!
//! and by Cramer's rule the response of mass j to a force on mass f is
//! X_j ∝ N_j / D with D = θ_{n−1} and, for a = min(j, f), b = max(j, f),
//! N_j = θ_{a−1} φ_{b+1} Π_{i=a+1..=b} ê_i (for the ground motion, f = 0 and an
//! extra factor ê_0 = (k_1 + ω μ c_1)/(ω² m_1), the drive's own k_1 + i w c_1).
//! Constant factors do not move stationary points, so they are dropped.
//!
//! On μ = iν (t = ν² = w²/ω²) a real polynomial p(μ) = Σ p_k μ^k gives
//! p(iν) = E(t) + iν O(t), E = Σ_{k even} (−1)^{k/2} p_k t^{k/2},
//! O = Σ_{k odd} (−1)^{(k−1)/2} p_k t^{(k−1)/2}, and |p(iν)|² = E² + t O², a
//! polynomial in t of degree deg p. So |X_j|² ∝ A_j(t)/B(t) with
//! A_j = |N_j(iν)|², B = |D(iν)|², and the stationary points are the roots of
//!
//! ```text
//! P_j = A_j' B − A_j B'      (degree deg A_j + deg B − 1 ≤ 4n − 3, 4n − 2 for the ground motion).
//! ```
//!
//! Without damping everything is real in t (d̂_i = k_ii/(m_i ω²) − t, ê_i
//! constant) and X_j ∝ N_j(t)/D(t) itself, so the stationary points of X_j are
//! the roots of Q_j = N_j' D − N_j D' (degree ≤ 2n − 2).
//!
//! Roots: the eigenvalues of the companion matrix, balanced (LAPACK's `gebal`
//! diagonal scaling by powers of 2, which improves the roots without rounding
//! the matrix), by faer's general eigensolver. [`super::peaks`] then polishes
//! each root by Newton on the derivative of |X_j|² computed through the
//! tridiagonal solve, not through these coefficients.

use faer::dyn_stack::MemStack;
use faer::linalg::evd;
use faer::{Par, Spec};

use super::{Chain, ChainWorkspace, Excitation, MAX_DOFS, MAX_PEAK_DEGREE};

/// Coefficients of a polynomial of degree ≤ 2 [`MAX_DOFS`] (low order first).
const MINOR: usize = 2 * MAX_DOFS + 1;

/// The polynomial scratch of a workspace.
#[derive(Clone, Debug)]
pub(crate) struct Scratch {
    /// θ_{i−1} at index i (degree 2i in μ), i = 0..=n.
    theta: [[f64; MINOR]; MAX_DOFS + 1],
    /// φ_i at index i (degree 2(n − i) in μ), i = 0..=n.
    phi: [[f64; MINOR]; MAX_DOFS + 1],
    /// |D(iν)|² (damped) or D(t) (undamped).
    b: [f64; MINOR],
    /// A_j or N_j.
    a: [f64; MINOR],
    /// P_j or Q_j.
    pub(crate) p: [f64; MAX_PEAK_DEGREE + 1],
    /// Degree of `p`.
    pub(crate) p_deg: usize,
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
            theta: [[0.0; MINOR]; MAX_DOFS + 1],
            phi: [[0.0; MINOR]; MAX_DOFS + 1],
            b: [0.0; MINOR],
            a: [0.0; MINOR],
            p: [0.0; MAX_PEAK_DEGREE + 1],
            p_deg: 0,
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

/// |p(iν)|² as a polynomial in t = ν², into out[..=deg p] (see the module doc).
fn abs2_on_axis(p: &[f64], out: &mut [f64]) {
    let deg = p.len() - 1;
    let mut e = [0.0; MAX_DOFS + 1];
    let mut o = [0.0; MAX_DOFS + 1];
    for (k, &x) in p.iter().enumerate() {
        let sign = if (k / 2) % 2 == 0 { 1.0 } else { -1.0 };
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

impl Scratch {
    /// The continuants of `chain` (module doc): θ and φ in μ (damped) or in t
    /// (undamped), and B = |D|² or D.
    pub(crate) fn build(&mut self, chain: &Chain) {
        let n = chain.n;
        let mut w2 = 0.0;
        for i in 0..n {
            w2 += (chain.k[i] / chain.m[i]).ln();
        }
        let w2 = (w2 / n as f64).exp();
        let w = w2.sqrt();
        self.w2 = w2;
        let undamped = chain.is_undamped();
        self.undamped = undamped;
        // d̂_i and ê_i² as small polynomials (in μ, or in t when undamped).
        let d = |i: usize| -> [f64; 3] {
            let (m, kd, cd) = (chain.m[i], chain.k_diag(i), chain.c_diag(i));
            if undamped {
                [kd / m / w2, -1.0, 0.0]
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
                    next[k] -= tmp[k];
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
                    next[k] -= tmp[k];
                }
            }
            self.phi[i] = next;
        }
        let dlen = step * n + 1;
        if self.undamped {
            self.b[..dlen].copy_from_slice(&self.theta[n][..dlen]);
        } else {
            abs2_on_axis(&self.theta[n][..dlen], &mut self.b);
        }
    }

    /// The peak polynomial of mass `j` (0-based) into `p`: P_j (damped) or Q_j
    /// (undamped), with exact zero leading coefficients dropped.
    pub(crate) fn peak_polynomial(&mut self, chain: &Chain, j: usize) {
        let n = chain.n;
        let w2 = self.w2;
        let w = w2.sqrt();
        let step = if self.undamped { 1 } else { 2 };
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
        mul(&self.theta[a][..lt], &self.phi[b + 1][..lp], &mut tmp);
        let mut len = lt + lp - 1;
        num[..len].copy_from_slice(&tmp[..len]);
        let undamped = self.undamped;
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
        let (alen, blen) = if self.undamped {
            self.a[..len].copy_from_slice(&num[..len]);
            (len, dlen)
        } else {
            abs2_on_axis(&num[..len], &mut self.a);
            (len, dlen)
        };
        // P = A' B − A B' (the same with N, D when undamped).
        let deg = alen + blen - 3;
        let p = &mut self.p;
        p[..=deg].fill(0.0);
        for i in 1..alen {
            for k in 0..blen {
                p[i - 1 + k] += i as f64 * self.a[i] * self.b[k];
            }
        }
        for i in 0..alen {
            for k in 1..blen {
                p[i + k - 1] -= k as f64 * self.a[i] * self.b[k];
            }
        }
        let mut deg = deg;
        while deg > 0 && p[deg] == 0.0 {
            deg -= 1;
        }
        self.p_deg = deg;
    }
}

/// The roots of `ws.poly.p` (degree `ws.poly.p_deg`) into `roots_re/roots_im`,
/// from the balanced companion matrix. Returns how many, 0 when faer does not
/// converge.
pub(crate) fn roots(ws: &mut ChainWorkspace) -> usize {
    let s = &mut *ws.poly;
    let d = s.p_deg;
    if d == 0 {
        return 0;
    }
    let lead = s.p[d];
    let mut a = ws.square.as_mut().submatrix_mut(0, 0, d, d);
    a.fill(0.0);
    // Frobenius form: first row −p_{d−1..0}/p_d, ones below the diagonal.
    for k in 0..d {
        a[(0, k)] = -s.p[d - 1 - k] / lead;
        if k + 1 < d {
            a[(k + 1, k)] = 1.0;
        }
    }
    balance(a);
    let res = evd::evd_real(
        ws.square.as_ref().submatrix(0, 0, d, d),
        faer::ColMut::from_slice_mut(&mut s.roots_re[..d]).as_diagonal_mut(),
        faer::ColMut::from_slice_mut(&mut s.roots_im[..d]).as_diagonal_mut(),
        None,
        None,
        Par::Seq,
        MemStack::new(&mut ws.buffer),
        Spec::default(),
    );
    if res.is_err() { 0 } else { d }
}

/// LAPACK `gebal`'s scaling (no permutations): D⁻¹ A D with D a diagonal of
/// powers of 2 making each row and column of similar 1-norm. Exact in
/// floating point, it leaves the eigenvalues alone and makes them better
/// conditioned.
fn balance(mut a: faer::MatMut<'_, f64>) {
    let d = a.nrows();
    let radix = 2.0f64;
    for _ in 0..100 {
        let mut changed = false;
        for i in 0..d {
            let mut col = 0.0;
            let mut row = 0.0;
            for k in 0..d {
                if k != i {
                    col += a[(k, i)].abs();
                    row += a[(i, k)].abs();
                }
            }
            if col == 0.0 || row == 0.0 {
                continue;
            }
            let total = col + row;
            let mut f = 1.0;
            let (mut c, mut r) = (col, row);
            while c < r / radix {
                c *= radix;
                r /= radix;
                f *= radix;
            }
            while c >= r * radix {
                c /= radix;
                r *= radix;
                f /= radix;
            }
            if c + r < 0.95 * total {
                changed = true;
                for k in 0..d {
                    a[(i, k)] /= f;
                    a[(k, i)] *= f;
                }
            }
        }
        if !changed {
            break;
        }
    }
}
