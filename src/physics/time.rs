//! Closed-form time response of the harmonically driven mass–spring–damper
//! oscillator, and transient and step metrics computed exactly from it.
//!
//! # Model
//!
//! ```text
//! m y'' + c y' + k y = f0 sin(wf t),    y(0) = y0,    y'(0) = v0
//! ```
//!
//! with `m > 0`, `k > 0`, `c >= 0`, `wf >= 0` and finite `f0`, `y0`, `v0`
//! (SI units). Write `wn = sqrt(k/m)`, `zeta = c / (2 sqrt(k m))` and
//! `a = zeta wn = c / (2 m)`. Every solution splits as `y = yp + h`, where `yp`
//! is the particular (steady-state) response and `h` solves the unforced
//! equation:
//!
//! ```text
//! yp(t) = P sin(wf t) + Q cos(wf t) = Y sin(wf t - phi)
//! h(t)  = e^(-a t) [ A C(t) + B S(t) ],    A = h(0),   B = h'(0) + a A
//! ```
//!
//! | class       | condition           | `C(t)`      | `S(t)`          |
//! |-------------|---------------------|-------------|-----------------|
//! | undamped    | `c == 0`            | `cos(wn t)` | `sin(wn t)/wn`  |
//! | critical    | `abs(zeta-1) <= tol`| `1`         | `t`             |
//! | underdamped | `zeta < 1`          | `cos(wd t)` | `sin(wd t)/wd`  |
//! | overdamped  | `zeta > 1`          | `cosh(g t)` | `sinh(g t)/g`   |
//!
//! with `wd = wn sqrt(1 - zeta²)` and `g = wn sqrt(zeta² - 1)`.
//!
//! # Numerical care
//!
//! * `wd` and `g` come from `c² - 4 k m`, evaluated with a compensated product
//!   so that the result is accurate even when `zeta` is within a few ulps of 1.
//! * `S(t)` is evaluated as `sin(wd t)/wd` (or via `expm1`) which tends smoothly
//!   to `t`, so both sides of the critical boundary agree with the critical
//!   formula instead of cancelling.
//! * Overdamped exponentials are combined (`e^(-a t) cosh(g t)` is written as
//!   `e^(-r1 t) (1 + e^(-2 g t)) / 2` with `r1 = wn² / (a + g)`), which neither
//!   overflows nor cancels; strongly overdamped systems switch to the modal form
//!   `d1 e^(-r1 t) + d2 e^(-r2 t)` whose coefficients are then well conditioned.
//! * The undamped driven response is evaluated in a product-to-sum form that is
//!   continuous through resonance `wf = wn` (see [`Response::eval`]).
//!
//! # Metrics
//!
//! All metrics are found by bracketed root finding (Brent's method) on the
//! closed forms. Brackets come from an interval subdivision that discards an
//! interval only when a Taylor bound *proves* it cannot matter, so no extremum
//! or threshold crossing is missed; see [`transient_metrics`] and
//! [`step_metrics`]. None of the metric routines allocate.

use std::f64::consts::{E, PI};

/// Default tolerance on `|zeta - 1|` within which the response is treated as
/// critically damped (`zeta = c / (2 sqrt(k m))`).
pub const DEFAULT_CRITICAL_TOL: f64 = 1e-9;

/// Default settling band, as a fraction of the reference amplitude (2 %).
pub const DEFAULT_SETTLING_THRESHOLD: f64 = 0.02;

/// Default rise-time limits `(lo, hi)`: the step response rises from
/// `lo · yf` to `hi · yf`, with `yf = f0 / k`.
pub const DEFAULT_RISE_LIMITS: (f64, f64) = (0.1, 0.9);

/// Subdivision depth cap. `2^-60` of any horizon is below one ulp of it, so
/// intervals that are still undecided at this depth are points in practice.
const MAX_DEPTH: u32 = 60;

/// Intervals examined by one peak search before the rest are settled by
/// their sampled points. The derivative bounds can be loose by many orders of
/// magnitude when the motion is tiny against the force scale (a near-static
/// drive, wf ≈ 1e-9 rad/s, say), and then no test decides and the
/// subdivision would grow exponentially; past this budget every pending
/// interval contributes its endpoints and midpoint instead.
const MAX_NODES: u32 = 1 << 20;

/// Depth-first traversal keeps at most one pending sibling per level.
const STACK_LEN: usize = MAX_DEPTH as usize + 4;

/// Relative margin under which two peak values count as equal, so that
/// rounding noise cannot move the reported peak to a later, equal extremum.
const TIE: f64 = 16.0 * f64::EPSILON;

/// Relative allowance for rounding in the values the exclusion tests compare.
const SLACK: f64 = 16.0 * f64::EPSILON;

/// Brent's method converges in a handful of steps on these smooth functions;
/// the cap only guards against pathological (e.g. NaN) input.
const BRENT_MAX_ITER: usize = 200;

pub use super::sdof::DampingClass;

