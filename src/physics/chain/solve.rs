//! The steady state of a chain, X = Z(w)⁻¹ F, by a pivoted tridiagonal solve.
//!
//! The derivation, the numerical care and its limits are in
//! docs/chain-solve.md.

use std::f64::consts::{FRAC_PI_2, PI};

use faer::c64;

use super::{Chain, Excitation, MAX_DOFS};
use crate::physics::atan::atan2;

/// |re| + |im|: the pivot size of LAPACK's complex eliminations.
#[inline(always)]
fn cabs1(re: f64, im: f64) -> f64 {
    re.abs() + im.abs()
}

/// The LU factors, with partial pivoting, of Z(w) for one w, and the rhs
/// derivatives the peak search needs.
#[derive(Clone, Debug)]
pub(crate) struct Lu {
    n: usize,
    /// Multipliers of the eliminations.
    l: [c64; MAX_DOFS],
    /// Whether step i swapped rows i and i + 1.
    swap: [bool; MAX_DOFS],
    /// 1 / U_ii (NaN for a zero last pivot).
    inv: [c64; MAX_DOFS],
    /// U_{i,i+1}.
    u1: [c64; MAX_DOFS],
    /// U_{i,i+2} (the fill-in of a swap).
    u2: [c64; MAX_DOFS],
    /// Whether the last pivot is exactly zero: Z(w) is singular.
    pub(crate) singular: bool,
}

#[inline(always)]
fn c(re: f64, im: f64) -> c64 {
    c64::new(re, im)
}

/// 1/z as conj(z) · (1/|z|²): one division, the same operations as the lanes.
#[inline(always)]
fn recip(z: c64) -> c64 {
    let r = 1.0 / (z.re * z.re + z.im * z.im);
    c(z.re * r, -(z.im * r))
}

#[inline(always)]
fn mul(a: c64, b: c64) -> c64 {
    c(a.re * b.re - a.im * b.im, a.re * b.im + a.im * b.re)
}

#[inline(always)]
fn sub(a: c64, b: c64) -> c64 {
    c(a.re - b.re, a.im - b.im)
}

impl Lu {
    /// Factors Z(w) of `chain`.
    pub(crate) fn new(chain: &Chain, w: f64) -> Lu {
        let zero = c(0.0, 0.0);
        let mut lu = Lu {
            n: chain.n,
            l: [zero; MAX_DOFS],
            swap: [false; MAX_DOFS],
            inv: [zero; MAX_DOFS],
            u1: [zero; MAX_DOFS],
            u2: [zero; MAX_DOFS],
            singular: false,
        };
        lu.factor(chain, w);
        lu
    }

    /// Factors Z(w) of `chain` in place of the current factors (the peak
    /// search reuses one `Lu` for every frequency it tries).
    #[inline]
    pub(crate) fn factor(&mut self, chain: &Chain, w: f64) {
        let n = chain.n;
        let zero = c(0.0, 0.0);
        let lu = self;
        lu.n = n;
        let diag = |i: usize| c(chain.k_diag(i) - chain.m[i] * w * w, chain.c_diag(i) * w);
        let off = |i: usize| {
            if i + 1 < n {
                c(-chain.k[i + 1], -(chain.c[i + 1] * w))
            } else {
                zero
            }
        };
        // The current row i: (a at column i, b at column i + 1).
        let (mut a, mut b) = (diag(0), off(0));
        for i in 0..n - 1 {
            let s = off(i); // Z_{i+1,i}
            let (d1, o1) = (diag(i + 1), off(i + 1));
            let swap = cabs1(s.re, s.im) > cabs1(a.re, a.im);
            let (p0, p1, p2, q0, q1, q2) = if swap {
                (s, d1, o1, a, b, zero)
            } else {
                (a, b, zero, s, d1, o1)
            };
            let inv = recip(p0);
            let l = mul(q0, inv);
            lu.l[i] = l;
            lu.swap[i] = swap;
            lu.inv[i] = inv;
            lu.u1[i] = p1;
            lu.u2[i] = p2;
            a = sub(q1, mul(l, p1));
            b = sub(q2, mul(l, p2));
        }
        lu.singular = a.re == 0.0 && a.im == 0.0;
        lu.inv[n - 1] = recip(a);
    }

