//! The homogeneous part: damping classes, characteristic roots and the two
//! basis functions of each class, with their derivative bounds.

use super::brent::brent;
use super::guide::ExitTable;
use super::halley::halley_bracketed;
use super::response::Response;
use super::{MAX_DEPTH, SLACK, STACK_LEN};
use crate::physics::sdof::DampingClass;
use crate::physics::sincos::sin_cos;
use std::f64::consts::{E, FRAC_PI_2, PI};

/// The damping class of `m y'' + c y' + k y = 0`, exactly as the `system`
/// metrics classify it (the same ζ, the same tolerance), so that the closed
/// form chosen here always matches the row's `damping_class`.
pub(super) fn classify(m: f64, k: f64, c: f64, tol: f64) -> DampingClass {
    DampingClass::classify(c, damping_ratio(m, k, c), tol)
}

/// Parameters of `m y'' + c y' + k y = f0 sin(wf t)`, `y(0) = y0`,
/// `y'(0) = v0` (SI units).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Oscillator {
    /// Mass `m > 0` (kg).
    pub m: f64,
    /// Stiffness `k > 0` (N/m).
    pub k: f64,
    /// Viscous damping `c >= 0` (N·s/m).
    pub c: f64,
    /// Force amplitude `f0` (N) of `f0 sin(wf t)`.
    pub f0: f64,
    /// Forcing angular frequency `wf >= 0` (rad/s).
    pub wf: f64,
    /// Initial displacement `y(0)` (m).
    pub y0: f64,
    /// Initial velocity `y'(0)` (m/s).
    pub v0: f64,
}

impl Oscillator {
    /// Whether the parameters satisfy `m > 0`, `k > 0`, `c >= 0`, `wf >= 0`
    /// with every field finite, the domain on which the closed forms hold.
    #[must_use]
    pub fn is_valid(&self) -> bool {
        let finite = [self.m, self.k, self.c, self.f0, self.wf, self.y0, self.v0]
            .iter()
            .all(|x| x.is_finite());
        finite && self.m > 0.0 && self.k > 0.0 && self.c >= 0.0 && self.wf >= 0.0
    }

    /// Precomputes the closed-form response `y(t)` of
    /// `m y'' + c y' + k y = f0 sin(wf t)`; `tol` bounds `|zeta - 1|` for the
    /// critical class. Equivalent to [`Response::new`].
    #[must_use]
    pub fn response(&self, tol: f64) -> Response {
        Response::new(self, tol)
    }
}

/// Damping ratio `zeta = c / (2 sqrt(k m))`, evaluated as the `system`
/// metrics evaluate it.
#[must_use]
pub fn damping_ratio(m: f64, k: f64, c: f64) -> f64 {
    c / (2.0 * (k * m).sqrt())
}

/// `c² - 4 k m` with the rounding error of `k m` compensated. Near critical
/// damping this difference is tiny and everything downstream (`wd`, `g`)
/// inherits its relative error, so a plain evaluation would lose most digits.
pub(super) fn discriminant(m: f64, k: f64, c: f64) -> f64 {
    let km = k * m;
    let km_err = k.mul_add(m, -km);
    c.mul_add(c, -4.0 * km) - 4.0 * km_err
}

/// `t · sin(x t) / (x t)`, i.e. `sin(x t) / x`, continuous at `x = 0`.
pub(super) fn t_sinc(x: f64, t: f64) -> f64 {
    // `sin` is accurate in relative terms all the way down to subnormals, so
    // the quotient only needs guarding at exactly zero.
    if x == 0.0 { t } else { sin_cos(x * t).0 / x }
}

/// `(cos(x t), sin(x t) / x)` from one [`sin_cos`], the second continuous
/// at `x = 0` as in [`t_sinc`].
pub(super) fn cos_sinc(x: f64, t: f64) -> (f64, f64) {
    let (s, c) = sin_cos(x * t);
    (c, if x == 0.0 { t } else { s / x })
}

