//! Natural frequencies and modal damping of a chain.
//!
//! The derivation, the numerical care and its limits are in
//! docs/chain-modes.md.

use faer::dyn_stack::MemStack;
use faer::linalg::evd;
use faer::{Par, Spec};

use super::{Chain, ChainWorkspace, MAX_DOFS};
use crate::physics::sdof::{DampingClass, System};

/// One damped mode.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Mode {
    /// The mode's |λ| (sqrt(λa λb) for a pair of real poles), rad/s.
    pub magnitude: f64,
    /// Damping ratio ζ = −Re λ / |λ|.
    pub zeta: f64,
    /// Damped frequency |Im λ| for undamped and underdamped modes, else `None`.
    pub wd: Option<f64>,
    /// Damping class.
    pub class: DampingClass,
}

/// The natural frequencies and damped modes of one chain.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Modes {
    n: usize,
    wn: [f64; MAX_DOFS],
    modes: [Mode; MAX_DOFS],
    /// The 2n poles re + i·im from the state matrix (`poles` of them: 0 for
    /// one mass, an undamped chain, or a failed eigensolver), for the peaks.
    pub(crate) poles_re: [f64; 2 * MAX_DOFS],
    pub(crate) poles_im: [f64; 2 * MAX_DOFS],
    pub(crate) poles: usize,
}

impl Modes {
    fn empty(n: usize) -> Modes {
        Modes {
            n,
            wn: [f64::NAN; MAX_DOFS],
            modes: [NO_MODE; MAX_DOFS],
            poles_re: [0.0; 2 * MAX_DOFS],
            poles_im: [0.0; 2 * MAX_DOFS],
            poles: 0,
        }
    }

    /// The undamped natural frequencies wn_1..wn_n, ascending, rad/s.
    pub fn wn(&self) -> &[f64] {
        &self.wn[..self.n]
    }

    /// The damped modes, ordered by |λ|.
    pub fn modes(&self) -> &[Mode] {
        &self.modes[..self.n]
    }
}

const NO_MODE: Mode = Mode {
    magnitude: f64::NAN,
    zeta: f64::NAN,
    wd: None,
    class: DampingClass::Underdamped,
};

/// The natural frequencies and damped modes of `chain` (see the module doc).
///
/// `tol` is the critical-damping tolerance on |ζ − 1|. Allocates nothing. Should
/// an eigensolver not converge (faer reports it; it does not happen for finite
/// inputs), the affected values are NaN.
pub fn modes(chain: &Chain, tol: f64, ws: &mut ChainWorkspace) -> Modes {
    if chain.n > 1 {
        return general(chain, tol, ws);
    }
    let s = System::new(chain.m[0], chain.k[0], chain.c[0], 1.0, tol);
    let mut out = Modes::empty(1);
    out.wn[0] = s.wn;
    out.modes[0] = Mode {
        magnitude: s.wn,
        zeta: s.zeta,
        wd: s.wd,
        class: s.class,
    };
    out
}

/// [`modes`] by the eigensolvers, whatever n (the tests run it on one mass too).
pub(super) fn general(chain: &Chain, tol: f64, ws: &mut ChainWorkspace) -> Modes {
    let n = chain.n;
    let mut out = Modes::empty(n);
    let ok = natural_frequencies(chain, ws, false, &mut out.wn);
    if chain.is_undamped() {
        if ok {
            for r in 0..n {
                out.modes[r] = Mode {
                    magnitude: out.wn[r],
                    zeta: 0.0,
                    wd: Some(out.wn[r]),
                    class: DampingClass::Undamped,
                };
            }
        }
        return out;
    }
    damped_modes(chain, tol, ws, &mut out);
    out
}

/// wn_1..wn_n ascending into `wn`; with `vectors`, the orthonormal
/// eigenvectors of K̃ into the top-left n × n block of `ws.vectors` (column r
/// for wn_r). Returns false when faer does not converge.
pub(crate) fn natural_frequencies(
    chain: &Chain,
    ws: &mut ChainWorkspace,
    vectors: bool,
    wn: &mut [f64; MAX_DOFS],
) -> bool {
    block_frequencies(chain, 0..chain.n, ws, vectors, wn)
}

/// The natural frequencies, ascending, of the masses `block` of the chain
/// with every other mass held still (the rows and columns `block` of K and
/// M), into `wn[..block.len()]`; with `vectors`, their eigenvectors as
/// [`natural_frequencies`]. For the block of every mass, the chain's own.
/// Returns false when faer does not converge.
pub(crate) fn block_frequencies(
    chain: &Chain,
    block: std::ops::Range<usize>,
    ws: &mut ChainWorkspace,
    vectors: bool,
    wn: &mut [f64; MAX_DOFS],
) -> bool {
    let (lo, n) = (block.start, block.len());
    let mut diag = [0.0; MAX_DOFS];
    let mut sub = [0.0; MAX_DOFS];
    for (b, i) in block.enumerate() {
        diag[b] = chain.k_diag(i) / chain.m[i];
        if b + 1 < n {
            sub[b] = -chain.k[i + 1] / (chain.m[i] * chain.m[i + 1]).sqrt();
        }
    }
    debug_assert!(lo + n <= chain.n);
    let mut s = [0.0; MAX_DOFS];
    let diag = faer::ColRef::from_slice(&diag[..n]);
    let sub = faer::ColRef::from_slice(&sub[..n]);
    let u = if vectors {
        Some(ws.vectors.as_mut().submatrix_mut(0, 0, n, n))
    } else {
        None
    };
    let res = evd::tridiagonal_self_adjoint_evd(
        diag.as_diagonal(),
        sub.as_diagonal(),
        faer::ColMut::from_slice_mut(&mut s[..n]).as_diagonal_mut(),
        u,
        Par::Seq,
        MemStack::new(&mut ws.buffer),
        Spec::default(),
    );
    for r in 0..n {
        wn[r] = if res.is_ok() {
            s[r].max(0.0).sqrt()
        } else {
            f64::NAN
        };
    }
    res.is_ok()
}