/// The damping class of `m y'' + c y' + k y = 0`, exactly as the `system`
/// metrics classify it (the same ζ, the same tolerance), so that the closed
/// form chosen here always matches the row's `damping_class`.
fn classify(m: f64, k: f64, c: f64, tol: f64) -> DampingClass {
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
fn discriminant(m: f64, k: f64, c: f64) -> f64 {
    let km = k * m;
    let km_err = k.mul_add(m, -km);
    c.mul_add(c, -4.0 * km) - 4.0 * km_err
}

/// `t · sin(x t) / (x t)`, i.e. `sin(x t) / x`, continuous at `x = 0`.
fn t_sinc(x: f64, t: f64) -> f64 {
    // `sin` is accurate in relative terms all the way down to subnormals, so
    // the quotient only needs guarding at exactly zero.
    if x == 0.0 { t } else { (x * t).sin() / x }
}

/// Shape of the two homogeneous basis functions `b0`, `b1`.
#[derive(Clone, Copy, Debug)]
enum Form {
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
#[derive(Clone, Copy, Debug)]
struct Modes {
    a: f64,
    w2: f64,
    form: Form,
}

impl Modes {
    fn new(m: f64, k: f64, c: f64, class: DampingClass) -> Self {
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
    fn basis(&self, t: f64) -> [f64; 2] {
        match self.form {
            Form::Osc { w } => {
                let e = (-self.a * t).exp();
                [e * (w * t).cos(), e * t_sinc(w, t)]
            }
            Form::Double => {
                let e = (-self.a * t).exp();
                [e, t * e]
            }
            Form::Hyp { g, r1 } => {
                let e = (-r1 * t).exp();
                let x = 2.0 * g * t;
                let em = (-x).exp_m1();
                let s = if x > 0.0 { -em / (2.0 * g) } else { t };
                [e * (1.0 + 0.5 * em), e * s]
            }
            Form::Modal { r1, r2, .. } => [(-r1 * t).exp(), (-r2 * t).exp()],
        }
    }

    /// Upper bounds of `|b0|` and `|b1|` over `[t0, t1]`, `0 <= t0 <= t1`.
    fn basis_sup(&self, t0: f64, t1: f64) -> [f64; 2] {
        match self.form {
            // |sin(w t)/w| <= min(t, 1/w); `1/0 = inf` handles `w = 0`.
            Form::Osc { w } => {
                let e = (-self.a * t0).exp();
                [e, e * t1.min(1.0 / w)]
            }
            Form::Double => {
                let e = (-self.a * t0).exp();
                [e, e * t1]
            }
            // (1 + e^(-2gt))/2 <= 1 and (1 - e^(-2gt))/(2g) <= min(t, 1/(2g)).
            Form::Hyp { g, r1 } => {
                let e = (-r1 * t0).exp();
                [e, e * t1.min(0.5 / g)]
            }
            Form::Modal { r1, r2, .. } => [(-r1 * t0).exp(), (-r2 * t0).exp()],
        }
    }
}

/// A homogeneous solution, stored as basis coefficients of itself and of its
/// first three derivatives: `h^(n)(t) = coef[n][0] b0(t) + coef[n][1] b1(t)`.
#[derive(Clone, Copy, Debug)]
struct Homog {
    modes: Modes,
    coef: [[f64; 2]; 4],
    zero: bool,
}

impl Homog {
    /// Solution with `h(0) = p`, `h'(0) = s`.
    fn new(modes: Modes, p: f64, s: f64) -> Self {
        let a = modes.a;
        // Each derivative is again a homogeneous solution; its initial values
        // follow from the ODE: h^(n+2)(0) = -2a h^(n+1)(0) - w2 h^(n)(0).
        let mut d = [0.0; 5];
        d[0] = p;
        d[1] = s;
        for n in 2..5 {
            d[n] = -2.0 * a * d[n - 1] - modes.w2 * d[n - 2];
        }
        let mut coef = [[0.0; 2]; 4];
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

    fn value(&self, n: usize, b: [f64; 2]) -> f64 {
        self.coef[n][0].mul_add(b[0], self.coef[n][1] * b[1])
    }

    /// Bound on `|h^(n)|` over an interval whose basis bounds are `s`.
    fn sup(&self, n: usize, s: [f64; 2]) -> f64 {
        self.coef[n][0].abs() * s[0] + self.coef[n][1].abs() * s[1]
    }

    /// A time after which `|h(t)| <= level` is guaranteed (`level > 0`), from
    /// a decreasing envelope of `|h|`. Infinite when there is no decay.
    fn envelope_time(&self, level: f64) -> f64 {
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
    fn last_exceedance(&self, level: f64) -> f64 {
        let t_env = self.envelope_time(level);
        if !(t_env > 0.0 && t_env.is_finite()) {
            return 0.0;
        }
        let value = |t: f64| self.value(0, self.modes.basis(t));
        let mut stack = [Node::default(); STACK_LEN];
        stack[0] = Node {
            t0: 0.0,
            y0: value(0.0),
            v0: 0.0,
            t1: t_env,
            y1: value(t_env),
            v1: 0.0,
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

/// Interval of the subdivision searches, with function data at both ends.
#[derive(Clone, Copy, Debug, Default)]
struct Node {
    t0: f64,
    y0: f64,
    v0: f64,
    t1: f64,
    y1: f64,
    v1: f64,
    depth: u32,
}

/// Particular solution of the driven equation.
#[derive(Clone, Copy, Debug)]
enum Drive {
    /// No force (`f0 == 0` or `wf == 0`): `yp = 0`.
    Off,
    /// Bounded steady state `yp = p sin(wf t) + q cos(wf t)`.
    Steady { p: f64, q: f64 },
    /// Undamped resonance: secular `yp = kr t cos(wn t)`, `kr = -f0/(2 m wn)`.
    Resonant { kr: f64 },
}

/// Data of the cancellation-free undamped driven response from rest.
#[derive(Clone, Copy, Debug)]
struct UndampedDrive {
    /// `f0 / m`.
    fm: f64,
    /// `(wf + wn) / 2`.
    s: f64,
    /// `(wf - wn) / 2`.
    d: f64,
}

/// Closed-form response of `m y'' + c y' + k y = f0 sin(wf t)`, `y(0) = y0`,
/// `y'(0) = v0`, with all coefficients precomputed.
///
/// `y(t) = yp(t) + h(t)`, with `yp = Y sin(wf t - phi)`,
/// `Y = f0 / sqrt((k - m wf²)² + (c wf)²)` and
/// `phi = atan2(c wf, k - m wf²)`, and `h` the homogeneous solution matching
/// `y(0) = y0`, `y'(0) = v0`.
#[derive(Clone, Copy, Debug)]
pub struct Response {
    osc: Oscillator,
    class: DampingClass,
    wn: f64,
    zeta: f64,
    drive: Drive,
    amplitude: f64,
    phase: f64,
    h: Homog,
    undamped: Option<UndampedDrive>,
}

impl Response {
    /// Precomputes the response of `m y'' + c y' + k y = f0 sin(wf t)`,
    /// `y(0) = y0`, `y'(0) = v0`; `tol` is the critical-damping tolerance on
    /// `|zeta - 1|` (see [`DEFAULT_CRITICAL_TOL`]).
    ///
    /// The parameters must satisfy [`Oscillator::is_valid`]; this is not
    /// checked here (sweeps validate once, upstream), and results are
    /// unspecified (typically NaN) otherwise.
    #[must_use]
    pub fn new(osc: &Oscillator, tol: f64) -> Self {
        let Oscillator {
            m, k, c, f0, wf, ..
        } = *osc;
        let class = classify(m, k, c, tol);
        let wn = (k / m).sqrt();
        let modes = Modes::new(m, k, c, class);
        let forced = f0 != 0.0 && wf > 0.0;
        let mut undamped = None;
        let (drive, amplitude, phase) = if !forced {
            (Drive::Off, 0.0, 0.0)
        } else if class == DampingClass::Undamped {
            undamped = Some(UndampedDrive {
                fm: f0 / m,
                s: 0.5 * (wf + wn),
                d: 0.5 * (wf - wn),
            });
            if wf == wn {
                let kr = -f0 / (2.0 * m * wn);
                (Drive::Resonant { kr }, f64::INFINITY.copysign(f0), 0.5 * PI)
            } else {
                // `k - m wf²` as `m (wn - wf)(wn + wf)` is exact to rounding
                // of `wn` and vanishes exactly where resonance is detected.
                let den = m * (wn - wf) * (wn + wf);
                let phase = if den > 0.0 { 0.0 } else { PI };
                (
                    Drive::Steady {
                        p: f0 / den,
                        q: 0.0,
                    },
                    f0 / den.abs(),
                    phase,
                )
            }
        } else {
            let kmw = (-(m * wf)).mul_add(wf, k);
            let cw = c * wf;
            // `hypot` and normalised ratios keep extreme parameters finite.
            let mag = kmw.hypot(cw);
            let amp = f0 / mag;
            let drive = Drive::Steady {
                p: amp * (kmw / mag),
                q: -amp * (cw / mag),
            };
            (drive, amp, cw.atan2(kmw))
        };
        let (yp0, vp0) = match drive {
            Drive::Off => (0.0, 0.0),
            Drive::Steady { p, q } => (q, wf * p),
            Drive::Resonant { kr } => (0.0, kr),
        };
        Self {
            osc: *osc,
            class,
            wn,
            zeta: damping_ratio(m, k, c),
            drive,
            amplitude,
            phase,
            h: Homog::new(modes, osc.y0 - yp0, osc.v0 - vp0),
            undamped,
        }
    }

    /// The oscillator parameters this response was built from.
    #[must_use]
    pub fn oscillator(&self) -> &Oscillator {
        &self.osc
    }

    /// Damping class of `m y'' + c y' + k y = 0` at the tolerance given to
    /// [`Response::new`].
    #[must_use]
    pub fn class(&self) -> DampingClass {
        self.class
    }

    /// Undamped natural angular frequency `wn = sqrt(k / m)`.
    #[must_use]
    pub fn natural_frequency(&self) -> f64 {
        self.wn
    }

    /// Damping ratio `zeta = c / (2 sqrt(k m))`.
    #[must_use]
    pub fn damping_ratio(&self) -> f64 {
        self.zeta
    }

    /// Signed steady-state amplitude
    /// `Y = f0 / sqrt((k - m wf²)² + (c wf)²)`; 0 without force
    /// (`f0 == 0` or `wf == 0`) and `±inf` at undamped resonance.
    #[must_use]
    pub fn steady_state_amplitude(&self) -> f64 {
        self.amplitude
    }

    /// Steady-state phase lag `phi = atan2(c wf, k - m wf²)` in `[0, pi]`, so
    /// that `yp = Y sin(wf t - phi)`; 0 without force and `pi/2` at undamped
    /// resonance, where `yp = -(f0 / (2 m wn)) t cos(wn t)`.
    #[must_use]
    pub fn steady_state_phase(&self) -> f64 {
        self.phase
    }

    /// Displacement and velocity `(y(t), y'(t))` from the closed form.
    ///
    /// Damped classes evaluate `yp(t) + h(t)`. Undamped driven systems use
    /// ```text
    /// y = y0 cos(wn t) + (v0/wn) sin(wn t)
    ///   + (f0/m) (sin(wf t) - (wf/wn) sin(wn t)) / (wn² - wf²)
    /// ```
    /// with the driven term rewritten by product-to-sum identities,
    /// `s = (wf + wn)/2`, `d = (wf - wn)/2`:
    /// ```text
    /// (f0/m) [ sin(wn t)/wn - t cos(s t) sinc(d t) ] / (2 s)
    /// y' = ... + (f0/m) wf t sin(s t) sinc(d t) / (2 s)
    /// ```
    /// which has no `1/(wn - wf)` cancellation and equals the secular resonant
    /// solution `(f0/m) [sin(wn t)/wn - t cos(wn t)] / (2 wn)` at `wf = wn`.
    #[must_use]
    pub fn eval(&self, t: f64) -> (f64, f64) {
        if let Some(u) = self.undamped {
            let Oscillator { y0, v0, wf, .. } = self.osc;
            let wn = self.wn;
            let (sn, cn) = (wn * t).sin_cos();
            let (ss, cs) = (u.s * t).sin_cos();
            let ts = t_sinc(u.d, t);
            let y = y0.mul_add(cn, v0 * sn / wn) + u.fm * (sn / wn - cs * ts) / (2.0 * u.s);
            let v = v0.mul_add(cn, -y0 * wn * sn) + u.fm * wf * ss * ts / (2.0 * u.s);
            return (y, v);
        }
        let (yp, vp) = self.particular(t);
        let b = self.h.modes.basis(t);
        (yp + self.h.value(0, b), vp + self.h.value(1, b))
    }

    /// Particular (steady-state) part `(yp(t), yp'(t))`,
    /// `yp = Y sin(wf t - phi)` (see [`Response::steady_state_amplitude`]).
    ///
    /// Zero without force (`f0 == 0` or `wf == 0`, since `f0 sin(0 t) = 0`).
    /// At undamped resonance (`c == 0`, `wf == wn`) there is no bounded steady
    /// state and the secular solution `yp = -(f0 / (2 m wn)) t cos(wn t)` is
    /// used instead.
    #[must_use]
    pub fn particular(&self, t: f64) -> (f64, f64) {
        match self.drive {
            Drive::Off => (0.0, 0.0),
            Drive::Steady { p, q } => {
                let wf = self.osc.wf;
                let (s, c) = (wf * t).sin_cos();
                (p.mul_add(s, q * c), wf * p.mul_add(c, -q * s))
            }
            Drive::Resonant { kr } => {
                let wn = self.wn;
                let (s, c) = (wn * t).sin_cos();
                (kr * t * c, kr * (wn * t).mul_add(-s, c))
            }
        }
    }

    /// Homogeneous (transient) part `(h(t), h'(t)) = (y - yp, y' - yp')`,
    /// `h = e^(-a t) [A C(t) + B S(t)]`, evaluated directly from its own
    /// closed form rather than by subtraction.
    #[must_use]
    pub fn homogeneous(&self, t: f64) -> (f64, f64) {
        let b = self.h.modes.basis(t);
        (self.h.value(0, b), self.h.value(1, b))
    }

    /// `(y, y', y'')` at `t`, plus an allowance for rounding in `y''`.
    fn eval3(&self, t: f64) -> (f64, f64, f64, f64) {
        if let Some(u) = self.undamped {
            // The ODE itself gives y'' = (f0/m) sin(wf t) - wn² y.
            let (y, v) = self.eval(t);
            let wn2 = self.wn * self.wn;
            let acc = u.fm.mul_add((self.osc.wf * t).sin(), -wn2 * y);
            return (y, v, acc, SLACK * (u.fm.abs() + wn2 * y.abs()));
        }
        let (yp, vp) = self.particular(t);
        let wf2 = self.osc.wf * self.osc.wf;
        let b = self.h.modes.basis(t);
        let y = yp + self.h.value(0, b);
        let v = vp + self.h.value(1, b);
        (y, v, self.h.value(2, b) - wf2 * yp, 0.0)
    }

    /// Bounds on `|y'|`, `|y''|`, `|y'''|` over `[t0, t1]`.
    fn derivative_bounds(&self, t0: f64, t1: f64) -> [f64; 3] {
        let wf = self.osc.wf;
        if let Some(u) = self.undamped {
            // Bounds straight from the cancellation-free form (|sinc| <= 1 and
            // |t sinc(d t)| <= 1/|d|), then y'' and y''' from the ODE; bounding
            // yp and h separately would blow up near resonance.
            let Oscillator { y0, v0, .. } = self.osc;
            let wn = self.wn;
            let r0 = y0.hypot(v0 / wn);
            let tt = t1.min(1.0 / u.d.abs());
            let fm = u.fm.abs();
            let ymax = r0 + fm * (1.0 / wn + tt) / (2.0 * u.s);
            let vmax = wn.mul_add(r0, fm * wf * tt / (2.0 * u.s));
            let wn2 = wn * wn;
            return [vmax, wn2.mul_add(ymax, fm), wn2.mul_add(vmax, fm * wf)];
        }
        let s = self.h.modes.basis_sup(t0, t1);
        let amp = self.amplitude.abs();
        [
            self.h.sup(1, s) + wf * amp,
            self.h.sup(2, s) + wf * wf * amp,
            self.h.sup(3, s) + wf * wf * wf * amp,
        ]
    }

    /// `max |y(t)|` over `t in [0, horizon]` and the earliest time attaining
    /// it; see [`transient_metrics`].
    #[must_use]
    pub fn peak(&self, horizon: f64) -> (f64, f64) {
        let horizon = if horizon > 0.0 { horizon } else { 0.0 };
        let (y_start, v_start) = self.eval(0.0);
        let mut best = (y_start.abs(), 0.0);
        if horizon == 0.0 {
            return best;
        }
        if self.class == DampingClass::Undamped && self.undamped.is_none() {
            // Free undamped motion is `R cos(wn t - phi)`: every extremum has
            // `|y| = R`, the first at `t* = (phi mod pi) / wn`, and `|y|` is
            // monotone before it, so no search is needed.
            let Oscillator { y0, v0, .. } = self.osc;
            let first = (v0 / self.wn).atan2(y0).rem_euclid(PI) / self.wn;
            let t = first.min(horizon);
            let y = self.eval(t).0.abs();
            if y > best.0 * (1.0 + TIE) {
                best = (y, t);
            }
            return best;
        }
        // Candidates are offered in increasing time order, so accepting only
        // clearly larger values keeps the earliest of (numerically) tied peaks.
        let offer = |best: &mut (f64, f64), t: f64, y: f64| {
            if y.abs() > best.0 * (1.0 + TIE) {
                *best = (y.abs(), t);
            }
        };
        let (y_end, v_end) = self.eval(horizon);
        let mut stack = [Node::default(); STACK_LEN];
        stack[0] = Node {
            t0: 0.0,
            y0: y_start,
            v0: v_start,
            t1: horizon,
            y1: y_end,
            v1: v_end,
            depth: 0,
        };
        // Intervals that stay below |y(horizon)| (outside the tie band) cannot
        // change the result, which offers the horizon last.
        let floor = y_end.abs() * (1.0 - TIE);
        let (mut len, mut nodes) = (1, 0u32);
        while len > 0 {
            len -= 1;
            let n = stack[len];
            let tm = 0.5 * (n.t0 + n.t1);
            nodes += 1;
            if nodes > MAX_NODES {
                offer(&mut best, n.t0, n.y0);
                offer(&mut best, tm, self.eval(tm).0);
                offer(&mut best, n.t1, n.y1);
                continue;
            }
            if n.depth >= MAX_DEPTH || tm <= n.t0 || tm >= n.t1 {
                offer(&mut best, n.t0, n.y0);
                offer(&mut best, n.t1, n.y1);
                continue;
            }
            let r = 0.5 * (n.t1 - n.t0);
            let (ym, vm, am, am_err) = self.eval3(tm);
            let [m1, m2, m3] = self.derivative_bounds(n.t0, n.t1);
            // Non-finite data would fail every test below and make the
            // subdivision exponential; settle for the point value instead.
            if !(ym.is_finite() && vm.is_finite() && m2.is_finite() && m3.is_finite()) {
                offer(&mut best, tm, ym);
                continue;
            }
            // |v(t) - v(tm)| <= r m2 on the interval: no stationary point, so
            // |y| is monotone and its maximum is at a shared endpoint, which is
            // either 0, the horizon, or covered by a neighbouring interval.
            if vm.abs() > r * m2 + SLACK * m1 {
                continue;
            }
            // Taylor bound on |y|: nothing here can beat the current peak, or
            // reach the value at the horizon.
            let bound = ym.abs() + r * (vm.abs() + 0.5 * r * m2);
            if bound <= best.0 * (1.0 + TIE) || bound < floor {
                continue;
            }
            // |a(t) - a(tm)| <= r m3: v is strictly monotone, so it has at most
            // one zero, bracketed by a sign change or sitting at an endpoint.
            if am.abs() > r * m3 + SLACK * m2 + am_err {
                if n.v0 == 0.0 {
                    offer(&mut best, n.t0, n.y0);
                } else if n.v1 == 0.0 {
                    offer(&mut best, n.t1, n.y1);
                } else if (n.v0 < 0.0) != (n.v1 < 0.0) {
                    let t = brent(|t| self.eval(t).1, n.t0, n.t1, n.v0, n.v1);
                    offer(&mut best, t, self.eval(t).0);
                }
                continue;
            }
            // Undecided: halve, pushing the right half first so the left half
            // (earlier times) is resolved first.
            stack[len] = Node {
                t0: tm,
                y0: ym,
                v0: vm,
                depth: n.depth + 1,
                ..n
            };
            stack[len + 1] = Node {
                t1: tm,
                y1: ym,
                v1: vm,
                depth: n.depth + 1,
                ..n
            };
            len += 2;
        }
        offer(&mut best, horizon, y_end);
        best
    }

    /// Smallest `T >= 0` with `|y(t) - yp(t)| <= threshold · S` for all
    /// `t >= T` (not limited to any horizon), where `S = |Y|` when the force
    /// is on (`f0 != 0`, `wf > 0`) and `S = sqrt(y0² + (v0/wn)²)` otherwise.
    ///
    /// * `Some(0.0)` when the homogeneous part is identically zero (the system
    ///   starts on its particular solution, including `y ≡ 0`): the condition
    ///   holds from `t = 0` whatever the band.
    /// * `None` when `threshold` is negative or NaN, or when the transient never
    ///   enters the band: undamped systems (`c == 0`), whose transient does
    ///   not decay, and `threshold · S == 0` with a nonzero transient.
    #[must_use]
    pub fn settling_time(&self, threshold: f64) -> Option<f64> {
        if threshold.is_nan() || threshold < 0.0 {
            return None;
        }
        if self.h.zero {
            return Some(0.0);
        }
        if self.class == DampingClass::Undamped {
            return None;
        }
        let scale = match self.drive {
            Drive::Off => self.osc.y0.hypot(self.osc.v0 / self.wn),
            _ => self.amplitude.abs(),
        };
        let level = threshold * scale;
        if !(level > 0.0 && level.is_finite()) {
            return None;
        }
        Some(self.h.last_exceedance(level))
    }
}

/// Transient metrics of the total response `y(t)` (see [`transient_metrics`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Transient {
    /// `max |y(t)|` over `t in [0, horizon]`.
    pub peak_displacement: f64,
    /// Earliest `t in [0, horizon]` with `|y(t)| = peak_displacement`.
    pub peak_time: f64,
    /// Smallest `T >= 0` with `|y - yp| <= threshold · S` for all `t >= T`
    /// (see [`Response::settling_time`]).
    pub settling_time: Option<f64>,
}

/// Peak displacement `max |y(t)|` on `[0, horizon]`, its earliest time, and
/// the settling time of `|y(t) - yp(t)| <= settling_threshold · S`.
///
/// The peak is the largest of `|y|` at `0`, at `horizon` and at interior zeros
/// of `y'`. Zeros are isolated by halving `[0, horizon]`; on an interval with
/// midpoint `tm` and half-width `r`, with `M2 >= |y''|` and `M3 >= |y'''|`
/// bounded from the amplitudes and exponential envelopes of each closed-form
/// term:
///
/// * `|y'(tm)| > r M2` proves `y'` has no zero there, so it is discarded;
/// * `|y(tm)| + r |y'(tm)| + r² M2 / 2 <= best` proves it cannot hold a larger
///   peak, so it is discarded;
/// * `|y''(tm)| > r M3` proves `y'` strictly monotone there, so a sign change
///   brackets its single zero, which Brent's method refines to machine
///   precision.
///
/// Otherwise the interval is halved (depth capped at 60, below one ulp of the
/// horizon). The bounds shrink with the interval, so each simple extremum is
/// isolated after a few halvings and the work is proportional to the number of
/// extrema that could compete for the peak. A non-positive or NaN `horizon`
/// gives the value at `t = 0`; `horizon` must not be infinite.
#[must_use]
pub fn transient_metrics(resp: &Response, horizon: f64, settling_threshold: f64) -> Transient {
    let (peak_displacement, peak_time) = resp.peak(horizon);
    Transient {
        peak_displacement,
        peak_time,
        settling_time: resp.settling_time(settling_threshold),
    }
}

/// Step-response metrics (python-control `step_info` definitions, in
/// continuous time and exact); see [`step_metrics`].
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Step {
    /// Time from first reaching `lo · yf` to first reaching `hi · yf`.
    pub rise_time: Option<f64>,
    /// `sup |y(t)|` over `t >= 0`.
    pub peak: Option<f64>,
    /// Time of the peak; `None` when the supremum is only approached
    /// (critically damped and overdamped responses are monotone).
    pub peak_time: Option<f64>,
    /// `100 (peak - |yf|) / |yf|` percent; 0 for monotone responses.
    pub overshoot: Option<f64>,
    /// Smallest `T` with `|y(t) - yf| <= threshold |yf|` for all `t >= T`.
    pub settling_time: Option<f64>,
}

/// Metrics of the step response `m y'' + c y' + k y = f0`, `y(0) = y'(0) = 0`,
/// whose final value is `yf = f0 / k` and which reads
/// `y(t) = yf [1 - u(t)]`, `u = e^(-a t) [C(t) + a S(t)]`.
///
/// * Underdamped: `peak = |yf| (1 + e^(-zeta pi / sqrt(1 - zeta²)))` at
///   `t = pi / wd`, the first and largest maximum.
/// * Undamped: `peak = 2 |yf|` at `pi / wn`, overshoot 100 %, never settles.
/// * Critical and overdamped: monotone, `peak = |yf|` (a supremum),
///   `peak_time = None`, overshoot 0.
///
/// `rise_time` is `t(hi) - t(lo)` where `t(l)` is the first time with
/// `y = l · yf`, found by Brent's method on a bracket where the response is
/// monotone; it is `None` unless `0 <= lo <= hi` and both levels are reached.
/// `settling_time` is the last exit of `|u|` from the band `settling_threshold`
/// (see [`Response::settling_time`] for the search), `None` when undamped or
/// when the threshold is not positive. Everything is `None` when `f0 == 0` or
/// `f0` is not finite.
#[must_use]
pub fn step_metrics(
    m: f64,
    k: f64,
    c: f64,
    f0: f64,
    tol: f64,
    rise_limits: (f64, f64),
    settling_threshold: f64,
) -> Step {
    if f0 == 0.0 || !f0.is_finite() {
        return Step::default();
    }
    let class = classify(m, k, c, tol);
    let modes = Modes::new(m, k, c, class);
    let u = Homog::new(modes, 1.0, 0.0);
    let yf = (f0 / k).abs();
    // First peak of the oscillatory classes: u(pi/w) = -e^(-a pi / w).
    let first_peak = match modes.form {
        Form::Osc { w } if w > 0.0 => Some((PI / w, (-modes.a * PI / w).exp())),
        _ => None,
    };
    let level_time = |l: f64| -> Option<f64> {
        if !l.is_finite() {
            return None;
        }
        if l <= 0.0 {
            return Some(0.0);
        }
        // y / yf - l, zero where the normalised response reaches level l.
        let f = |t: f64| (1.0 - l) - u.value(0, modes.basis(t));
        if let Some((tp, over)) = first_peak {
            // Strictly increasing on [0, pi/w]: y' = yf (wn²/w) e^(-at) sin(w t).
            if l > 1.0 + over {
                return None;
            }
            let fp = f(tp);
            return Some(if fp <= 0.0 {
                tp
            } else {
                brent(f, 0.0, tp, -l, fp)
            });
        }
        if l >= 1.0 {
            return None;
        }
        // Monotone approach to 1: once the envelope of u is below 1 - l the
        // level has been passed, which closes the bracket.
        let mut hi = u.envelope_time(1.0 - l);
        let mut fh = f(hi);
        while fh < 0.0 && hi.is_finite() {
            hi *= 2.0;
            fh = f(hi);
        }
        Some(brent(f, 0.0, hi, -l, fh))
    };
    let (lo, hi) = rise_limits;
    let rise_time = if (0.0..=hi).contains(&lo) {
        match (level_time(lo), level_time(hi)) {
            (Some(a), Some(b)) => Some(b - a),
            _ => None,
        }
    } else {
        None
    };
    let (peak, peak_time, overshoot) = match first_peak {
        Some((tp, over)) => (yf * (1.0 + over), Some(tp), 100.0 * over),
        None => (yf, None, 0.0),
    };
    let settling_time = if class == DampingClass::Undamped
        || settling_threshold.is_nan()
        || settling_threshold <= 0.0
    {
        None
    } else {
        Some(u.last_exceedance(settling_threshold))
    };
    Step {
        rise_time,
        peak: Some(peak),
        peak_time,
        overshoot: Some(overshoot),
        settling_time,
    }
}

/// Brent's bracketing root finder on `[a, b]` with `f(a) = fa`, `f(b) = fb` of
/// opposite signs (or one of them zero); converges to within a few ulps.
fn brent<F: Fn(f64) -> f64>(f: F, a: f64, b: f64, fa: f64, fb: f64) -> f64 {
    if fa == 0.0 {
        return a;
    }
    if fb == 0.0 {
        return b;
    }
    let (mut a, mut b, mut fa, mut fb) = (a, b, fa, fb);
    let (mut c, mut fc) = (a, fa);
    let mut d = b - a;
    let mut e = d;
    for _ in 0..BRENT_MAX_ITER {
        if (fb > 0.0) == (fc > 0.0) {
            c = a;
            fc = fa;
            d = b - a;
            e = d;
        }
        if fc.abs() < fb.abs() {
            a = b;
            b = c;
            c = a;
            fa = fb;
            fb = fc;
            fc = fa;
        }
        let tol = 2.0 * f64::EPSILON * b.abs() + f64::MIN_POSITIVE;
        let xm = 0.5 * (c - b);
        if xm.abs() <= tol || fb == 0.0 {
            return b;
        }
        if e.abs() >= tol && fa.abs() > fb.abs() {
            // Inverse quadratic interpolation, or secant when only two points
            // are distinct; accepted only while it shrinks the bracket fast.
            let s = fb / fa;
            let (mut p, mut q) = if a == c {
                (2.0 * xm * s, 1.0 - s)
            } else {
                let qa = fa / fc;
                let r = fb / fc;
                (
                    s * (2.0 * xm * qa * (qa - r) - (b - a) * (r - 1.0)),
                    (qa - 1.0) * (r - 1.0) * (s - 1.0),
                )
            };
            if p > 0.0 {
                q = -q;
            } else {
                p = -p;
            }
            if 2.0 * p < (3.0 * xm * q - (tol * q).abs()).min((e * q).abs()) {
                e = d;
                d = p / q;
            } else {
                d = xm;
                e = d;
            }
        } else {
            d = xm;
            e = d;
        }
        a = b;
        fa = fb;
        b += if d.abs() > tol { d } else { tol.copysign(xm) };
        fb = f(b);
    }
    b
}

#[cfg(test)]
mod tests {
    use super::*;

    const TOL: f64 = DEFAULT_CRITICAL_TOL;

    fn osc(m: f64, k: f64, c: f64, f0: f64, wf: f64, y0: f64, v0: f64) -> Oscillator {
        Oscillator {
            m,
            k,
            c,
            f0,
            wf,
            y0,
            v0,
        }
    }

    fn assert_close(got: f64, want: f64, tol: f64, what: &str) {
        assert!(
            (got - want).abs() <= tol,
            "{what}: got {got:e}, want {want:e}, diff {:e} > {tol:e}",
            (got - want).abs()
        );
    }

    /// SplitMix64: small, seedable, good enough for drawing test systems.
    struct Rng(u64);

    impl Rng {
        fn next_u64(&mut self) -> u64 {
            self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
            let mut z = self.0;
            z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
            z ^ (z >> 31)
        }

        fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
            let u = (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
            lo + (hi - lo) * u
        }
    }

    /// Adaptive Dormand–Prince 5(4) integration of the oscillator ODE,
    /// returning `(y, v)` at each requested (increasing) time.
    fn ode(o: &Oscillator, times: &[f64], rtol: f64) -> Vec<(f64, f64)> {
        let rhs = |t: f64, y: [f64; 2]| {
            [
                y[1],
                (o.f0 * (o.wf * t).sin() - o.c * y[1] - o.k * y[0]) / o.m,
            ]
        };
        const A: [[f64; 6]; 7] = [
            [0.0; 6],
            [1.0 / 5.0, 0.0, 0.0, 0.0, 0.0, 0.0],
            [3.0 / 40.0, 9.0 / 40.0, 0.0, 0.0, 0.0, 0.0],
            [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0, 0.0, 0.0, 0.0],
            [
                19372.0 / 6561.0,
                -25360.0 / 2187.0,
                64448.0 / 6561.0,
                -212.0 / 729.0,
                0.0,
                0.0,
            ],
            [
                9017.0 / 3168.0,
                -355.0 / 33.0,
                46732.0 / 5247.0,
                49.0 / 176.0,
                -5103.0 / 18656.0,
                0.0,
            ],
            [
                35.0 / 384.0,
                0.0,
                500.0 / 1113.0,
                125.0 / 192.0,
                -2187.0 / 6784.0,
                11.0 / 84.0,
            ],
        ];
        const C: [f64; 7] = [0.0, 0.2, 0.3, 0.8, 8.0 / 9.0, 1.0, 1.0];
        const ERR: [f64; 7] = [
            71.0 / 57600.0,
            0.0,
            -71.0 / 16695.0,
            71.0 / 1920.0,
            -17253.0 / 339200.0,
            22.0 / 525.0,
            -1.0 / 40.0,
        ];
        let scale = o.y0.abs() + o.v0.abs() + o.f0.abs() / o.k + 1e-3;
        let atol = rtol * scale;
        let mut t = 0.0;
        let mut y = [o.y0, o.v0];
        let mut h = 1e-3 / (o.k / o.m).sqrt().max(o.c / o.m).max(o.wf).max(1.0);
        let mut out = Vec::with_capacity(times.len());
        for &target in times {
            while t < target {
                let step = h.min(target - t);
                let mut k = [[0.0; 2]; 7];
                k[0] = rhs(t, y);
                for s in 1..7 {
                    let mut ys = y;
                    for (j, kj) in k.iter().enumerate().take(s) {
                        ys[0] += step * A[s][j] * kj[0];
                        ys[1] += step * A[s][j] * kj[1];
                    }
                    k[s] = rhs(t + C[s] * step, ys);
                    if s == 6 {
                        // Row 6 of A is the 5th-order solution (FSAL).
                        let mut err: f64 = 0.0;
                        for i in 0..2 {
                            let e: f64 = (0..7).map(|j| ERR[j] * k[j][i]).sum::<f64>() * step;
                            let sc = atol + rtol * ys[i].abs().max(y[i].abs());
                            err = err.max((e / sc).abs());
                        }
                        if err <= 1.0 {
                            t += step;
                            y = ys;
                        }
                        let fac = if err > 0.0 { 0.9 * err.powf(-0.2) } else { 5.0 };
                        h = step * fac.clamp(0.2, 5.0);
                    }
                }
            }
            out.push((y[0], y[1]));
        }
        out
    }

    fn grid(t_end: f64, n: usize) -> Vec<f64> {
        (0..=n).map(|i| t_end * i as f64 / n as f64).collect()
    }

    #[test]
    fn classification() {
        assert_eq!(classify(1.0, 1.0, 0.0, TOL), DampingClass::Undamped);
        assert_eq!(classify(1.0, 1.0, 1.0, TOL), DampingClass::Underdamped);
        assert_eq!(classify(1.0, 1.0, 2.0, TOL), DampingClass::CriticallyDamped);
        assert_eq!(classify(1.0, 1.0, 3.0, TOL), DampingClass::Overdamped);
        let c = |z: f64| 2.0 * z;
        assert_eq!(
            classify(1.0, 1.0, c(1.0 + 1e-12), TOL),
            DampingClass::CriticallyDamped
        );
        assert_eq!(
            classify(1.0, 1.0, c(1.0 - 1e-7), TOL),
            DampingClass::Underdamped
        );
        assert_eq!(
            classify(1.0, 1.0, c(1.0 + 1e-7), TOL),
            DampingClass::Overdamped
        );
        assert_eq!(
            classify(1.0, 1.0, c(1.0 + 1e-12), 0.0),
            DampingClass::Overdamped
        );
    }

    #[test]
    fn worked_case_a_overdamped() {
        let r = osc(1.0, 1.0, 3.0, 0.0, 0.0, 0.2, 0.0).response(TOL);
        assert_eq!(r.class(), DampingClass::Overdamped);
        let s5 = 5f64.sqrt();
        let (p1, p2) = (-1.5 + s5 / 2.0, -1.5 - s5 / 2.0);
        for t in grid(20.0, 200) {
            let y = ((3.0 + s5) * (p1 * t).exp() + (-3.0 + s5) * (p2 * t).exp()) / (10.0 * s5);
            let v = -((p1 * t).exp() - (p2 * t).exp()) / (5.0 * s5);
            let (yc, vc) = r.eval(t);
            assert_close(yc, y, 1e-15, "case A y");
            assert_close(vc, v, 1e-15, "case A v");
        }
    }

    #[test]
    fn worked_case_b_critical() {
        let r = osc(1.0, 1.0, 2.0, 0.0, 0.0, 0.2, 0.0).response(TOL);
        assert_eq!(r.class(), DampingClass::CriticallyDamped);
        for t in grid(30.0, 300) {
            let (yc, vc) = r.eval(t);
            assert_close(yc, 0.2 * (1.0 + t) * (-t).exp(), 1e-15, "case B y");
            assert_close(vc, -0.2 * t * (-t).exp(), 1e-15, "case B v");
        }
    }

    #[test]
    fn worked_case_c_underdamped() {
        let r = osc(1.0, 1.0, 1.0, 0.0, 0.0, 0.2, 0.0).response(TOL);
        assert_eq!(r.class(), DampingClass::Underdamped);
        let s3 = 3f64.sqrt();
        for t in grid(30.0, 300) {
            let e = (-t / 2.0).exp();
            let (s, c) = (s3 / 2.0 * t).sin_cos();
            let (yc, vc) = r.eval(t);
            assert_close(yc, 0.2 * e * (c + s / s3), 1e-15, "case C y");
            assert_close(vc, -(0.4 / s3) * e * s, 1e-15, "case C v");
        }
    }

    #[test]
    fn free_undamped_is_cosine() {
        for k in [1.0, 4.0, 9.0] {
            let r = osc(1.0, k, 0.0, 0.0, 0.0, 0.2, 0.0).response(TOL);
            assert_eq!(r.class(), DampingClass::Undamped);
            let w = k.sqrt();
            for t in grid(50.0, 500) {
                let (y, v) = r.eval(t);
                assert_close(y, 0.2 * (w * t).cos(), 1e-14, "undamped y");
                assert_close(v, -0.2 * w * (w * t).sin(), 1e-13, "undamped v");
            }
        }
    }

    #[test]
    fn undamped_forced_from_rest() {
        for wf in [0.3, 0.6, 0.9] {
            let r = osc(1.0, 1.0, 0.0, 0.1, wf, 0.0, 0.0).response(TOL);
            let g = 0.1 / (1.0 - wf * wf);
            for t in grid(40.0, 400) {
                let (y, v) = r.eval(t);
                assert_close(y, g * ((wf * t).sin() - wf * t.sin()), 1e-14, "y");
                assert_close(v, g * wf * ((wf * t).cos() - t.cos()), 1e-14, "v");
                let (yp, vp) = r.particular(t);
                assert_close(yp, g * (wf * t).sin(), 1e-15, "yp");
                assert_close(vp, g * wf * (wf * t).cos(), 1e-15, "vp");
                let (h, dh) = r.homogeneous(t);
                assert_close(h, -g * wf * t.sin(), 1e-15, "h");
                assert_close(dh, -g * wf * t.cos(), 1e-15, "h'");
            }
            assert_close(r.steady_state_amplitude(), g, 1e-16, "amplitude");
            assert_eq!(r.steady_state_phase(), 0.0);
        }
        // Above resonance the steady state is in antiphase.
        let r = osc(1.0, 1.0, 0.0, 0.1, 2.0, 0.0, 0.0).response(TOL);
        assert_close(r.steady_state_amplitude(), 0.1 / 3.0, 1e-16, "amplitude");
        assert_eq!(r.steady_state_phase(), PI);
    }

    #[test]
    fn damped_forced_from_rest_splits_into_parts() {
        let s3 = 3f64.sqrt();
        for wf in [0.3, 0.6, 0.9, 1.0, 1.7] {
            let r = osc(1.0, 1.0, 1.0, 0.1, wf, 0.0, 0.0).response(TOL);
            let dd = (1.0 - wf * wf).powi(2) + wf * wf;
            let amp = 0.1 / dd.sqrt();
            assert_close(r.steady_state_amplitude(), amp, 1e-16, "amplitude");
            assert_close(
                r.steady_state_phase(),
                wf.atan2(1.0 - wf * wf),
                1e-15,
                "phase",
            );
            for t in grid(30.0, 300) {
                let (s, c) = (wf * t).sin_cos();
                let yp = 0.1 / dd * ((1.0 - wf * wf) * s - wf * c);
                let vp = 0.1 * wf / dd * ((1.0 - wf * wf) * c + wf * s);
                let (sd, cd) = (s3 / 2.0 * t).sin_cos();
                let yh = 0.1 * wf * (-t / 2.0).exp() / dd * (cd - (1.0 - 2.0 * wf * wf) / s3 * sd);
                let (ypc, vpc) = r.particular(t);
                let (yhc, _) = r.homogeneous(t);
                assert_close(ypc, yp, 1e-15, "yp");
                assert_close(vpc, vp, 1e-15, "vp");
                assert_close(yhc, yh, 1e-15, "yh");
                assert_close(r.eval(t).0, yp + yh, 2e-15, "y");
                // Steady state as amplitude and phase.
                let alt = amp * (wf * t - r.steady_state_phase()).sin();
                assert_close(ypc, alt, 1e-14, "yp polar");
            }
        }
    }

    #[test]
    fn unforced_has_zero_particular() {
        for (f0, wf) in [(0.0, 1.3), (0.7, 0.0)] {
            let r = osc(2.0, 3.0, 0.4, f0, wf, 0.1, -0.2).response(TOL);
            assert_eq!(r.particular(1.7), (0.0, 0.0));
            assert_eq!(r.steady_state_amplitude(), 0.0);
            assert_eq!(r.eval(1.7), r.homogeneous(1.7));
        }
    }

    #[test]
    fn undamped_resonance_is_secular() {
        let r = osc(1.0, 1.0, 0.0, 0.1, 1.0, 0.0, 0.0).response(TOL);
        assert!(r.steady_state_amplitude().is_infinite());
        for t in grid(100.0, 500) {
            let (s, c) = t.sin_cos();
            let (y, v) = r.eval(t);
            assert_close(y, 0.05 * (s - t * c), 1e-14 * (1.0 + t), "y");
            assert_close(v, 0.05 * t * s, 1e-14 * (1.0 + t), "v");
            let (yp, vp) = r.particular(t);
            assert_close(yp, -0.05 * t * c, 1e-14 * (1.0 + t), "yp");
            assert_close(vp, -0.05 * (c - t * s), 1e-14 * (1.0 + t), "vp");
            assert_close(r.homogeneous(t).0, 0.05 * s, 1e-15, "h");
        }
    }

    #[test]
    fn near_resonance_is_continuous() {
        let (m, k) = (1.5_f64, 6.0_f64);
        let wn = (k / m).sqrt();
        let base = osc(m, k, 0.0, 0.8, wn, 0.1, 0.3).response(TOL);
        // So close to resonance that `1/(wn² - wf²)` would lose ~3 digits per
        // evaluation; the exact difference from resonance is O(delta t²).
        for delta in [1e-13, -1e-13] {
            let r = osc(m, k, 0.0, 0.8, wn * (1.0 + delta), 0.1, 0.3).response(TOL);
            for t in grid(60.0, 300) {
                let (y, v) = r.eval(t);
                let (yb, vb) = base.eval(t);
                let sc = 1.0 + t * t;
                assert_close(y, yb, 1e-12 * sc, "near-resonant y");
                assert_close(v, vb, 1e-12 * sc, "near-resonant v");
            }
        }
        for delta in [1e-9, -1e-9] {
            let o = osc(m, k, 0.0, 0.8, wn * (1.0 + delta), 0.1, 0.3);
            let r = o.response(TOL);
            let times = grid(30.0, 60);
            let reference = ode(&o, &times, 1e-13);
            for (&t, &(yo, vo)) in times.iter().zip(&reference) {
                let (y, v) = r.eval(t);
                let (yb, _) = base.eval(t);
                let sc = 1.0 + t;
                assert_close(y, yo, 1e-9 * sc, "near-resonant y vs ODE");
                assert_close(v, vo, 2e-9 * sc, "near-resonant v vs ODE");
                assert_close(y, yb, 1e-7 * sc, "near-resonant y vs resonance");
            }
        }
    }

    #[test]
    fn critical_boundary_both_sides() {
        let (m, k) = (1.3_f64, 2.1_f64);
        let cc = 2.0 * (k * m).sqrt();
        for eps in [1e-7, -1e-7, 1e-12, -1e-12] {
            let o = osc(m, k, cc * (1.0 + eps), 0.7, 1.1, 0.3, -0.4);
            // tol = 0 forces the under/overdamped forms right at the boundary.
            let exact = o.response(0.0);
            let want = if eps > 0.0 {
                DampingClass::Overdamped
            } else {
                DampingClass::Underdamped
            };
            assert_eq!(exact.class(), want);
            // The critical formula for the same system (class by a wide tol).
            let crit = o.response(1e-6);
            assert_eq!(crit.class(), DampingClass::CriticallyDamped);
            let times = grid(25.0, 100);
            let reference = ode(&o, &times, 1e-13);
            for (&t, &(yo, vo)) in times.iter().zip(&reference) {
                let (y, v) = exact.eval(t);
                let (yc, vc) = crit.eval(t);
                assert_close(y, yo, 1e-11, "boundary y vs ODE");
                assert_close(v, vo, 1e-11, "boundary v vs ODE");
                // The critical formula differs by O(|zeta - 1| (wn t)²).
                let slack = 10.0 * eps.abs() * (1.0 + t * t) + 1e-14;
                assert_close(y, yc, slack, "boundary y vs critical");
                assert_close(v, vc, slack, "boundary v vs critical");
                let (h, _) = exact.homogeneous(t);
                let (hc, _) = crit.homogeneous(t);
                assert_close(h, hc, slack, "boundary h vs critical");
            }
            // Default tolerance: 1e-12 is critical, 1e-7 is not.
            let r = o.response(TOL);
            let want = if eps.abs() < TOL {
                DampingClass::CriticallyDamped
            } else {
                want
            };
            assert_eq!(r.class(), want);
        }
    }

    #[test]
    fn overdamped_long_times_do_not_overflow() {
        let r = osc(1.0, 1.0, 3.0, 0.0, 0.0, 0.2, 0.0).response(TOL);
        let (y, v) = r.eval(800.0);
        let rate = 1.5 - 5f64.sqrt() / 2.0;
        let want = (3.0 + 5f64.sqrt()) / (10.0 * 5f64.sqrt()) * (-rate * 800.0).exp();
        assert!(y.is_finite() && v.is_finite());
        assert_close(y / want, 1.0, 1e-12, "tail ratio");
        // Strongly overdamped (zeta = 1e4): slow mode accurate in y and v.
        let r = osc(1.0, 1.0, 2e4, 0.0, 0.0, 1.0, 0.0).response(TOL);
        let a = 1e4;
        let g = (a * a - 1.0f64).sqrt();
        let (r1, r2) = (1.0 / (a + g), a + g);
        for t in [1.0, 1e3, 1e5, 1e6] {
            let d1 = r2 / (2.0 * g);
            let d2 = -r1 / (2.0 * g);
            let y = d1 * (-r1 * t).exp() + d2 * (-r2 * t).exp();
            let v = -r1 * d1 * (-r1 * t).exp() - r2 * d2 * (-r2 * t).exp();
            let (yc, vc) = r.eval(t);
            assert_close(yc / y, 1.0, 1e-12, "strong overdamped y");
            assert_close(vc / v, 1.0, 1e-10, "strong overdamped v");
        }
    }

    #[test]
    fn mild_overdamping_far_tail() {
        // Here `e^(-a t)` underflows while `cosh(g t)` is still finite, so
        // only the combined exponent keeps the ~1e-195 tail.
        let (m, k, zeta) = (1.0_f64, 1.0_f64, 1.1_f64);
        let r = osc(m, k, 2.0 * zeta, 0.0, 0.0, 1.0, 0.5).response(TOL);
        let g = (zeta * zeta - 1.0).sqrt();
        let (r1, r2) = (1.0 / (zeta + g), zeta + g);
        let (d1, d2) = ((r2 + 0.5) / (2.0 * g), -(r1 + 0.5) / (2.0 * g));
        for t in [100.0, 400.0, 700.0] {
            let y = d1 * (-r1 * t).exp() + d2 * (-r2 * t).exp();
            let v = -r1 * d1 * (-r1 * t).exp() - r2 * d2 * (-r2 * t).exp();
            let (yc, vc) = r.eval(t);
            assert_close(yc / y, 1.0, 1e-12, "far tail y");
            assert_close(vc / v, 1.0, 1e-12, "far tail v");
        }
    }

    /// `(hi, lo)` with `hi + lo = x y` exactly.
    fn two_prod(x: f64, y: f64) -> (f64, f64) {
        let p = x * y;
        (p, x.mul_add(y, -p))
    }

    #[test]
    fn damped_frequency_is_accurate_near_critical() {
        // wd = sqrt(4 k m - c²) / (2 m) loses ~6 digits to cancellation here
        // unless `c² - 4 k m` is formed with error-free products.
        let (m, k) = (1.1_f64, 1.3_f64);
        let c = 2.0 * (1.0 - 1e-10) * (k * m).sqrt();
        let (p, pe) = two_prod(c, c);
        let (q, qe) = two_prod(k, m);
        let gap = (4.0 * q - p) + (4.0 * qe - pe);
        let wd = gap.sqrt() / (2.0 * m);
        let st = step_metrics(m, k, c, 1.0, 1e-12, DEFAULT_RISE_LIMITS, 0.02);
        let tp = st.peak_time.expect("underdamped at tol 1e-12");
        assert_close(tp, PI / wd, 1e-14 * tp, "near-critical peak time");
    }

    /// A random system of class 0 (undamped), 1 (underdamped), 2 (critical)
    /// or 3 (overdamped), forced in 70 % of draws, sometimes near resonance.
    fn random_system(rng: &mut Rng, class: usize) -> Oscillator {
        let m = rng.uniform(0.5, 2.0);
        let k = rng.uniform(0.5, 5.0);
        let zeta = match class {
            0 => 0.0,
            1 => rng.uniform(0.02, 0.95),
            2 => 1.0,
            _ => rng.uniform(1.05, 12.0),
        };
        let c = 2.0 * zeta * (k * m).sqrt();
        let wn = (k / m).sqrt();
        let forced = rng.uniform(0.0, 1.0) < 0.7;
        let (f0, wf) = if forced {
            let wf = if rng.uniform(0.0, 1.0) < 0.2 {
                wn * (1.0 + rng.uniform(-1e-3, 1e-3))
            } else {
                rng.uniform(0.05, 3.0)
            };
            (rng.uniform(-2.0, 2.0), wf)
        } else {
            (0.0, 0.0)
        };
        osc(
            m,
            k,
            c,
            f0,
            wf,
            rng.uniform(-1.0, 1.0),
            rng.uniform(-1.0, 1.0),
        )
    }

    #[test]
    fn random_systems_match_ode() {
        let mut rng = Rng(0x5EED_0001);
        for i in 0..48 {
            let o = random_system(&mut rng, i % 4);
            let r = o.response(TOL);
            let times = grid(12.0, 48);
            let reference = ode(&o, &times, 1e-13);
            let scale = reference
                .iter()
                .fold(1e-3_f64, |s, &(y, v)| s.max(y.abs()).max(v.abs()));
            for (&t, &(yo, vo)) in times.iter().zip(&reference) {
                let (y, v) = r.eval(t);
                assert_close(y, yo, 1e-10 * scale, &format!("system {i} {o:?} y({t})"));
                assert_close(v, vo, 1e-10 * scale, &format!("system {i} {o:?} v({t})"));
                let (yp, vp) = r.particular(t);
                let (h, dh) = r.homogeneous(t);
                assert_close(yp + h, y, 1e-12 * scale, "y = yp + h");
                assert_close(vp + dh, v, 1e-12 * scale, "v = vp + h'");
            }
        }
    }

    /// `max |y|` on a dense grid, then refined by golden-section search
    /// around the best sample.
    fn scan_peak(r: &Response, horizon: f64, n: usize) -> (f64, f64) {
        let dt = horizon / n as f64;
        let (mut best, mut idx) = (0.0, 0);
        for i in 0..=n {
            let y = r.eval(i as f64 * dt).0.abs();
            if y > best {
                best = y;
                idx = i;
            }
        }
        let (mut lo, mut hi) = (
            (idx as f64 - 1.0).max(0.0) * dt,
            ((idx + 1) as f64 * dt).min(horizon),
        );
        let phi = 0.5 * (5f64.sqrt() - 1.0);
        for _ in 0..80 {
            let x1 = hi - phi * (hi - lo);
            let x2 = lo + phi * (hi - lo);
            if r.eval(x1).0.abs() >= r.eval(x2).0.abs() {
                hi = x2;
            } else {
                lo = x1;
            }
        }
        let refined = r.eval(0.5 * (lo + hi)).0.abs().max(best);
        (best, refined)
    }

    #[test]
    fn peak_matches_dense_scan() {
        let mut rng = Rng(0x5EED_0002);
        for i in 0..40 {
            let o = random_system(&mut rng, i % 4);
            let r = o.response(TOL);
            let horizon = rng.uniform(2.0, 25.0);
            let tr = transient_metrics(&r, horizon, DEFAULT_SETTLING_THRESHOLD);
            let (scan, refined) = scan_peak(&r, horizon, 100_000);
            let what = format!("system {i} {o:?} horizon {horizon}");
            let sc = refined.max(1e-300);
            assert!(
                tr.peak_displacement >= scan - 4.0 * f64::EPSILON * sc,
                "{what}: below scan"
            );
            assert_close(tr.peak_displacement, refined, 1e-12 * sc, &what);
            assert_eq!(r.eval(tr.peak_time).0.abs(), tr.peak_displacement, "{what}");
            assert!((0.0..=horizon).contains(&tr.peak_time), "{what}");
            if tr.peak_time > 0.0 && tr.peak_time < horizon {
                let [m1, ..] = r.derivative_bounds(0.0, horizon);
                assert!(
                    r.eval(tr.peak_time).1.abs() <= 1e-12 * m1,
                    "{what}: v != 0 at peak"
                );
            }
        }
    }

    #[test]
    fn near_static_drive_peak_ends_at_the_horizon() {
        // wf = 1e-9 against wn = 1: y ≈ wf (t − sin t) rises to the horizon.
        // The derivative bounds scale with f0/k, 1e9 times the motion, so no
        // exclusion test decided and the search did not finish before the
        // value at the horizon bounded it.
        for c in [0.0, 1e-12] {
            let r = osc(1.0, 1.0, c, 1.0, 1e-9, 0.0, 0.0).response(TOL);
            let tr = transient_metrics(&r, 5.0, 0.02);
            assert_eq!(tr.peak_time, 5.0, "c = {c}");
            let want = 1e-9 * (5.0 - 5f64.sin());
            assert_close(tr.peak_displacement, want, 1e-6, "near-static peak");
        }
    }

    #[test]
    fn peak_special_cases() {
        // Equal undamped peaks: the earliest one (t = 0) is reported.
        let r = osc(1.0, 4.0, 0.0, 0.0, 0.0, 0.2, 0.0).response(TOL);
        let tr = transient_metrics(&r, 100.0, 0.02);
        assert_eq!((tr.peak_displacement, tr.peak_time), (0.2, 0.0));
        assert_eq!(tr.settling_time, None);
        // Free undamped with v0: first maximum at t = (atan2(v0/wn, y0))/wn.
        let r = osc(1.0, 4.0, 0.0, 0.0, 0.0, 0.2, 0.6).response(TOL);
        let tr = transient_metrics(&r, 100.0, 0.02);
        assert_close(
            tr.peak_displacement,
            0.2f64.hypot(0.3),
            1e-15,
            "undamped peak",
        );
        assert_close(
            tr.peak_time,
            0.3f64.atan2(0.2) / 2.0,
            1e-14,
            "undamped peak time",
        );
        // Case C: peak at t = 0 since the free response decays.
        let r = osc(1.0, 1.0, 1.0, 0.0, 0.0, 0.2, 0.0).response(TOL);
        let tr = transient_metrics(&r, 50.0, 0.02);
        assert_eq!((tr.peak_displacement, tr.peak_time), (0.2, 0.0));
        // Identically zero response.
        let r = osc(1.0, 1.0, 0.5, 0.0, 0.0, 0.0, 0.0).response(TOL);
        let tr = transient_metrics(&r, 10.0, 0.02);
        assert_eq!(
            tr,
            Transient {
                peak_displacement: 0.0,
                peak_time: 0.0,
                settling_time: Some(0.0)
            }
        );
        // Resonance grows without bound: the peak is the last maximum.
        let r = osc(1.0, 1.0, 0.0, 0.1, 1.0, 0.0, 0.0).response(TOL);
        let tr = transient_metrics(&r, 20.0, 0.02);
        let (_, refined) = scan_peak(&r, 20.0, 100_000);
        assert_close(tr.peak_displacement, refined, 1e-13, "resonant peak");
        assert!(tr.peak_time > 6.0 * PI - 0.5 && tr.peak_time < 20.0);
        assert_eq!(tr.settling_time, None);
        // Zero horizon.
        let r = osc(1.0, 1.0, 0.5, 1.0, 1.0, -0.3, 2.0).response(TOL);
        let (p, t) = r.peak(0.0);
        assert_close(p, 0.3, 1e-16, "zero-horizon peak");
        assert_eq!(t, 0.0);
        assert_eq!(r.peak(f64::NAN), (p, 0.0));
    }

    /// Reference settling time from a dense scan of `|h|`, refined by
    /// bisection on the last crossing.
    fn scan_settling(r: &Response, level: f64, t_end: f64, n: usize) -> f64 {
        let h = |t: f64| r.homogeneous(t).0.abs();
        let dt = t_end / n as f64;
        let last = (0..=n).rev().find(|&i| h(i as f64 * dt) > level);
        let Some(i) = last else { return 0.0 };
        let (mut lo, mut hi) = (i as f64 * dt, (i + 1) as f64 * dt);
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if mid <= lo || mid >= hi {
                break;
            }
            if h(mid) > level {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        hi
    }

    #[test]
    fn settling_matches_scan() {
        let mut rng = Rng(0x5EED_0003);
        let mut checked = 0;
        for i in 0..60 {
            let o = random_system(&mut rng, 1 + i % 3);
            let r = o.response(TOL);
            let thr = [0.02, 0.05, 0.005][i % 3];
            let t = r.settling_time(thr).expect("damped systems settle");
            let forced = o.f0 != 0.0 && o.wf > 0.0;
            let scale = if forced {
                r.steady_state_amplitude().abs()
            } else {
                o.y0.hypot(o.v0 / r.natural_frequency())
            };
            let level = thr * scale;
            let a = o.c / (2.0 * o.m);
            // Beyond 40/a every envelope here is far below the band.
            let t_end = t + 40.0 / a.min(r.natural_frequency() / (2.0 * r.damping_ratio()));
            let reference = scan_settling(&r, level, t_end, 400_000);
            let what = format!("system {i} {o:?}");
            assert_close(t, reference, 1e-12 * (1.0 + t), &what);
            if t > 0.0 {
                checked += 1;
                assert_close(
                    r.homogeneous(t).0.abs(),
                    level,
                    1e-12 * level.max(1e-300),
                    &what,
                );
                let before = r.homogeneous(t * (1.0 - 1e-7)).0.abs();
                assert!(before > level, "{what}: not above band just before T");
            }
            // Dense check of the whole tail after T.
            for j in 0..=20_000 {
                let s = t + (t_end - t) * j as f64 / 20_000.0;
                let h = r.homogeneous(s).0.abs();
                assert!(
                    h <= level * (1.0 + 1e-12),
                    "{what}: |h({s})| = {h} > {level}"
                );
            }
        }
        assert!(checked > 40);
    }

    #[test]
    fn settling_closed_forms() {
        // Case B: |h| = 0.2 (1 + t) e^{-t} is monotone, S = 0.2, so T solves
        // (1 + T) e^{-T} = thr.
        let r = osc(1.0, 1.0, 2.0, 0.0, 0.0, 0.2, 0.0).response(TOL);
        let t = r.settling_time(0.02).unwrap();
        assert_close((1.0 + t) * (-t).exp(), 0.02, 1e-16, "case B settling");
        // Case A: monotone too, h(T) = 0.2 * thr.
        let r = osc(1.0, 1.0, 3.0, 0.0, 0.0, 0.2, 0.0).response(TOL);
        let t = r.settling_time(0.02).unwrap();
        assert_close(r.eval(t).0, 0.004, 1e-17, "case A settling");
        // Transient zero from the start: settled at once.
        let probe = osc(1.0, 2.0, 0.3, 0.5, 1.2, 0.0, 0.0).response(TOL);
        let (yp0, vp0) = probe.particular(0.0);
        let r = osc(1.0, 2.0, 0.3, 0.5, 1.2, yp0, vp0).response(TOL);
        assert_eq!(r.settling_time(0.02), Some(0.0));
        // Start inside the band: settled at once.
        let r = osc(1.0, 1.0, 0.5, 0.0, 0.0, 0.2, 0.0).response(TOL);
        assert_eq!(r.settling_time(1.5), Some(0.0));
        // Never settles.
        let r = osc(1.0, 1.0, 0.0, 0.3, 0.5, 0.2, 0.0).response(TOL);
        assert_eq!(r.settling_time(0.02), None);
        let r = osc(1.0, 1.0, 0.5, 0.0, 0.0, 0.2, 0.0).response(TOL);
        assert_eq!(r.settling_time(0.0), None);
        assert_eq!(r.settling_time(-1.0), None);
    }

    /// First time the normalised step response reaches `level`, by scan plus
    /// bisection on an independent closed form.
    fn first_reach(y: &dyn Fn(f64) -> f64, level: f64, t_end: f64, n: usize) -> f64 {
        let dt = t_end / n as f64;
        let i = (0..=n)
            .find(|&i| y(i as f64 * dt) >= level)
            .expect("level reached");
        let (mut lo, mut hi) = ((i as f64 - 1.0).max(0.0) * dt, i as f64 * dt);
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if y(mid) >= level {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        hi
    }

    fn last_outside(y: &dyn Fn(f64) -> f64, thr: f64, t_end: f64, n: usize) -> f64 {
        let dt = t_end / n as f64;
        let out = |t: f64| (y(t) - 1.0).abs() > thr;
        let i = (0..=n)
            .rev()
            .find(|&i| out(i as f64 * dt))
            .expect("starts outside");
        let (mut lo, mut hi) = (i as f64 * dt, (i + 1) as f64 * dt);
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if out(mid) {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        hi
    }

    fn check_rise_settle(st: &Step, y: &dyn Fn(f64) -> f64, t_end: f64) {
        let n = 200_000;
        let rise = first_reach(y, 0.9, t_end, n) - first_reach(y, 0.1, t_end, n);
        assert_close(st.rise_time.unwrap(), rise, 1e-12 * rise, "rise time");
        let settle = last_outside(y, 0.02, t_end, n);
        assert_close(
            st.settling_time.unwrap(),
            settle,
            1e-12 * settle,
            "settling time",
        );
    }

    #[test]
    fn step_underdamped() {
        for (zeta, f0) in [(0.2, 2.0), (0.05, -1.0), (0.7, 3.0), (1.0 - 1e-7, 1.0)] {
            let (m, k) = (1.0_f64, 4.0_f64);
            let c = 2.0 * zeta * (k * m).sqrt();
            let st = step_metrics(m, k, c, f0, TOL, DEFAULT_RISE_LIMITS, 0.02);
            let yf = (f0 / k).abs();
            let wn = 2.0;
            let wd = wn * (1.0 - zeta * zeta).sqrt();
            let os = (-zeta * PI / (1.0 - zeta * zeta).sqrt()).exp();
            assert_close(st.peak.unwrap(), yf * (1.0 + os), 1e-15, "peak");
            // The reference wd itself is only as accurate as 1 - zeta² allows.
            let cond = 1e-15 / (1.0 - zeta * zeta) + 1e-13;
            assert_close(st.peak_time.unwrap(), PI / wd, cond * PI / wd, "peak time");
            assert_close(st.overshoot.unwrap(), 100.0 * os, 1e-12, "overshoot");
            let a = zeta * wn;
            let y = move |t: f64| 1.0 - (-a * t).exp() * ((wd * t).cos() + a / wd * (wd * t).sin());
            check_rise_settle(&st, &y, 60.0 / a.max(0.5));
        }
    }

    #[test]
    fn step_critical_and_overdamped_are_monotone() {
        let (m, k) = (2.0_f64, 8.0_f64);
        let wn = 2.0;
        for zeta in [1.0, 1.0 + 1e-12, 1.0 + 1e-7, 3.0, 40.0] {
            let c = 2.0 * zeta * (k * m).sqrt();
            let f0 = -1.5;
            let st = step_metrics(m, k, c, f0, TOL, DEFAULT_RISE_LIMITS, 0.02);
            let yf = 1.5 / k;
            assert_eq!(st.peak, Some(yf));
            assert_eq!(st.peak_time, None);
            assert_eq!(st.overshoot, Some(0.0));
            let y: Box<dyn Fn(f64) -> f64> = if zeta - 1.0 < 1e-9 {
                // Critical by tolerance: double root at -c/(2m).
                let a = zeta * wn;
                Box::new(move |t: f64| 1.0 - (1.0 + a * t) * (-a * t).exp())
            } else if zeta < 2.0 {
                // cosh/sinh form (well conditioned near critical for moderate t).
                let a = zeta * wn;
                let g = wn * (zeta * zeta - 1.0).sqrt();
                Box::new(move |t: f64| {
                    1.0 - (-a * t).exp()
                        * ((g * t).cosh() + a * t * (g * t).sinh() / (g * t).max(1e-300))
                })
            } else {
                let a = zeta * wn;
                let g = wn * (zeta * zeta - 1.0).sqrt();
                let (r1, r2) = (wn * wn / (a + g), a + g);
                Box::new(move |t: f64| {
                    1.0 - (r2 * (-r1 * t).exp() - r1 * (-r2 * t).exp()) / (r2 - r1)
                })
            };
            let t_end = 60.0 * zeta / wn;
            check_rise_settle(&st, &*y, t_end);
        }
    }

    #[test]
    fn step_undamped_and_degenerate() {
        let st = step_metrics(1.0, 9.0, 0.0, 0.9, TOL, DEFAULT_RISE_LIMITS, 0.02);
        assert_close(st.peak.unwrap(), 0.2, 1e-16, "undamped peak");
        assert_close(st.peak_time.unwrap(), PI / 3.0, 1e-15, "undamped peak time");
        assert_eq!(st.overshoot, Some(100.0));
        assert_eq!(st.settling_time, None);
        let rise = (0.1f64.acos() - 0.9f64.acos()) / 3.0;
        assert_close(st.rise_time.unwrap(), rise, 1e-14, "undamped rise");
        assert_eq!(
            step_metrics(1.0, 1.0, 0.5, 0.0, TOL, DEFAULT_RISE_LIMITS, 0.02),
            Step::default()
        );
        // Levels beyond the peak are never reached; inverted limits are invalid.
        let st = step_metrics(1.0, 1.0, 3.0, 1.0, TOL, (0.1, 1.0), 0.02);
        assert_eq!(st.rise_time, None);
        let st = step_metrics(1.0, 1.0, 0.5, 1.0, TOL, (0.9, 0.1), 0.02);
        assert_eq!(st.rise_time, None);
        let st = step_metrics(1.0, 1.0, 0.5, 1.0, TOL, (0.0, 1.0), 0.0);
        assert_eq!(st.settling_time, None);
        assert!(st.rise_time.unwrap() > 0.0);
    }
}