/// Shape of the two homogeneous basis functions `b0`, `b1`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) enum Form {
    /// `b0 = e^(-a t) cos(w t)`, `b1 = e^(-a t) sin(w t) / w`.
    Osc { w: f64 },
    /// `b0 = e^(-a t)`, `b1 = t e^(-a t)`.
    Double,
    /// Mildly overdamped, `b0 = e^(-a t) cosh(g t)`, `b1 = e^(-a t) sinh(g t) / g`,
    /// evaluated as `e^(-r1 t) (1 + e^(-2 g t)) / 2` and
    /// `e^(-r1 t) (1 - e^(-2 g t)) / (2 g)`.
    Hyp { g: f64, r1: f64 },
    /// Strongly overdamped, modal basis `b0 = e^(-r1 t)`, `b1 = e^(-r2 t)`.
    Modal { g: f64, r1: f64, r2: f64 },
}

/// Characteristic data of `y'' + 2 a y' + w2 y = 0`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Modes {
    pub(super) a: f64,
    pub(super) w2: f64,
    pub(super) form: Form,
}

impl Modes {
    pub(super) fn new(m: f64, k: f64, c: f64, class: DampingClass) -> Self {
        let wn2 = k / m;
        let a = c / (2.0 * m);
        match class {
            DampingClass::Undamped => Self {
                a: 0.0,
                w2: wn2,
                form: Form::Osc { w: wn2.sqrt() },
            },
            // The basis `(1, t) e^(-a t)` solves `y'' + 2a y' + a² y = 0`; using
            // `a²` keeps derivative coefficients consistent with the basis.
            DampingClass::CriticallyDamped => Self {
                a,
                w2: a * a,
                form: Form::Double,
            },
            DampingClass::Underdamped => {
                // `max` absorbs the sign of a discriminant that rounds to the
                // wrong side of zero right at the class boundary.
                let w = (-discriminant(m, k, c)).max(0.0).sqrt() / (2.0 * m);
                Self {
                    a,
                    w2: wn2,
                    form: Form::Osc { w },
                }
            }
            DampingClass::Overdamped => {
                let g = discriminant(m, k, c).max(0.0).sqrt() / (2.0 * m);
                let r2 = a + g;
                // `a - g` cancels when `g ≈ a`; `(a² - g²) / (a + g)` does not.
                let r1 = wn2 / r2;
                // With `2g >= a` the modal coefficients `(…)/(2g)` are well
                // conditioned; below it the combined hyperbolic form is used,
                // whose coefficients stay bounded as `g -> 0`.
                let form = if 2.0 * g >= a {
                    Form::Modal { g, r1, r2 }
                } else {
                    Form::Hyp { g, r1 }
                };
                Self { a, w2: wn2, form }
            }
        }
    }

    /// Basis values `[b0(t), b1(t)]`.
    pub(super) fn basis(&self, t: f64) -> [f64; 2] {
        self.basis_decay(t).0
    }

    /// Basis values `[b0(t), b1(t)]` and the decay factors at `t` that
    /// [`Modes::basis_sup_from`] takes: the same exponentials, so a search
    /// that bounds an interval from `t` on needs no other.
    pub(super) fn basis_decay(&self, t: f64) -> ([f64; 2], [f64; 2]) {
        match self.form {
            Form::Osc { w } => {
                let e = (-self.a * t).exp();
                let (c, s) = cos_sinc(w, t);
                ([e * c, e * s], [e, e])
            }
            Form::Double => {
                let e = (-self.a * t).exp();
                ([e, t * e], [e, e])
            }
            Form::Hyp { g, r1 } => {
                let e = (-r1 * t).exp();
                let x = 2.0 * g * t;
                let em = (-x).exp_m1();
                let s = if x > 0.0 { -em / (2.0 * g) } else { t };
                ([e * (1.0 + 0.5 * em), e * s], [e, e])
            }
            Form::Modal { r1, r2, .. } => {
                let d = [(-r1 * t).exp(), (-r2 * t).exp()];
                (d, d)
            }
        }
    }

    /// [`Modes::basis_decay`] at `t = 0`, where every form's exponentials
    /// are 1: the basis is `[1, 0]` (`[1, 1]` for the modal form).
    pub(super) fn at_zero(&self) -> ([f64; 2], [f64; 2]) {
        match self.form {
            Form::Modal { .. } => ([1.0; 2], [1.0; 2]),
            _ => ([1.0, 0.0], [1.0; 2]),
        }
    }