/// The damped modes of a chain with some damping, from the state matrix, and
/// its poles.
fn damped_modes(chain: &Chain, tol: f64, ws: &mut ChainWorkspace, out: &mut Modes) {
    let dim = 2 * chain.n;
    let mut re = [0.0; 2 * MAX_DOFS];
    let mut im = [0.0; 2 * MAX_DOFS];
    let Some(w0) = state_poles(chain, ws, &mut re, &mut im) else {
        return;
    };
    for r in 0..dim {
        out.poles_re[r] = re[r] * w0;
        out.poles_im[r] = im[r] * w0;
    }
    out.poles = dim;
    form_modes(
        &mut re[..dim],
        &im[..dim],
        w0,
        chain.dampers().iter().sum(),
        tol,
        &mut out.modes,
    );
}

/// The 2n poles, the eigenvalues of the scaled state matrix (module doc),
/// into `re`, `im` divided by the returned ω₀; `None` when faer does not
/// converge.
fn state_poles(
    chain: &Chain,
    ws: &mut ChainWorkspace,
    re: &mut [f64; 2 * MAX_DOFS],
    im: &mut [f64; 2 * MAX_DOFS],
) -> Option<f64> {
    let n = chain.n;
    let dim = 2 * n;
    let mut w0_2 = 0.0f64;
    for i in 0..n {
        w0_2 = w0_2.max(chain.k_diag(i) / chain.m[i]);
    }
    let w0 = w0_2.sqrt();
    let mut a = ws.square.as_mut().submatrix_mut(0, 0, dim, dim);
    a.fill(0.0);
    for i in 0..n {
        a[(i, n + i)] = 1.0;
        a[(n + i, i)] = -(chain.k_diag(i) / chain.m[i]) / w0_2;
        a[(n + i, n + i)] = -(chain.c_diag(i) / chain.m[i]) / w0;
        if i + 1 < n {
            let s = (chain.m[i] * chain.m[i + 1]).sqrt();
            let k = (chain.k[i + 1] / s) / w0_2;
            let c = (chain.c[i + 1] / s) / w0;
            a[(n + i, i + 1)] = k;
            a[(n + i + 1, i)] = k;
            a[(n + i, n + i + 1)] = c;
            a[(n + i + 1, n + i)] = c;
        }
    }
    evd::evd_real(
        ws.square.as_ref().submatrix(0, 0, dim, dim),
        faer::ColMut::from_slice_mut(&mut re[..dim]).as_diagonal_mut(),
        faer::ColMut::from_slice_mut(&mut im[..dim]).as_diagonal_mut(),
        None,
        None,
        Par::Seq,
        MemStack::new(&mut ws.buffer),
        Spec::default(),
    )
    .ok()?;
    Some(w0)
}

/// The modes of a classically damped chain: natural frequencies `wn`
/// (ascending) and each mode's own damping ratio `zeta` (`super::classical`).
/// Mode r's poles are −ζ_r ω_r ± i ω_r √(1 − ζ_r²), so |λ| = ω_r and the
/// order by |λ| is that of wn.
pub(super) fn classical_modes(wn: &[f64], zeta: &[f64], tol: f64) -> Modes {
    let n = wn.len();
    let mut out = Modes::empty(n);
    for r in 0..n {
        out.wn[r] = wn[r];
        let (w, z) = (wn[r], zeta[r]);
        let wd = (z < 1.0).then(|| w * ((1.0 - z) * (1.0 + z)).sqrt());
        out.modes[r] = mode(w, z, wd, z, tol);
    }
    out
}