    /// Solves Z x = rhs in place (rhs becomes x). For a singular Z, the
    /// particular solution with x_{n−1} = 0; returns the residual y_{n−1} of
    /// the forward sweep (zero exactly when rhs is in the range of Z).
    #[inline]
    pub(crate) fn solve(&self, x: &mut [c64]) -> c64 {
        let n = self.n;
        // Forward: replay the row operations on the rhs.
        let mut cur = x[0];
        for i in 0..n - 1 {
            let next = x[i + 1];
            let (p, q) = if self.swap[i] {
                (next, cur)
            } else {
                (cur, next)
            };
            x[i] = p;
            cur = sub(q, mul(self.l[i], p));
        }
        x[n - 1] = cur;
        let residual = cur;
        self.back(
            x,
            if self.singular {
                c(0.0, 0.0)
            } else {
                mul(cur, self.inv[n - 1])
            },
        );
        residual
    }

    /// Back substitution of U x = y (y in `x`) with x_{n−1} given.
    #[inline]
    fn back(&self, x: &mut [c64], last: c64) {
        let n = self.n;
        x[n - 1] = last;
        for i in (0..n - 1).rev() {
            let mut t = sub(x[i], mul(self.u1[i], x[i + 1]));
            if i + 2 < n {
                t = sub(t, mul(self.u2[i], x[i + 2]));
            }
            x[i] = mul(t, self.inv[i]);
        }
    }

    /// The null vector of a singular Z, scaled so that φ_{n−1} = 1.
    pub(crate) fn null_vector(&self, v: &mut [c64]) {
        v[..self.n].fill(c(0.0, 0.0));
        self.back(v, c(1.0, 0.0));
    }
}

/// The unit right-hand side: e_f for a unit force, (k_1 + i w c_1) e_1 for a
/// unit ground motion.
pub(crate) fn unit_rhs(chain: &Chain, w: f64, x: &mut [c64]) {
    x[..chain.n].fill(c(0.0, 0.0));
    match chain.excitation {
        Excitation::Force { mass } => x[mass - 1] = c(1.0, 0.0),
        Excitation::Base => x[0] = c(chain.k[0], chain.c[0] * w),
    }
}

/// X̂(w), X̂'(w) and X̂''(w) (derivatives in w) of the unit drive at one w,
/// with the factors that gave them: the scratch of the peak search, reused
/// for every frequency it tries so that no evaluation initialises memory.
#[derive(Clone, Debug)]
pub(crate) struct Probe {
    lu: Lu,
    /// X̂(w).
    pub(crate) x: [c64; MAX_DOFS],
    /// X̂'(w).
    pub(crate) dx: [c64; MAX_DOFS],
    /// X̂''(w) (when asked for).
    pub(crate) ddx: [c64; MAX_DOFS],
}

impl Probe {
    /// A probe of `chain` (at w = 0 until [`Probe::eval`]).
    pub(crate) fn new(chain: &Chain) -> Probe {
        let zero = c(0.0, 0.0);
        Probe {
            lu: Lu::new(chain, 0.0),
            x: [zero; MAX_DOFS],
            dx: [zero; MAX_DOFS],
            ddx: [zero; MAX_DOFS],
        }
    }