    /// The shift of the basis by `r >= 0`: the matrix `M` with
    /// `b(t + r) = M b(t)` for every `t`, and the factors `D` with
    /// `decay(t + r) = D decay(t)` (componentwise; see [`Modes::basis_decay`]).
    ///
    /// The basis spans the solutions, which a shift in time maps to
    /// solutions, so `M` is constant. Its entries are the basis at `r`:
    /// `M = [[b0(r), -kappa b1(r)], [b1(r), b0(r)]]` with `kappa = w²` for the
    /// oscillation, `-g²` for the hyperbolic form and 0 for the double root
    /// (the addition theorems of cos and cosh; `(t + r) e^(-a (t + r))`), and
    /// `M = diag(b0(r), b1(r))` for the modal form. A search that visits
    /// points `t0 + r` with few distinct `r` evaluates the basis by these
    /// products instead of exponentials and sines.
    pub(super) fn shift(&self, r: f64) -> ([[f64; 2]; 2], [f64; 2]) {
        let ([b0, b1], decay) = self.basis_decay(r);
        let kappa = match self.form {
            Form::Osc { w } => w * w,
            Form::Double => 0.0,
            Form::Hyp { g, .. } => -g * g,
            Form::Modal { .. } => return ([[b0, 0.0], [0.0, b1]], decay),
        };
        ([[b0, -kappa * b1], [b1, b0]], decay)
    }

    /// The fastest decay rate among the decay factors (see
    /// [`Modes::basis_decay`]): `r2` for the modal form, `a` otherwise.
    pub(super) fn fastest_rate(&self) -> f64 {
        match self.form {
            Form::Modal { r2, .. } => r2,
            _ => self.a,
        }
    }

    /// Upper bounds of `|b0|` and `|b1|` over `[t0, t1]`, `0 <= t0 <= t1`.
    pub(super) fn basis_sup(&self, t0: f64, t1: f64) -> [f64; 2] {
        self.basis_sup_from(self.basis_decay(t0).1, t1)
    }

    /// [`Modes::basis_sup`] from the decay factors `d0` at `t0` (see
    /// [`Modes::basis_decay`]).
    pub(super) fn basis_sup_from(&self, d0: [f64; 2], t1: f64) -> [f64; 2] {
        let e = d0[0];
        match self.form {
            // |sin(w t)/w| <= min(t, 1/w); `1/0 = inf` handles `w = 0`.
            Form::Osc { w } => [e, e * t1.min(1.0 / w)],
            Form::Double => [e, e * t1],
            // (1 + e^(-2gt))/2 <= 1 and (1 - e^(-2gt))/(2g) <= min(t, 1/(2g)).
            Form::Hyp { g, .. } => [e, e * t1.min(0.5 / g)],
            Form::Modal { .. } => d0,
        }
    }
}

/// A homogeneous solution, stored as basis coefficients of itself and of its
/// first four derivatives: `h^(n)(t) = coef[n][0] b0(t) + coef[n][1] b1(t)`.
#[derive(Clone, Copy, Debug)]
pub(super) struct Homog {
    pub(super) modes: Modes,
    pub(super) coef: [[f64; 2]; 5],
    pub(super) zero: bool,
}

impl Homog {
    /// Solution with `h(0) = p`, `h'(0) = s`.
    pub(super) fn new(modes: Modes, p: f64, s: f64) -> Self {
        let a = modes.a;
        // Each derivative is again a homogeneous solution; its initial values
        // follow from the ODE: h^(n+2)(0) = -2a h^(n+1)(0) - w2 h^(n)(0).
        let mut d = [0.0; 6];
        d[0] = p;
        d[1] = s;
        for n in 2..6 {
            d[n] = -2.0 * a * d[n - 1] - modes.w2 * d[n - 2];
        }
        let mut coef = [[0.0; 2]; 5];
        match modes.form {
            Form::Modal { g, r1, r2 } => {
                // Powers of the roots directly, rather than the recurrence
                // above, avoid cancellation in `(r2 - 2a)`-type terms.
                let mut c1 = (r2 * p + s) / (2.0 * g);
                let mut c2 = -(r1 * p + s) / (2.0 * g);
                for row in &mut coef {
                    *row = [c1, c2];
                    c1 *= -r1;
                    c2 *= -r2;
                }
            }
            _ => {
                for (n, row) in coef.iter_mut().enumerate() {
                    *row = [d[n], a.mul_add(d[n], d[n + 1])];
                }
            }
        }
        Self {
            modes,
            coef,
            zero: p == 0.0 && s == 0.0,
        }
    }

