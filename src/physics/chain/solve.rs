//! The steady state: X = Z(w)⁻¹ F, with the dynamic stiffness
//!
//! ```text
//! Z(w) = K − w² M + i w C,   Z_ii = (k_i + k_{i+1}) − w² m_i + i w (c_i + c_{i+1}),
//!                            Z_{i,i+1} = Z_{i+1,i} = −(k_{i+1} + i w c_{i+1}),
//! ```
//!
//! complex symmetric and tridiagonal, solved in O(n) by Gaussian elimination
//! with partial pivoting (LAPACK's `zgtsv` scheme): at step i the pivot is the
//! larger (in |re| + |im|) of the current diagonal entry and the sub-diagonal
//! entry below it, and a row swap brings one fill-in entry on the second
//! super-diagonal.
//!
//! Why pivoting: near a resonance of a sub-chain Z is not diagonally dominant,
//! and the pivots of the plain Thomas algorithm (ratios of leading principal
//! minors) pass through zero there. A sub-chain's resonance is no resonance
//! of the whole chain (it is the anti-resonance that makes an absorber work),
//! so the solution is perfectly finite while Thomas divides by ~0. With
//! partial pivoting the growth factor of a tridiagonal elimination is at most
//! 2 (Bohte 1975; Higham, *Accuracy and Stability of Numerical Algorithms*,
//! §9.5), so the computed X solves a system within a few ulp of Z: backward
//! stable, whatever w. The sub-diagonal −(k_{i+1} + i w c_{i+1}) never
//! vanishes (k > 0), so only the last pivot can be zero, and it is zero
//! exactly when Z(w) is singular: an undamped resonance (see below).
//!
//! Outputs per mass j, for a drive of amplitude a (f0 or u0) and the solution
//! X̂ for a = 1:
//!
//! ```text
//! amplitude_j = |a| |X̂_j|     (0 when a = 0, even at a resonance, as the single mass)
//! phase_j     = −arg X̂_j       in (−π, π]: the lag behind the excitation
//! transmissibility_j = |X̂_j| = amplitude_j / |u0|   (ground motion only)
//! ```
//!
//! For the ground motion X̂ is the response to u0 = 1, so the phase is the lag
//! behind the ground's displacement u(t) (not behind the force k_1 u + c_1 u').
//!
//! At an exact undamped resonance (Z(w) singular, which needs a mode that no
//! damper strains, e.g. every c = 0) the masses the mode moves get an infinite
//! amplitude and the phase the single mass has there, ±π/2: the limit of the
//! lag as damping vanishes, π/2 where the mode moves mass j in the same sense
//! as the excitation (φ_j (φ·F) > 0) and −π/2 where in the opposite one. The
//! null vector φ comes from the same factors. A mass the mode leaves exactly
//! at rest (φ_j = 0 in floating point) and a mode the excitation does not
//! reach at all (φ·F = 0) get the finite particular solution with the null
//! component set to zero.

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
        let n = chain.n;
        let zero = c(0.0, 0.0);
        let mut lu = Lu {
            n,
            l: [zero; MAX_DOFS],
            swap: [false; MAX_DOFS],
            inv: [zero; MAX_DOFS],
            u1: [zero; MAX_DOFS],
            u2: [zero; MAX_DOFS],
            singular: false,
        };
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
        lu
    }

    /// Solves Z x = rhs in place (rhs becomes x). For a singular Z, the
    /// particular solution with x_{n−1} = 0; returns the residual y_{n−1} of
    /// the forward sweep (zero exactly when rhs is in the range of Z).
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