    /// X̂, X̂' and, when `second`, X̂'' at w, from one factorisation:
    /// Z X' = F' − Z' X and Z X'' = F'' − Z'' X − 2 Z' X', with
    /// Z' = −2w M + i C, Z'' = −2M, F' = i c_1 e_1 (ground motion, else 0),
    /// F'' = 0. False (and the values undefined) when Z(w) is singular.
    pub(crate) fn eval(&mut self, chain: &Chain, w: f64, second: bool) -> bool {
        let n = chain.n;
        let Probe { lu, x, dx, ddx } = self;
        lu.factor(chain, w);
        if lu.singular {
            return false;
        }
        unit_rhs(chain, w, x);
        lu.solve(&mut x[..n]);
        // Z' y for tridiagonal Z' (diag −2w m_i + i c_ii, off −i c_{i+1}).
        let dz = |y: &[c64; MAX_DOFS], i: usize| {
            let mut t = mul(c(-2.0 * w * chain.m[i], chain.c_diag(i)), y[i]);
            if i > 0 {
                t = sub(t, mul(c(0.0, chain.c[i]), y[i - 1]));
            }
            if i + 1 < n {
                t = sub(t, mul(c(0.0, chain.c[i + 1]), y[i + 1]));
            }
            t
        };
        for (i, d) in dx[..n].iter_mut().enumerate() {
            *d = c(0.0, 0.0) - dz(x, i);
        }
        if chain.excitation == Excitation::Base {
            dx[0] += c(0.0, chain.c[0]);
        }
        lu.solve(&mut dx[..n]);
        if second {
            for i in 0..n {
                let t = dz(dx, i);
                ddx[i] = c(
                    2.0 * chain.m[i] * x[i].re - 2.0 * t.re,
                    2.0 * chain.m[i] * x[i].im - 2.0 * t.im,
                );
            }
            lu.solve(&mut ddx[..n]);
        }
        true
    }
}

/// Output buffers of [`Chain::response_rows`], mass-major: the value of mass j
/// (0-based) at row r is at index `j * stride + r`.
#[derive(Debug)]
pub struct ResponseRows<'a> {
    /// Distance between the rows of consecutive masses (≥ the number of rows).
    pub stride: usize,
    /// amplitude_j, m.
    pub amplitude: &'a mut [f64],
    /// phase_j, rad, in (−π, π].
    pub phase: &'a mut [f64],
    /// transmissibility_j = amplitude_j / |u0| (ground motion only; ignored,
    /// and may be `None`, for a force).
    pub transmissibility: Option<&'a mut [f64]>,
    /// When given, the complex amplitudes X̂_j for the unit drive (real parts,
    /// imaginary parts), the solve's own before they become amplitude and
    /// phase; NaN where Z(w) is singular (an undamped resonance). For the
    /// columns of the views that need them ([`Chain::link`]).
    pub unit: Option<(&'a mut [f64], &'a mut [f64])>,
}

/// Rows solved together: each elimination step is one loop over the rows of
/// a chunk, with the pivot choice a select, so the compiler makes SIMD code of
/// it (as of the single mass's response loop).
const CHUNK: usize = 32;

type Rows = [f64; CHUNK];

/// The U rows of every step for a chunk: 1/pivot, U_{i,i+1}, U_{i,i+2}, y_i.
struct Steps {
    inv_re: [Rows; MAX_DOFS],
    inv_im: [Rows; MAX_DOFS],
    u1_re: [Rows; MAX_DOFS],
    u1_im: [Rows; MAX_DOFS],
    u2_re: [Rows; MAX_DOFS],
    u2_im: [Rows; MAX_DOFS],
    y_re: [Rows; MAX_DOFS],
    y_im: [Rows; MAX_DOFS],
}

impl Chain {
    /// Calls `f(row, X̂)` for each forcing frequency `wf[row]`, with X̂ the
    /// steady state of every mass for the unit drive (f0 = 1 or u0 = 1), or
    /// `None` where Z(w) is singular (an undamped resonance). One scalar
    /// factorisation per row, reused storage, no allocation: for the columns
    /// of the named views that need the complex amplitudes ([`Chain::link`]).
    pub fn unit_rows(&self, wf: &[f64], mut f: impl FnMut(usize, Option<&[c64]>)) {
        let n = self.n;
        let mut lu = Lu::new(self, 0.0);
        let mut x = [c(0.0, 0.0); MAX_DOFS];
        for (row, &w) in wf.iter().enumerate() {
            lu.factor(self, w);
            if lu.singular {
                f(row, None);
                continue;
            }
            unit_rhs(self, w, &mut x);
            lu.solve(&mut x[..n]);
            f(row, Some(&x[..n]));
        }
    }