    pub(super) fn value(&self, n: usize, b: [f64; 2]) -> f64 {
        self.coef[n][0] * b[0] + self.coef[n][1] * b[1]
    }

    /// Bound on `|h^(n)|` over an interval whose basis bounds are `s`.
    pub(super) fn sup(&self, n: usize, s: [f64; 2]) -> f64 {
        self.coef[n][0].abs() * s[0] + self.coef[n][1].abs() * s[1]
    }

    /// A time after which `|h(t)| <= level` is guaranteed (`level > 0`), from
    /// a decreasing envelope of `|h|`. Infinite when there is no decay.
    pub(super) fn envelope_time(&self, level: f64) -> f64 {
        let [al, be] = self.coef[0];
        let (al, be) = (al.abs(), be.abs());
        // `x e^(-r t) <= level` for all `t >= ln(x/level)/r`.
        let after = |x: f64, r: f64| {
            if x > level {
                (x.ln() - level.ln()) / r
            } else {
                0.0
            }
        };
        // `e^(-r t) (al + be t) <= e^(-r t/2) (al + 2 be/(r e))` because
        // `t e^(-r t/2) <= 2/(r e)`; valid whatever the oscillation.
        let linear = |r: f64| 2.0 * after(al + 2.0 * be / (r * E), r);
        let a = self.modes.a;
        match self.modes.form {
            Form::Osc { w } => {
                if a <= 0.0 {
                    return f64::INFINITY;
                }
                // `|al cos + (be/w) sin| <= hypot(al, be/w)`: the exact envelope.
                let exact = if w > 0.0 {
                    after(al.hypot(be / w), a)
                } else {
                    f64::INFINITY
                };
                exact.min(linear(a))
            }
            Form::Double => linear(a),
            Form::Hyp { g, r1 } => {
                let flat = if g > 0.0 {
                    after(al + be * (0.5 / g), r1)
                } else {
                    f64::INFINITY
                };
                flat.min(linear(r1))
            }
            Form::Modal { r1, .. } => after(al + be, r1),
        }
    }

    /// `sup { t >= 0 : |h(t)| > level }` (0 when the set is empty), for
    /// `level > 0` and a decaying solution.
    ///
    /// Intervals of `[0, T_env]` are examined right to left, so everything to
    /// the right of the current interval is already known to satisfy
    /// `|h| <= level`. With `tm` the midpoint, `r` the half-width and `M` a bound
    /// of `|h''|` on the interval, Taylor's theorem gives
    /// `|h| <= |h(tm)| + r |h'(tm)| + r² M / 2` there, so the interval is dropped
    /// when that is `<= level`. When `|h'(tm)| > r M`, `h'` has no zero, `h` is
    /// monotone and the crossing, if any, is unique and bracketed; otherwise the
    /// interval is halved.
    pub(super) fn last_exceedance(&self, level: f64) -> f64 {
        self.last_exceedance_with(level, None)
    }

    /// [`Homog::last_exceedance`], the exit of a decaying oscillation
    /// refined from the estimate of `exit` when given (the same root).
    pub(super) fn last_exceedance_with(&self, level: f64, exit: Option<&ExitTable>) -> f64 {
        let closed = match self.modes.form {
            Form::Osc { w } => self.last_exit_osc(level, w, exit),
            _ => self.last_exit_monotone(level),
        };
        closed.unwrap_or_else(|| self.last_exceedance_search(level))
    }