/// X̂(w), X̂'(w), X̂''(w) (derivatives in w) for the unit drive, from one
/// factorisation: Z X' = F' − Z' X and Z X'' = F'' − Z'' X − 2 Z' X', with
/// Z' = −2w M + i C, Z'' = −2M, F' = i c_1 e_1 (ground motion, else 0), F'' = 0.
///
/// Returns `None` when Z(w) is singular.
pub(crate) fn with_derivatives(
    chain: &Chain,
    w: f64,
    x: &mut [c64; MAX_DOFS],
    dx: &mut [c64; MAX_DOFS],
    ddx: &mut [c64; MAX_DOFS],
) -> Option<()> {
    let n = chain.n;
    let lu = Lu::new(chain, w);
    if lu.singular {
        return None;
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
    for i in 0..n {
        dx[i] = c(0.0, 0.0) - dz(x, i);
    }
    if chain.excitation == Excitation::Base {
        dx[0] += c(0.0, chain.c[0]);
    }
    lu.solve(&mut dx[..n]);
    for i in 0..n {
        let t = dz(dx, i);
        ddx[i] = c(
            2.0 * chain.m[i] * x[i].re - 2.0 * t.re,
            2.0 * chain.m[i] * x[i].im - 2.0 * t.im,
        );
    }
    lu.solve(&mut ddx[..n]);
    Some(())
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
}

/// Rows solved side by side: every step is the same arithmetic on each lane,
/// with the pivot choice a select, so the compiler makes SIMD code of it.
const LANES: usize = 4;

type V = [f64; LANES];

impl Chain {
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

/// The lane kernel of [`Chain::response_rows`], compiled for AVX2 and AVX-512
/// too and chosen at run time (no FMA contraction: the same bits everywhere).
#[multiversion::multiversion(targets("x86_64+avx512f+avx512dq+avx512vl", "x86_64+avx2"))]
fn response_rows_simd(chain: &Chain, wf: &[f64], out: &mut ResponseRows<'_>) -> bool {
    let mut nan = false;
    let mut start = 0;
    while start < wf.len() {
        let len = (wf.len() - start).min(LANES);
        // A short last block repeats its last frequency in the spare lanes.
        let w: V = std::array::from_fn(|l| wf[start + l.min(len - 1)]);
        nan |= block(chain, &w, start, len, out);
        start += len;
    }
    nan
}

#[inline(always)]
fn lanes(f: impl Fn(usize) -> f64) -> V {
    std::array::from_fn(f)
}

/// Solves LANES rows at once and writes the first `len` of them at row `start`.
/// A singular row leaves NaN amplitudes, which [`Chain::response_rows`] redoes:
/// returns whether there is one.
#[inline(always)]
fn block(chain: &Chain, w: &V, start: usize, len: usize, out: &mut ResponseRows<'_>) -> bool {
    let mut nan = false;
    let n = chain.n;
    let zero: V = [0.0; LANES];
    // U rows: 1/pivot, U_{i,i+1}, U_{i,i+2}, and y, for every step.
    let mut inv_re = [zero; MAX_DOFS];
    let mut inv_im = [zero; MAX_DOFS];
    let mut u1_re = [zero; MAX_DOFS];
    let mut u1_im = [zero; MAX_DOFS];
    let mut u2_re = [zero; MAX_DOFS];
    let mut u2_im = [zero; MAX_DOFS];
    let mut y_re = [zero; MAX_DOFS];
    let mut y_im = [zero; MAX_DOFS];
    let diag = |i: usize| -> (V, V) {
        let (kd, cd, m) = (chain.k_diag(i), chain.c_diag(i), chain.m[i]);
        (lanes(|l| kd - m * w[l] * w[l]), lanes(|l| cd * w[l]))
    };
    let off = |i: usize| -> (V, V) {
        if i + 1 < n {
            let (k, c) = (chain.k[i + 1], chain.c[i + 1]);
            (lanes(|_| -k), lanes(|l| -(c * w[l])))
        } else {
            (zero, zero)
        }
    };
    let rhs = |i: usize| -> (V, V) {
        match chain.excitation {
            Excitation::Force { mass } if mass - 1 == i => (lanes(|_| 1.0), zero),
            Excitation::Base if i == 0 => {
                let (k, c) = (chain.k[0], chain.c[0]);
                (lanes(|_| k), lanes(|l| c * w[l]))
            }
            _ => (zero, zero),
        }
    };
    let (mut a_re, mut a_im) = diag(0);
    let (mut b_re, mut b_im) = off(0);
    let (mut r_re, mut r_im) = rhs(0);
    for i in 0..n - 1 {
        let (s_re, s_im) = off(i);
        let (d_re, d_im) = diag(i + 1);
        let (o_re, o_im) = off(i + 1);
        let (f_re, f_im) = rhs(i + 1);
        for l in 0..LANES {
            let swap = cabs1(s_re[l], s_im[l]) > cabs1(a_re[l], a_im[l]);
            let sel = |x: f64, y: f64| if swap { x } else { y };
            // Pivot row p and the other row q, as in `Lu::new`.
            let (p0r, p0i) = (sel(s_re[l], a_re[l]), sel(s_im[l], a_im[l]));
            let (p1r, p1i) = (sel(d_re[l], b_re[l]), sel(d_im[l], b_im[l]));
            let (p2r, p2i) = (sel(o_re[l], 0.0), sel(o_im[l], 0.0));
            let (p3r, p3i) = (sel(f_re[l], r_re[l]), sel(f_im[l], r_im[l]));
            let (q0r, q0i) = (sel(a_re[l], s_re[l]), sel(a_im[l], s_im[l]));
            let (q1r, q1i) = (sel(b_re[l], d_re[l]), sel(b_im[l], d_im[l]));
            let (q2r, q2i) = (sel(0.0, o_re[l]), sel(0.0, o_im[l]));
            let (q3r, q3i) = (sel(r_re[l], f_re[l]), sel(r_im[l], f_im[l]));
            let rn = 1.0 / (p0r * p0r + p0i * p0i);
            let (ir, ii) = (p0r * rn, -(p0i * rn));
            let (lr, li) = (q0r * ir - q0i * ii, q0r * ii + q0i * ir);
            inv_re[i][l] = ir;
            inv_im[i][l] = ii;
            u1_re[i][l] = p1r;
            u1_im[i][l] = p1i;
            u2_re[i][l] = p2r;
            u2_im[i][l] = p2i;
            y_re[i][l] = p3r;
            y_im[i][l] = p3i;
            a_re[l] = q1r - (lr * p1r - li * p1i);
            a_im[l] = q1i - (lr * p1i + li * p1r);
            b_re[l] = q2r - (lr * p2r - li * p2i);
            b_im[l] = q2i - (lr * p2i + li * p2r);
            r_re[l] = q3r - (lr * p3r - li * p3i);
            r_im[l] = q3i - (lr * p3i + li * p3r);
        }
    }
    let drive = chain.drive.abs();
    let transmit = chain.excitation == Excitation::Base;
    // Back substitution, last mass first, writing each mass as it is known.
    let (mut x1r, mut x1i) = (zero, zero); // x_{i+1}
    let (mut x2r, mut x2i) = (zero, zero); // x_{i+2}
    for i in (0..n).rev() {
        let mut xr = zero;
        let mut xi = zero;
        for l in 0..LANES {
            let (ir, ii) = if i == n - 1 {
                let rn = 1.0 / (a_re[l] * a_re[l] + a_im[l] * a_im[l]);
                (a_re[l] * rn, -(a_im[l] * rn))
            } else {
                (inv_re[i][l], inv_im[i][l])
            };
            let (tr, ti) = if i == n - 1 {
                (r_re[l], r_im[l])
            } else {
                let tr = y_re[i][l] - (u1_re[i][l] * x1r[l] - u1_im[i][l] * x1i[l]);
                let ti = y_im[i][l] - (u1_re[i][l] * x1i[l] + u1_im[i][l] * x1r[l]);
                (
                    tr - (u2_re[i][l] * x2r[l] - u2_im[i][l] * x2i[l]),
                    ti - (u2_re[i][l] * x2i[l] + u2_im[i][l] * x2r[l]),
                )
            };
            xr[l] = tr * ir - ti * ii;
            xi[l] = tr * ii + ti * ir;
        }
        let at = i * out.stride + start;
        for l in 0..len {
            let mag = (xr[l] * xr[l] + xi[l] * xi[l]).sqrt();
            nan |= mag.is_nan();
            out.amplitude[at + l] = if drive == 0.0 && !mag.is_nan() {
                0.0
            } else {
                drive * mag
            };
            let p = atan2(-xi[l], xr[l]);
            out.phase[at + l] = if p == -PI { PI } else { p };
        }
        if transmit && let Some(t) = out.transmissibility.as_deref_mut() {
            for l in 0..len {
                t[at + l] = (xr[l] * xr[l] + xi[l] * xi[l]).sqrt();
            }
        }
        x2r = x1r;
        x2i = x1i;
        x1r = xr;
        x1i = xi;
    }
    nan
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