    /// The relative displacement across link `link` (0-based: link i ties
    /// mass i to mass i − 1, link 0 mass 0 to the ground) and the force it
    /// carries, (k_i + i w c_i)(X̂_i − X̂_{i−1}), for the unit-drive solution
    /// `x` at w (the ground's X̂_{−1} is 1 for the ground motion, 0 for a
    /// force).
    ///
    /// Two formulas, and the one with the smaller rounding bound is used:
    /// the plain difference, whose error is ~ε max(|X̂_i|, |X̂_{i−1}|) (large
    /// against a small travel: an absorber locked to its primary, a wheel
    /// that follows the road at low frequency), and the momentum balance of
    /// the masses beyond the link, whose force balances their inertia and
    /// the force applied to them,
    /// (k_i + i w c_i)(X̂_i − X̂_{i−1}) = Σ_{j ≥ i} F̂_j + w² Σ_{j ≥ i} m_j X̂_j,
    /// with error ~ε (Σ |F̂_j| + w² Σ m_j |X̂_j|) / |k_i + i w c_i| (large
    /// where the inertia nearly cancels the applied force).
    #[inline]
    pub fn link(&self, w: f64, x: &[c64], link: usize) -> (c64, c64) {
        let n = self.n;
        assert!(link < n, "no link {link} in a chain of {n}");
        let w2 = w * w;
        let (mut force, mut bound) = (c(0.0, 0.0), 0.0);
        for j in link..n {
            let inertia = c(w2 * self.m[j] * x[j].re, w2 * self.m[j] * x[j].im);
            bound += cabs1(inertia.re, inertia.im);
            force += inertia;
        }
        if let Excitation::Force { mass } = self.excitation
            && mass > link
        {
            force += c(1.0, 0.0);
            bound += 1.0;
        }
        let s = c(self.k[link], w * self.c[link]);
        let below = match (link, self.excitation) {
            (0, Excitation::Base) => c(1.0, 0.0),
            (0, Excitation::Force { .. }) => c(0.0, 0.0),
            _ => x[link - 1],
        };
        let direct = cabs1(x[link].re, x[link].im).max(cabs1(below.re, below.im));
        if direct * cabs1(s.re, s.im) <= bound {
            let travel = sub(x[link], below);
            (travel, mul(s, travel))
        } else {
            (mul(force, recip(s)), force)
        }
    }

    /// The steady state of mass j = 0..n at forcing frequency `w`:
    /// `amplitude[j]` (m) and `phase[j]` (rad, the lag in (−π, π]), and, for a
    /// ground motion, `transmissibility[j]` when given (see the module doc).
    ///
    /// The same bits as one row of [`Chain::response_rows`].
    pub fn response(
        &self,
        w: f64,
        amplitude: &mut [f64],
        phase: &mut [f64],
        transmissibility: Option<&mut [f64]>,
    ) {
        let mut out = ResponseRows {
            stride: 1,
            amplitude,
            phase,
            transmissibility,
            unit: None,
        };
        self.response_rows(&[w], &mut out);
    }

    /// The steady state at every forcing frequency of `wf`, into `out`
    /// (mass-major, see [`ResponseRows`]). O(n) per row, no allocation.
    ///
    /// # Panics
    /// When a buffer is shorter than `(n − 1) * stride + wf.len()` or the
    /// stride is shorter than `wf.len()`.
    pub fn response_rows(&self, wf: &[f64], out: &mut ResponseRows<'_>) {
        let n = self.n;
        let rows = wf.len();
        assert!(out.stride >= rows, "stride {} < {rows} rows", out.stride);
        let need = (n - 1) * out.stride + rows;
        assert!(out.amplitude.len() >= need && out.phase.len() >= need);
        let base = self.excitation == Excitation::Base;
        if base && let Some(t) = &out.transmissibility {
            assert!(t.len() >= need);
        }
        if response_rows_simd(self, wf, out) {
            // The rare exactly singular rows, done again with the null vector.
            for (r, &w) in wf.iter().enumerate() {
                if (0..n).any(|j| out.amplitude[j * out.stride + r].is_nan()) {
                    singular_row(self, w, r, out);
                }
            }
        }
    }
}