    /// [`Homog::last_exceedance`] of the critical and overdamped forms in
    /// closed form, or `None` for the search to decide.
    ///
    /// `h'` is again a homogeneous solution of the same form, a combination
    /// of two exponentials (or `(1, t) e^(-a t)`), so it has at most one
    /// zero `t*` after 0, in closed form: `-γ/δ` for `e^(-a t) (γ + δ t)`,
    /// `ln(-c2/c1) / (2g)` for `c1 e^(-r1 t) + c2 e^(-r2 t)`, and
    /// `atanh(-γ g/δ) / g` for `e^(-a t) (γ cosh(g t) + δ sinh(g t)/g)`. So
    /// `h` is monotone on `[0, t*]` and on `[t*, inf)`, where it decays to 0
    /// and `|h|` decreases. If `|h(t*)|` is above the level, the exit is on
    /// `[t*, T_env]`, with `T_env` the envelope's time, after which `|h|`
    /// is below the level; otherwise it is on `[0, t*]` (or `[0, T_env]`
    /// without a `t*` before `T_env`), or at 0 when `|h(0)|` is not above the
    /// level. In either bracket `h` is monotone and crosses the level once,
    /// which Halley's method refines.
    fn last_exit_monotone(&self, level: f64) -> Option<f64> {
        let t_env = self.envelope_time(level);
        if !(t_env > 0.0 && t_env.is_finite() && level > 0.0) {
            return None;
        }
        let [ga, de] = self.coef[1];
        let a = self.modes.a;
        // The slowest decay rate, for the first estimate below.
        let (stationary, rate) = match self.modes.form {
            Form::Double => (-ga / de, a),
            Form::Modal { g, r1, .. } => ((-de / ga).ln() / (2.0 * g), r1),
            Form::Hyp { g, r1 } => ((-ga * g / de).atanh() / g, r1),
            Form::Osc { .. } => return None,
        };
        // h(0): the basis at 0 is (1, 1) for the modal form, (1, 0) otherwise.
        let [c1, c2] = self.coef[0];
        let h0 = if matches!(self.modes.form, Form::Modal { .. }) {
            c1 + c2
        } else {
            c1
        };
        let (lo, hi, h_lo) = if stationary > 0.0 && stationary < t_env {
            let h_s = self.value(0, self.modes.basis(stationary));
            if h_s.abs() > level {
                (stationary, t_env, h_s)
            } else if h0.abs() > level {
                (0.0, stationary, h0)
            } else {
                return Some(0.0);
            }
        } else if h0.abs() > level {
            (0.0, t_env, h0)
        } else {
            return Some(0.0);
        };
        let target = level.copysign(h_lo);
        // From an extremum the critical form is h_lo (1 + x) e^(-x), x = a s;
        // otherwise the slowest mode alone.
        let guess = if lo > 0.0 && matches!(self.modes.form, Form::Double) {
            lo + critical_crossing(level / h_lo.abs()) / a
        } else {
            lo + (h_lo.abs() / level).ln() / rate
        };
        Some(self.crossing(target, lo, hi, h_lo < 0.0, guess))
    }

    /// The one time in `[lo, hi]` where `h = target`, for `h` monotone there
    /// (`lo_negative`: `h(lo) < target`), by Halley's method from `guess`.
    fn crossing(&self, target: f64, lo: f64, hi: f64, lo_negative: bool, guess: f64) -> f64 {
        halley_bracketed(
            |t| {
                let [h, d, d2, d3] = self.derivatives(t);
                [h - target, d, d2, d3]
            },
            lo,
            hi,
            lo_negative,
            guess,
            0.0,
        )
    }

    /// [`Homog::last_exceedance`] of a decaying oscillation in closed form,
    /// or `None` for the search to decide.
    ///
    /// `h'` is again a homogeneous solution, `e^(-a t) rho cos(w t - chi')`,
    /// so its zeros are `t1 + j pi/w` from the first one `t1 > 0`, and `|h|`
    /// at them is the geometric sequence `|h(t1)| e^(-a j pi/w)`. The last
    /// extremum above `level` is read off its logarithm, and `h` is monotone
    /// from it to the next one, where `|h|` is at most `level` and of the
    /// other sign: that half-period brackets the last exit, which Halley's
    /// method refines. When no extremum after `0` is above the level, the
    /// exit is on `[0, t1]` (if `|h(0)|` is above it), again monotone.
    /// The bracket's signs follow from the alternation, not from evaluations:
    /// only an extremum within rounding of the level, where the exit is that
    /// extremum's time to within rounding too, could be misread. `None` when
    /// `h` does not decay (`a = 0`) or when the sequence would be too long to
    /// index in a float. `exit`, when given, is the table of first estimates
    /// (see [`Homog::last_exceedance_from`]).
    fn last_exit_osc(&self, level: f64, w: f64, exit: Option<&ExitTable>) -> Option<f64> {
        let a = self.modes.a;
        if !(a > 0.0 && w > 0.0 && level > 0.0) {
            return None;
        }
        let [ga, de] = self.coef[1];
        // h' ∝ ga cos(w t) + (de/w) sin(w t) = rho cos(w t - chi).
        let chi = (de / w).atan2(ga);
        // The first zero after 0: the phase chi + pi/2, taken into (0, pi].
        let mut phase = chi + FRAC_PI_2;
        if phase > PI {
            phase -= PI;
        } else if phase <= 0.0 {
            phase += PI;
        }
        let t1 = phase / w;
        let h1 = self.value(0, self.modes.basis(t1));
        self.last_exit_osc_from(level, w, t1, h1, exit)
    }