/// Forms the n modes from the 2n poles (re + i im) · `scale` (see the module doc).
pub(crate) fn form_modes(
    re: &mut [f64],
    im: &[f64],
    scale: f64,
    c_sum: f64,
    tol: f64,
    out: &mut [Mode; MAX_DOFS],
) {
    let n = re.len() / 2;
    let mut count = 0;
    let mut reals = [0.0; 2 * MAX_DOFS];
    let mut nreal = 0;
    for (&x, &y) in re.iter().zip(im) {
        if y > 0.0 && count < n {
            let (x, y) = (x * scale, y * scale);
            let magnitude = x.hypot(y);
            let zeta = (-x / magnitude).max(0.0);
            out[count] = mode(magnitude, zeta, Some(y), c_sum, tol);
            count += 1;
        } else if y == 0.0 && nreal < reals.len() {
            reals[nreal] = x * scale;
            nreal += 1;
        }
    }
    let reals = &mut reals[..nreal];
    reals.sort_by(f64::total_cmp);
    for pair in reals.chunks_exact(2) {
        if count == n {
            break;
        }
        let (a, b) = (pair[0], pair[1]);
        let magnitude = (a * b).sqrt();
        let zeta = -(a + b) / (2.0 * magnitude);
        out[count] = mode(magnitude, zeta, None, c_sum, tol);
        count += 1;
    }
    out[..count].sort_by(|p, q| p.magnitude.total_cmp(&q.magnitude));
}

fn mode(magnitude: f64, zeta: f64, wd: Option<f64>, c_sum: f64, tol: f64) -> Mode {
    let class = DampingClass::classify(c_sum, zeta, tol);
    let wd = match class {
        DampingClass::Undamped | DampingClass::Underdamped => wd,
        _ => None,
    };
    Mode {
        magnitude,
        zeta,
        wd,
        class,
    }
}

/// The undamped modes of a chain as structural engineers scale them (see
/// [`mode_shapes`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ModeShapes {
    n: usize,
    /// `shape[r][j]`: mode r at mass j, its largest component +1.
    shape: [[f64; MAX_DOFS]; MAX_DOFS],
    /// φ_rᵀ M φ_r of the scaled shapes.
    modal_mass: [f64; MAX_DOFS],
    /// Γ_r = φ_rᵀ M ι / φ_rᵀ M φ_r.
    participation: [f64; MAX_DOFS],
    /// Γ_r² φ_rᵀ M φ_r.
    effective_mass: [f64; MAX_DOFS],
}

impl ModeShapes {
    /// Mode `r` (0-based, by ascending natural frequency) at each mass,
    /// scaled to a largest component of +1.
    pub fn shape(&self, r: usize) -> &[f64] {
        &self.shape[r][..self.n]
    }

    /// The modal masses φ_rᵀ M φ_r of the scaled shapes: dividing shape r by
    /// √(modal_mass_r) gives the mass-normalised one.
    pub fn modal_mass(&self) -> &[f64] {
        &self.modal_mass[..self.n]
    }

    /// The participation factors Γ_r = φ_rᵀ M ι / φ_rᵀ M φ_r.
    pub fn participation(&self) -> &[f64] {
        &self.participation[..self.n]
    }

    /// The effective modal masses Γ_r² φ_rᵀ M φ_r (independent of the
    /// scaling; for ι = ones they sum to the total mass).
    pub fn effective_mass(&self) -> &[f64] {
        &self.effective_mass[..self.n]
    }
}

/// The undamped mode shapes of `chain`, from the orthonormal eigenvectors u_r
/// of M^(−1/2) K M^(−1/2) (faer's tridiagonal solver, as for wn): φ_r =
/// M^(−1/2) u_r, mass-normalised, then scaled so that its largest component
/// (in absolute value; of components equal to 1e-12, the first mass's) is
/// +1. `influence` is ι, the direction the input acts in: ones for the
/// ground's motion, the unit vector of the forced mass for a force. NaN
/// everywhere should faer not converge.
pub fn mode_shapes(chain: &Chain, influence: &[f64], ws: &mut ChainWorkspace) -> ModeShapes {
    let n = chain.n;
    let mut out = ModeShapes {
        n,
        shape: [[f64::NAN; MAX_DOFS]; MAX_DOFS],
        modal_mass: [f64::NAN; MAX_DOFS],
        participation: [f64::NAN; MAX_DOFS],
        effective_mass: [f64::NAN; MAX_DOFS],
    };
    let mut wn = [0.0; MAX_DOFS];
    if !natural_frequencies(chain, ws, true, &mut wn) {
        return out;
    }
    for r in 0..n {
        // φ = M^(−1/2) u (mass-normalised), and its largest component.
        let mut phi = [0.0; MAX_DOFS];
        for j in 0..n {
            phi[j] = ws.vectors[(j, r)] / chain.m[j].sqrt();
        }
        // The largest component; of components equal to it within 1e-12
        // (a symmetric shape's, equal but for rounding), the first mass's,
        // so that the sign does not depend on the rounding.
        let top = phi[..n].iter().fold(0.0f64, |t, x| t.max(x.abs()));
        let big = phi[..n]
            .iter()
            .copied()
            .find(|x| x.abs() >= top * (1.0 - 1e-12))
            .unwrap_or(f64::NAN);
        // φᵀ M ι of the mass-normalised shape; scaled by 1/big below.
        let gamma_unit: f64 = (0..n).map(|j| chain.m[j] * phi[j] * influence[j]).sum();
        for j in 0..n {
            out.shape[r][j] = phi[j] / big;
        }
        let modal_mass = 1.0 / (big * big);
        out.modal_mass[r] = modal_mass;
        out.participation[r] = gamma_unit / big / modal_mass;
        out.effective_mass[r] = gamma_unit * gamma_unit;
    }
    out
}