/// The kernel of [`Chain::response_rows`], compiled for AVX2 and AVX-512 too
/// and chosen at run time (no FMA contraction: the same bits everywhere).
/// Returns whether a row hit a singular Z (its amplitudes are then NaN).
#[multiversion::multiversion(targets("x86_64+avx512f+avx512dq+avx512vl", "x86_64+avx2"))]
fn response_rows_simd(chain: &Chain, wf: &[f64], out: &mut ResponseRows<'_>) -> bool {
    let zero = [0.0; CHUNK];
    let mut steps = Steps {
        inv_re: [zero; MAX_DOFS],
        inv_im: [zero; MAX_DOFS],
        u1_re: [zero; MAX_DOFS],
        u1_im: [zero; MAX_DOFS],
        u2_re: [zero; MAX_DOFS],
        u2_im: [zero; MAX_DOFS],
        y_re: [zero; MAX_DOFS],
        y_im: [zero; MAX_DOFS],
    };
    let mut singular = false;
    for (c, w) in wf.chunks(CHUNK).enumerate() {
        singular |= chunk(chain, w, c * CHUNK, &mut steps, out);
    }
    singular
}

/// Solves the rows of `w` (at most [`CHUNK`]) and stores them from row `start`:
/// first X̂ itself (re in `amplitude`, im in `phase`), then, mass by mass,
/// amplitude and phase in place. Returns whether a last pivot was zero.
#[inline(always)]
fn chunk(
    chain: &Chain,
    w: &[f64],
    start: usize,
    st: &mut Steps,
    out: &mut ResponseRows<'_>,
) -> bool {
    let n = chain.n;
    let len = w.len();
    let w = &w[..len.min(CHUNK)];
    let forced = chain.driven();
    let base = chain.excitation == Excitation::Base;
    // The current row i: a (column i), b (column i + 1), rhs r.
    let (mut a_re, mut a_im, mut b_re, mut b_im) =
        ([0.0; CHUNK], [0.0; CHUNK], [0.0; CHUNK], [0.0; CHUNK]);
    let (mut r_re, mut r_im) = ([0.0; CHUNK], [0.0; CHUNK]);
    {
        let (kd, cd, m) = (chain.k_diag(0), chain.c_diag(0), chain.m[0]);
        let (ko, co) = if n > 1 {
            (chain.k[1], chain.c[1])
        } else {
            (0.0, 0.0)
        };
        let (f_re, f_c) = if base {
            (chain.k[0], chain.c[0])
        } else if forced == 0 {
            (1.0, 0.0)
        } else {
            (0.0, 0.0)
        };
        for (r, &w) in w.iter().enumerate() {
            a_re[r] = kd - m * w * w;
            a_im[r] = cd * w;
            b_re[r] = -ko;
            b_im[r] = -(co * w);
            r_re[r] = f_re;
            r_im[r] = f_c * w;
        }
    }
    for i in 0..n - 1 {
        // Z_{i+1,i} = s, row i + 1 = (s, d, o) with rhs f.
        let (sk, sc) = (chain.k[i + 1], chain.c[i + 1]);
        let (kd, cd, m) = (chain.k_diag(i + 1), chain.c_diag(i + 1), chain.m[i + 1]);
        let (ok, oc) = if i + 2 < n {
            (chain.k[i + 2], chain.c[i + 2])
        } else {
            (0.0, 0.0)
        };
        let f_re = if !base && forced == i + 1 { 1.0 } else { 0.0 };
        let (inv_re, inv_im) = (&mut st.inv_re[i], &mut st.inv_im[i]);
        let (u1_re, u1_im) = (&mut st.u1_re[i], &mut st.u1_im[i]);
        let (u2_re, u2_im) = (&mut st.u2_re[i], &mut st.u2_im[i]);
        let (y_re, y_im) = (&mut st.y_re[i], &mut st.y_im[i]);
        for (r, &w) in w.iter().enumerate() {
            let (s_re, s_im) = (-sk, -(sc * w));
            let (d_re, d_im) = (kd - m * w * w, cd * w);
            let (o_re, o_im) = (-ok, -(oc * w));
            let swap = cabs1(s_re, s_im) > cabs1(a_re[r], a_im[r]);
            let sel = |x: f64, y: f64| if swap { x } else { y };
            // Pivot row p and the other row q, as in `Lu::new`.
            let (p0r, p0i) = (sel(s_re, a_re[r]), sel(s_im, a_im[r]));
            let (p1r, p1i) = (sel(d_re, b_re[r]), sel(d_im, b_im[r]));
            let (p2r, p2i) = (sel(o_re, 0.0), sel(o_im, 0.0));
            let (p3r, p3i) = (sel(f_re, r_re[r]), sel(0.0, r_im[r]));
            let (q0r, q0i) = (sel(a_re[r], s_re), sel(a_im[r], s_im));
            let (q1r, q1i) = (sel(b_re[r], d_re), sel(b_im[r], d_im));
            let (q2r, q2i) = (sel(0.0, o_re), sel(0.0, o_im));
            let (q3r, q3i) = (sel(r_re[r], f_re), sel(r_im[r], 0.0));
            let rn = 1.0 / (p0r * p0r + p0i * p0i);
            let (ir, ii) = (p0r * rn, -(p0i * rn));
            let (lr, li) = (q0r * ir - q0i * ii, q0r * ii + q0i * ir);
            inv_re[r] = ir;
            inv_im[r] = ii;
            u1_re[r] = p1r;
            u1_im[r] = p1i;
            u2_re[r] = p2r;
            u2_im[r] = p2i;
            y_re[r] = p3r;
            y_im[r] = p3i;
            a_re[r] = q1r - (lr * p1r - li * p1i);
            a_im[r] = q1i - (lr * p1i + li * p1r);
            b_re[r] = q2r - (lr * p2r - li * p2i);
            b_im[r] = q2i - (lr * p2i + li * p2r);
            r_re[r] = q3r - (lr * p3r - li * p3i);
            r_im[r] = q3i - (lr * p3i + li * p3r);
        }
    }
    // The last pivot; zero exactly when Z is singular.
    let mut singular = false;
    for r in 0..len {
        let rn = 1.0 / (a_re[r] * a_re[r] + a_im[r] * a_im[r]);
        singular |= !rn.is_finite();
        let (ir, ii) = (a_re[r] * rn, -(a_im[r] * rn));
        let (tr, ti) = (r_re[r], r_im[r]);
        // x_{n−1}, kept in a/b from here on: a = x_{i+1}, b = x_{i+2}.
        a_re[r] = tr * ir - ti * ii;
        a_im[r] = tr * ii + ti * ir;
    }
    let at = (n - 1) * out.stride + start;
    out.amplitude[at..at + len].copy_from_slice(&a_re[..len]);
    out.phase[at..at + len].copy_from_slice(&a_im[..len]);
    b_re = [0.0; CHUNK];
    b_im = [0.0; CHUNK];
    for i in (0..n - 1).rev() {
        let (inv_re, inv_im) = (&st.inv_re[i], &st.inv_im[i]);
        let (u1_re, u1_im) = (&st.u1_re[i], &st.u1_im[i]);
        let (u2_re, u2_im) = (&st.u2_re[i], &st.u2_im[i]);
        let (y_re, y_im) = (&st.y_re[i], &st.y_im[i]);
        for r in 0..len {
            let tr = y_re[r] - (u1_re[r] * a_re[r] - u1_im[r] * a_im[r]);
            let ti = y_im[r] - (u1_re[r] * a_im[r] + u1_im[r] * a_re[r]);
            let tr = tr - (u2_re[r] * b_re[r] - u2_im[r] * b_im[r]);
            let ti = ti - (u2_re[r] * b_im[r] + u2_im[r] * b_re[r]);
            b_re[r] = a_re[r];
            b_im[r] = a_im[r];
            a_re[r] = tr * inv_re[r] - ti * inv_im[r];
            a_im[r] = tr * inv_im[r] + ti * inv_re[r];
        }
        let at = i * out.stride + start;
        out.amplitude[at..at + len].copy_from_slice(&a_re[..len]);
        out.phase[at..at + len].copy_from_slice(&a_im[..len]);
    }
    if let Some((re, im)) = out.unit.as_mut() {
        for j in 0..n {
            let at = j * out.stride + start;
            re[at..at + len].copy_from_slice(&out.amplitude[at..at + len]);
            im[at..at + len].copy_from_slice(&out.phase[at..at + len]);
        }
    }
    // X̂ → amplitude, phase (and transmissibility), in place.
    let drive = chain.drive.abs();
    for j in 0..n {
        let at = j * out.stride + start;
        let amp = &mut out.amplitude[at..at + len];
        let phase = &mut out.phase[at..at + len];
        match out.transmissibility.as_deref_mut() {
            Some(t) if base => {
                for ((a, p), t) in amp
                    .iter_mut()
                    .zip(phase.iter_mut())
                    .zip(&mut t[at..at + len])
                {
                    (*a, *p, *t) = polar(*a, *p, drive);
                }
            }
            _ => {
                for (a, p) in amp.iter_mut().zip(phase.iter_mut()) {
                    (*a, *p, _) = polar(*a, *p, drive);
                }
            }
        }
    }
    singular
}