    /// [`Homog::last_exceedance`] of an oscillation (`w > 0`) whose first
    /// extremum after 0, `h(t1) = h1`, is known in closed form; `exit`, when
    /// given, is the table of first estimates for this level.
    pub(super) fn last_exceedance_from(
        &self,
        level: f64,
        w: f64,
        (t1, h1): (f64, f64),
        exit: Option<&ExitTable>,
    ) -> f64 {
        let decays = self.modes.a > 0.0 && level > 0.0;
        decays
            .then(|| self.last_exit_osc_from(level, w, t1, h1, exit))
            .flatten()
            .unwrap_or_else(|| self.last_exceedance_search(level))
    }

    /// The rest of [`Homog::last_exit_osc`], from the first extremum.
    fn last_exit_osc_from(
        &self,
        level: f64,
        w: f64,
        t1: f64,
        h1: f64,
        exit: Option<&ExitTable>,
    ) -> Option<f64> {
        let a = self.modes.a;
        let half = PI / w;
        let q = (h1.abs() / level).ln() / (a * half);
        if q.is_nan() || q.abs() >= 1e15 {
            return None;
        }
        // The last extremum above the level is j = ceil(q) - 1 (j = -1: the
        // one before t1, at or before 0); the signs alternate from h1's.
        let j = q.ceil() - 1.0;
        let t_j = t1 + j * half;
        let (lo, hi, lo_negative) = if j >= 0.0 {
            (t_j, t_j + half, (h1 < 0.0) == (j as i64 % 2 == 0))
        } else {
            let h0 = self.coef[0][0];
            if h0.abs() <= level {
                return Some(0.0);
            }
            (0.0, t1, h0 < 0.0)
        };
        let target = if lo_negative { -level } else { level };
        // From the extremum t_j (possibly before 0), h = h_j e^(-a s)
        // (cos ws + (a/w) sin ws) with s = t - t_j: the step response's shape.
        let h_j = h1.abs() * (-a * j * half).exp();
        // The table's sigma is in units of 1/wn; ln(h_j / level) comes from
        // q, without a logarithm of the ratio.
        let tabled = exit.and_then(|e| {
            let wn = self.modes.w2.sqrt();
            Some(e.sigma(a / wn, (q - j) * (a * half))? / wn)
        });
        let guess = t_j + tabled.unwrap_or_else(|| OscShape::new(a, w).crossing(level / h_j));
        Some(self.crossing(target, lo, hi, lo_negative, guess))
    }

    /// `[h, h', h'', h''']` at `t`, from one evaluation of the basis.
    pub(super) fn derivatives(&self, t: f64) -> [f64; 4] {
        let b = self.modes.basis(t);
        [
            self.value(0, b),
            self.value(1, b),
            self.value(2, b),
            self.value(3, b),
        ]
    }

    /// The search behind [`Homog::last_exceedance`], for any form.
    pub(super) fn last_exceedance_search(&self, level: f64) -> f64 {
        let t_env = self.envelope_time(level);
        if !(t_env > 0.0 && t_env.is_finite()) {
            return 0.0;
        }
        let value = |t: f64| self.value(0, self.modes.basis(t));
        let mut stack = [Node::default(); STACK_LEN];
        stack[0] = Node {
            t0: 0.0,
            y0: value(0.0),
            t1: t_env,
            y1: value(t_env),
            depth: 0,
        };
        let mut len = 1;
        while len > 0 {
            len -= 1;
            let n = stack[len];
            // Points right of `t1` are settled, so exceeding here is the answer.
            if n.y1.abs() >= level {
                return n.t1;
            }
            let tm = 0.5 * (n.t0 + n.t1);
            if n.depth >= MAX_DEPTH || tm <= n.t0 || tm >= n.t1 {
                if n.y0.abs() > level {
                    return n.t1;
                }
                continue;
            }
            let r = 0.5 * (n.t1 - n.t0);
            let b = self.modes.basis(tm);
            let (hm, dm) = (self.value(0, b), self.value(1, b));
            let s = self.modes.basis_sup(n.t0, n.t1);
            let (m1, m2) = (self.sup(1, s), self.sup(2, s));
            // Guards termination, as in `Response::peak`; conservative answer.
            if !(hm.is_finite() && dm.is_finite() && m2.is_finite()) {
                return n.t1;
            }
            if hm.abs() + r * (dm.abs() + 0.5 * r * m2) <= level {
                continue;
            }
            if dm.abs() > r * m2 + SLACK * m1 {
                if n.y0.abs() > level {
                    let target = level.copysign(n.y0);
                    return brent(
                        |t| value(t) - target,
                        n.t0,
                        n.t1,
                        n.y0 - target,
                        n.y1 - target,
                    );
                }
                continue;
            }
            let left = Node {
                t1: tm,
                y1: hm,
                depth: n.depth + 1,
                ..n
            };
            let right = Node {
                t0: tm,
                y0: hm,
                depth: n.depth + 1,
                ..n
            };
            stack[len] = left;
            stack[len + 1] = right;
            len += 2;
        }
        0.0
    }
}

/// The shape `e^(-a s) (cos ws + (a/w) sin ws) = R e^(-a s) cos(ws - psi)`,
/// `R = hypot(1, a/w)`, `psi = atan(a/w)`, of a decaying oscillation from
/// one of its extrema (the step response's complement from `s = 0`), with
/// what the estimates of its crossings need computed once.
#[derive(Clone, Copy, Debug)]
pub(super) struct OscShape {
    a: f64,
    w: f64,
    r: f64,
    psi: f64,
}

impl OscShape {
    pub(super) fn new(a: f64, w: f64) -> Self {
        let ratio = a / w;
        Self {
            a,
            w,
            r: ratio.hypot(1.0),
            psi: ratio.atan(),
        }
    }

    /// A first estimate of the first `s > 0` where the shape is `level`
    /// (`|level| < 1`): the exact root without the decay over `[0, s]`,
    /// corrected once by the decay at it.
    ///
    /// When the decay is much faster than the oscillation (`a > 3 w`,
    /// `zeta > 0.95`) and the level positive, the crossing comes before the
    /// first zero and the shape is close to the critical `(1 + x) e^(-x)`,
    /// `x = a s`, whose root estimate [`critical_crossing`] is used instead.
    pub(super) fn crossing(&self, level: f64) -> f64 {
        let Self { a, w, r, psi } = *self;
        if a > 3.0 * w && level > 0.0 {
            return critical_crossing(level) / a;
        }
        let s0 = (psi + (level / r).clamp(-1.0, 1.0).acos()) / w;
        let c1 = (level * (a * s0).exp() / r).clamp(-1.0, 1.0);
        let s1 = (psi + c1.acos()) / w;
        // One Newton step on ln(R cos(ws - psi)) - a s = ln(level), from
        // what s1 already gives: there cos(ws - psi) = c1, so the residual
        // is a (s0 - s1) and the slope -(w tan(w s1 - psi) + a). On the
        // falling quarter (c1 > 0) the slope is negative and the log smooth.
        if c1 > 0.0 {
            s1 + a * (s0 - s1) / (w * ((1.0 - c1 * c1).sqrt() / c1) + a)
        } else {
            s1
        }
    }
}

/// Interval of the subdivision searches, with function data at both ends.
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct Node {
    pub(super) t0: f64,
    pub(super) y0: f64,
    pub(super) t1: f64,
    pub(super) y1: f64,
    pub(super) depth: u32,
}

/// An estimate of the root `x > 0` of `(1 + x) e^(-x) = level`,
/// `0 < level < 1`: `max(sqrt(2 (1 - level)), y + ln(1 + y))` with
/// `y = -ln(level)`, from its expansions at `x = 0` and at infinity, then
/// two Newton steps on `ln(1 + x) - x - ln(level)`, which cost a logarithm
/// each instead of an evaluation of the response.
pub(super) fn critical_crossing(level: f64) -> f64 {
    let y = -level.ln();
    let mut x = (2.0 * (1.0 - level)).sqrt().max(y + y.ln_1p());
    for _ in 0..2 {
        x += (x.ln_1p() - x + y) * (1.0 + x) / x;
    }
    x
}