/// (|drive| |x|, −arg x in (−π, π], |x|) for x = re + i im.
#[inline(always)]
pub(super) fn polar(re: f64, im: f64, drive: f64) -> (f64, f64, f64) {
    let mag = (re * re + im * im).sqrt();
    // As for one mass: without a drive nothing moves, even at a resonance;
    // a NaN (a singular row) is kept for the caller to see.
    let amp = if drive == 0.0 && !mag.is_nan() {
        0.0
    } else {
        drive * mag
    };
    let p = atan2(-im, re);
    (amp, if p == -PI { PI } else { p }, mag)
}

/// One row at which Z(w) is singular (an undamped resonance): see the module doc.
#[cold]
fn singular_row(chain: &Chain, w: f64, r: usize, out: &mut ResponseRows<'_>) {
    let n = chain.n;
    let lu = Lu::new(chain, w);
    let mut x = [c(0.0, 0.0); MAX_DOFS];
    unit_rhs(chain, w, &mut x);
    let f = x;
    let residual = lu.solve(&mut x[..n]);
    let mut v = [c(0.0, 0.0); MAX_DOFS];
    let excited = lu.singular && (residual.re != 0.0 || residual.im != 0.0);
    if excited {
        lu.null_vector(&mut v);
    }
    // φ·F (unconjugated: Z is complex symmetric, its left null vector is φ).
    let vf = (0..n).fold(c(0.0, 0.0), |s, i| s + mul(v[i], f[i]));
    let drive = chain.drive.abs();
    for j in 0..n {
        let at = j * out.stride + r;
        let moved = excited && (v[j].re != 0.0 || v[j].im != 0.0);
        let (mag, lag) = if moved {
            let sense = mul(v[j], vf).re;
            (
                f64::INFINITY,
                if sense < 0.0 { -FRAC_PI_2 } else { FRAC_PI_2 },
            )
        } else {
            let p = atan2(-x[j].im, x[j].re);
            (x[j].norm(), if p == -PI { PI } else { p })
        };
        out.amplitude[at] = if drive == 0.0 { 0.0 } else { drive * mag };
        out.phase[at] = lag;
        if chain.excitation == Excitation::Base
            && let Some(t) = out.transmissibility.as_deref_mut()
        {
            t[at] = mag;
        }
    }
}
