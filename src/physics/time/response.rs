//! The closed-form total response y(t), v(t) of a driven oscillator, and
//! the proven-bound searches for its peak and settling time.

use super::basis::{Homog, Modes, Oscillator, classify, cos_sinc, damping_ratio, t_sinc};
use super::brent::brent;
use super::guide::{ExitTable, SettlingGuide};
use super::halley::halley_bracketed;
use super::hermite::{Ends, end_verdict};
use super::shifts::{BasisShift, BasisShifts, DriveShifts, depths_of};
use super::{
    MAX_DEPTH, MAX_NODES, ROOT_NOISE, SHIFT_ULPS, SLACK, STACK_LEN, START_MAX_DEPTH, START_WIDTH,
    TIE,
};
use crate::physics::sdof::DampingClass;
use crate::physics::sincos::sin_cos;
use std::f64::consts::PI;

use std::mem::MaybeUninit;

/// Particular solution of the driven equation.
#[derive(Clone, Copy, Debug)]
pub(super) enum Drive {
    /// No force (`f0 == 0` or `wf == 0`): `yp = 0`.
    Off,
    /// Bounded steady state `yp = p sin(wf t) + q cos(wf t)`.
    Steady { p: f64, q: f64 },
    /// Undamped resonance: secular `yp = kr t cos(wn t)`, `kr = -f0/(2 m wn)`.
    Resonant { kr: f64 },
}

/// Data of the cancellation-free undamped driven response from rest.
#[derive(Clone, Copy, Debug)]
pub(super) struct UndampedDrive {
    /// `f0 / m`.
    pub(super) fm: f64,
    /// `(wf + wn) / 2`.
    pub(super) s: f64,
    /// `(wf - wn) / 2`.
    pub(super) d: f64,
    /// `sqrt(y0² + (v0/wn)²)`, the free motion's amplitude, which every
    /// bound of the peak search adds (see [`Response::bounds_from`]).
    pub(super) r0: f64,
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
    pub(super) osc: Oscillator,
    pub(super) class: DampingClass,
    pub(super) wn: f64,
    pub(super) zeta: f64,
    pub(super) drive: Drive,
    pub(super) amplitude: f64,
    /// `(y, x)` of the steady-state phase `atan2(y, x)`, evaluated only when
    /// asked for (see [`Response::steady_state_phase`]).
    pub(super) phase_of: (f64, f64),
    pub(super) h: Homog,
    pub(super) undamped: Option<UndampedDrive>,
}

impl Response {
    /// Precomputes the response of `m y'' + c y' + k y = f0 sin(wf t)`,
    /// `y(0) = y0`, `y'(0) = v0`; `tol` is the critical-damping tolerance on
    /// `|zeta - 1|` (see [`DEFAULT_CRITICAL_TOL`](super::DEFAULT_CRITICAL_TOL)).
    ///
    /// The parameters must satisfy [`Oscillator::is_valid`]; this is not
    /// checked here (sweeps validate once, upstream), and results are
    /// unspecified (typically NaN) otherwise.
    #[must_use]
    pub fn new(osc: &Oscillator, tol: f64) -> Self {
        let Oscillator { m, k, c, .. } = *osc;
        let class = classify(m, k, c, tol);
        let modes = Modes::new(m, k, c, class);
        Self::driven(osc, class, (k / m).sqrt(), damping_ratio(m, k, c), modes)
    }

    /// The response of the same system and initial state driven at `wf`:
    /// [`Response::new`] of this oscillator with `wf`, bit for bit, without
    /// its classification and modes again (which depend on `m`, `k`, `c` and
    /// the tolerance alone), as a sweep's run of wf values needs it.
    #[must_use]
    pub fn at_frequency(&self, wf: f64) -> Self {
        let osc = Oscillator { wf, ..self.osc };
        Self::driven(&osc, self.class, self.wn, self.zeta, self.h.modes)
    }

    /// [`Response::new`] from the classification, `wn`, `zeta` and modes of
    /// `osc`'s `m`, `k` and `c`: the drive's part and the transient.
    fn driven(osc: &Oscillator, class: DampingClass, wn: f64, zeta: f64, modes: Modes) -> Self {
        let Oscillator {
            m, k, c, f0, wf, ..
        } = *osc;
        let forced = f0 != 0.0 && wf > 0.0;
        let mut undamped = None;
        let (drive, amplitude, phase_of) = if !forced {
            (Drive::Off, 0.0, (0.0, 1.0))
        } else if class == DampingClass::Undamped {
            undamped = Some(UndampedDrive {
                fm: f0 / m,
                s: 0.5 * (wf + wn),
                d: 0.5 * (wf - wn),
                r0: osc.y0.hypot(osc.v0 / wn),
            });
            if wf == wn {
                let kr = -f0 / (2.0 * m * wn);
                (
                    Drive::Resonant { kr },
                    f64::INFINITY.copysign(f0),
                    (1.0, 0.0),
                )
            } else {
                // `k - m wf²` as `m (wn - wf)(wn + wf)` is exact to rounding
                // of `wn` and vanishes exactly where resonance is detected.
                let den = m * (wn - wf) * (wn + wf);
                (
                    Drive::Steady {
                        p: f0 / den,
                        q: 0.0,
                    },
                    f0 / den.abs(),
                    // 0 below resonance, pi above it.
                    (0.0, den),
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
            (drive, amp, (cw, kmw))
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
            zeta,
            drive,
            amplitude,
            phase_of,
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
        self.phase_of.0.atan2(self.phase_of.1)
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
            let (sn, cn) = sin_cos(wn * t);
            let (ss, cs) = sin_cos(u.s * t);
            let ts = t_sinc(u.d, t);
            let y = y0 * cn + v0 * sn / wn + u.fm * (sn / wn - cs * ts) / (2.0 * u.s);
            let v = v0 * cn - y0 * wn * sn + u.fm * wf * ss * ts / (2.0 * u.s);
            return (y, v);
        }
        let (yp, vp) = self.particular(t);
        let b = self.h.modes.basis(t);
        (yp + self.h.value(0, b), vp + self.h.value(1, b))
    }

    /// [`Response::eval`] at the horizon of the search of `shifts`: the same
    /// values, from the basis and the drive's `(sin wf t, cos wf t)` there,
    /// which the sweep's caches make once for a run and once for a wf, not
    /// for every row. The undamped drive's form, whose factors are the row's
    /// own, is evaluated directly.
    fn eval_at_horizon(&self, shifts: &mut SearchShifts<'_>) -> (f64, f64) {
        if self.undamped.is_some() {
            return self.eval(shifts.horizon);
        }
        let (yp, vp) = match self.drive {
            Drive::Steady { p, q } => steady_state(p, q, self.osc.wf, shifts.drive.at_horizon()),
            _ => self.particular(shifts.horizon),
        };
        let b = shifts.basis.at_horizon();
        (yp + self.h.value(0, b), vp + self.h.value(1, b))
    }

    /// The shifts a peak search of this response over `horizon` reads at
    /// each of `depths`, made in that order through the caches `basis` and
    /// `drive`, as the search makes and reads them (for the tests).
    #[cfg(test)]
    pub(super) fn searched_shifts(
        &self,
        horizon: f64,
        depths: &[u32],
        basis: &mut BasisShifts,
        drive: &mut DriveShifts,
    ) -> Vec<OwnShift> {
        let mut shifts = SearchShifts::new(self, horizon, basis, drive);
        for &d in depths {
            self.make_shifts(&mut shifts, d);
        }
        depths
            .iter()
            .map(|&d| {
                let s = shifts.at(d);
                OwnShift {
                    basis: *s.basis,
                    drive: *s.drive,
                    undamped: *s.undamped,
                }
            })
            .collect()
    }

    /// [`Response::eval_at_horizon`] through the caches `basis` and
    /// `drive`, as the search reads it (for the tests).
    #[cfg(test)]
    pub(super) fn searched_end(
        &self,
        horizon: f64,
        basis: &mut BasisShifts,
        drive: &mut DriveShifts,
    ) -> (f64, f64) {
        self.eval_at_horizon(&mut SearchShifts::new(self, horizon, basis, drive))
    }

    /// [`Response::eval`] at `t = 0`, the same values without its sines and
    /// exponentials, which are 0 and 1 there.
    pub(super) fn eval_at_zero(&self) -> (f64, f64) {
        if self.undamped.is_some() {
            // Every term of the cancellation-free form but the first vanishes.
            return (self.osc.y0, self.osc.v0);
        }
        let (yp, vp) = match self.drive {
            Drive::Off => (0.0, 0.0),
            Drive::Steady { p, q } => (q, self.osc.wf * p),
            Drive::Resonant { kr } => (0.0, kr),
        };
        let (b, _) = self.h.modes.at_zero();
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
                steady_state(p, q, wf, sin_cos(wf * t).into())
            }
            Drive::Resonant { kr } => {
                let wn = self.wn;
                let (s, c) = sin_cos(wn * t);
                (kr * t * c, kr * (c - wn * t * s))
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

    /// `[y, y', y'', y''']` at `t`, plus allowances for rounding in `y''`
    /// and `y'''` (beyond the SLACK of their bounds). The decay factors at
    /// `t` come last (see [`Modes::basis_decay`]; unused by the undamped
    /// drive's bounds, and then `[1, 1]`).
    pub(super) fn eval4(&self, t: f64) -> ([f64; 4], [f64; 2], [f64; 2]) {
        let ([y, v, a, j, _], err, decay) = self.derivatives(t);
        ([y, v, a, j], err, decay)
    }

    /// `[y', y'', y''', y'''']` at `t`: Halley's data for the zeros of `y'`.
    pub(super) fn velocity_derivatives(&self, t: f64) -> [f64; 4] {
        #[cfg(test)]
        VELOCITY_EVALS.with(|n| n.set(n.get() + 1));
        let ([_, v, a, j, d4], ..) = self.derivatives(t);
        [v, a, j, d4]
    }

    /// `[y, y', ..., y'''']` at `t` from one evaluation of the basis and the
    /// drive (or of the undamped drive's own form), with [`Response::eval4`]'s
    /// allowances and decay factors.
    fn derivatives(&self, t: f64) -> ([f64; 5], [f64; 2], [f64; 2]) {
        let wf = self.osc.wf;
        if let Some(u) = self.undamped {
            // From the cancellation-free form and the ODE:
            // y'' = (f0/m) sin(wf t) - wn² y, differentiated twice.
            let (y, v) = self.eval(t);
            let wn2 = self.wn * self.wn;
            let (s, c) = sin_cos(wf * t);
            let acc = u.fm * s - wn2 * y;
            let jerk = u.fm * wf * c - wn2 * v;
            let err = [
                SLACK * (u.fm.abs() + wn2 * y.abs()),
                SLACK * (u.fm.abs() * wf + wn2 * v.abs()),
            ];
            let d4 = -u.fm * wf * wf * s - wn2 * acc;
            return ([y, v, acc, jerk, d4], err, [1.0; 2]);
        }
        let (yp, vp) = self.particular(t);
        let wf2 = wf * wf;
        let (b, decay) = self.h.modes.basis_decay(t);
        let values = [
            yp + self.h.value(0, b),
            vp + self.h.value(1, b),
            self.h.value(2, b) - wf2 * yp,
            self.h.value(3, b) - wf2 * vp,
            self.h.value(4, b) + wf2 * wf2 * yp,
        ];
        (values, [0.0; 2], decay)
    }

    /// Bounds on `|y|`, ..., `|y''''|` over `[t0, t1]`: for a damped
    /// system `|y| <= |Y| + sup |h|`, the steady-state amplitude plus the
    /// transient's decaying envelope there. (The search itself uses
    /// [`Response::bounds_from`].)
    #[cfg(test)]
    pub(super) fn bounds(&self, t0: f64, t1: f64) -> [f64; 5] {
        self.bounds_from(self.h.modes.basis_decay(t0).1, t1)
    }

    /// [`Response::bounds`] over `[t0, t1]` from the decay factors `d0` at
    /// `t0` (see [`Modes::basis_decay`]), which the search carries from the
    /// evaluation that made `t0` an interval's end.
    #[inline(always)]
    pub(super) fn bounds_from(&self, d0: [f64; 2], t1: f64) -> [f64; 5] {
        let wf = self.osc.wf;
        if let Some(u) = self.undamped {
            // Bounds straight from the cancellation-free form (|sinc| <= 1 and
            // |t sinc(d t)| <= 1/|d|), then y'' and y''' from the ODE; bounding
            // yp and h separately would blow up near resonance.
            let wn = self.wn;
            let r0 = u.r0;
            let tt = t1.min(1.0 / u.d.abs());
            let fm = u.fm.abs();
            let ymax = r0 + fm * (1.0 / wn + tt) / (2.0 * u.s);
            let vmax = wn * r0 + fm * wf * tt / (2.0 * u.s);
            let wn2 = wn * wn;
            let amax = wn2 * ymax + fm;
            return [
                ymax,
                vmax,
                amax,
                wn2 * vmax + fm * wf,
                wn2 * amax + fm * wf * wf,
            ];
        }
        let s = self.h.modes.basis_sup_from(d0, t1);
        let amp = self.amplitude.abs();
        let wf2 = wf * wf;
        [
            self.h.sup(0, s) + amp,
            self.h.sup(1, s) + wf * amp,
            self.h.sup(2, s) + wf2 * amp,
            self.h.sup(3, s) + wf2 * wf * amp,
            self.h.sup(4, s) + wf2 * wf2 * amp,
        ]
    }

    /// `max |y(t)|` over `t in [0, horizon]` and the earliest time attaining
    /// it; see [`transient_metrics`](super::transient_metrics).
    #[must_use]
    pub fn peak(&self, horizon: f64) -> (f64, f64) {
        self.peak_with(horizon, &mut BasisShifts::new(), &mut DriveShifts::new())
    }

    /// [`Response::peak`], with the search's shifts taken from (and kept in)
    /// `basis` and `drive`: the searches of a run's wf values share the
    /// modes, and so the basis shifts, and those of one wf share the drive's
    /// rotations (see [`BasisShifts`]). The result is the same, bit for bit,
    /// whatever the caches hold.
    #[must_use]
    pub fn peak_with(
        &self,
        horizon: f64,
        basis: &mut BasisShifts,
        drive: &mut DriveShifts,
    ) -> (f64, f64) {
        self.peak_search(horizon, true, true, basis, drive)
    }

    /// [`Response::peak_by`] with fresh caches.
    #[cfg(test)]
    pub(super) fn peak_by(&self, horizon: f64, envelope: bool, fast: bool) -> (f64, f64) {
        self.peak_search(
            horizon,
            envelope,
            fast,
            &mut BasisShifts::new(),
            &mut DriveShifts::new(),
        )
    }

    /// [`Response::peak_with`], with (`envelope`) or without the envelope's
    /// pruning of whole intervals, and with (`fast`) or without the shifted
    /// evaluation of the nodes and Halley's refinement: the tests compare
    /// them.
    ///
    /// The fast path refines the zeros of `y'` by Halley's method (Brent's
    /// otherwise), and evaluates the midpoints without transcendentals.
    /// Every interval at depth `d` of the subdivision has the half-width
    /// `r_d = horizon / 2^(d+1)`, so the basis, the drive's
    /// `(sin wf t, cos wf t)` and the decay factors at the midpoint follow
    /// from those at the left end by one shift (see [`Modes::shift`]),
    /// computed once per depth; the undamped drive's form shifts its own
    /// factors (see [`SearchState`]). Each shift rounds, so the values at depth
    /// `d` carry a relative error of a few `(d + 1)` ulps of the bounds
    /// `M_n`, and their times are the exact dyadic points, within about
    /// `t` ulps of the float midpoints; the exclusion tests add both as an
    /// allowance, so what they prove stays proven. Values that are offered as
    /// the peak are always evaluated directly.
    pub(super) fn peak_search(
        &self,
        horizon: f64,
        envelope: bool,
        fast: bool,
        basis: &mut BasisShifts,
        drive: &mut DriveShifts,
    ) -> (f64, f64) {
        let horizon = if horizon > 0.0 { horizon } else { 0.0 };
        let (y_start, v_start) = self.eval_at_zero();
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
        // The damped searches' phases leave out the undamped drive's factors.
        if self.undamped.is_some() {
            self.search::<[f64; 4]>(horizon, envelope, fast, (y_start, v_start), basis, drive)
        } else {
            self.search::<()>(horizon, envelope, fast, (y_start, v_start), basis, drive)
        }
    }

    /// [`Response::peak_search`] of a forced or damped response over
    /// `horizon > 0`, from `y(0)` and `y'(0)`, with phases of type
    /// `SearchState<Q>` (`Q` the undamped drive's factors, or none).
    fn search<Q: Factors>(
        &self,
        horizon: f64,
        envelope: bool,
        fast: bool,
        (y_start, v_start): (f64, f64),
        basis: &mut BasisShifts,
        drive: &mut DriveShifts,
    ) -> (f64, f64) {
        // The undamped drive's values read its factors (see `values`).
        debug_assert!(self.undamped.is_none() || std::mem::size_of::<Q>() > 0);
        let mut best = (y_start.abs(), 0.0);
        // Values offered as the peak come from the closed form itself.
        let exact = |t: f64, y: f64| if fast { self.eval(t).0 } else { y };
        // Candidates are offered in increasing time order, so accepting only
        // clearly larger values keeps the earliest of (numerically) tied peaks.
        let offer = |best: &mut (f64, f64), t: f64, y: f64| {
            if y.abs() > best.0 * (1.0 + TIE) {
                *best = (y.abs(), t);
            }
        };
        // Uninitialised: the search writes every entry before it reads it, and
        // filling ~10 KiB per call would cost as much as a few nodes.
        let mut stack = [const { MaybeUninit::<PeakNode<Q>>::uninit() }; STACK_LEN];
        let mut shifts = SearchShifts::new(self, horizon, basis, drive);
        let (y_end, v_end) = self.eval_at_horizon(&mut shifts);
        let root = PeakNode {
            t0: 0.0,
            y0: y_start,
            v0: v_start,
            t1: horizon,
            y1: y_end,
            v1: v_end,
            at0: self.start_as(),
            depth: 0,
        };
        // The fast path starts on the left spine (see `Response::spine`).
        let mut len = if fast {
            let depth = self.start_depth(horizon);
            self.spine(&root, depth, horizon, &mut stack, &mut shifts)
        } else {
            0
        };
        if len == 0 {
            stack[0].write(root);
            len = 1;
        }
        // Intervals that stay below |y(horizon)| (outside the tie band) cannot
        // change the result, which offers the horizon last.
        let floor = y_end.abs() * (1.0 - TIE);
        let mut nodes = 0u32;
        while len > 0 {
            len -= 1;
            // SAFETY: the entries below `len` were written: the stack grows
            // only by the writes of the halving below.
            let n = unsafe { stack[len].assume_init_read() };
            let tm = 0.5 * (n.t0 + n.t1);
            nodes += 1;
            if nodes > MAX_NODES {
                offer(&mut best, n.t0, exact(n.t0, n.y0));
                offer(&mut best, tm, self.eval(tm).0);
                offer(&mut best, n.t1, exact(n.t1, n.y1));
                continue;
            }
            if n.depth >= MAX_DEPTH || tm <= n.t0 || tm >= n.t1 {
                offer(&mut best, n.t0, exact(n.t0, n.y0));
                offer(&mut best, n.t1, exact(n.t1, n.y1));
                continue;
            }
            // The shifted values' relative error, against the bounds (see above).
            let delta = if fast { shift_error(n.depth) } else { 0.0 };
            // The decay factors are those of the dyadic point, up to the
            // drift's time before the float left end.
            let drift = if fast { time_drift(n.depth, n.t1) } else { 0.0 };
            let d0 = n
                .at0
                .d
                .map(|d| d * (1.0 + delta + self.h.modes.fastest_rate() * drift));
            let [m0, m1, m2, m3, m4] = self.bounds_from(d0, n.t1);
            // The envelope: |y| <= |Y| + sup |h| on the whole interval. Once the
            // transient has decayed below what the peak found so far exceeds
            // |Y| by, no later interval can win, whatever its oscillation.
            let bound = m0 * (1.0 + SLACK);
            if envelope && (bound <= best.0 * (1.0 + TIE) || bound < floor) {
                continue;
            }
            // The fast path tries the end data first (see `hermite`): they
            // decide most intervals without a value inside them.
            let ends = fast.then(|| Ends {
                data: [n.y0, n.v0, n.y1, n.v1],
                err: end_error(n.depth, horizon, [m0, m1, m2]),
            });
            let mut decided = Verdict::Halve;
            let mut limited = !fast;
            if let Some(ends) = &ends {
                let peak = best.0 * (1.0 + TIE);
                (decided, limited) = end_verdict(n.t1 - n.t0, ends, m4, peak, floor);
            }
            // The shifts by this depth's half-width, for the midpoint.
            let shifted = fast && decided == Verdict::Halve;
            if shifted {
                self.make_shifts(&mut shifts, n.depth);
            }
            let shift = shifted.then(|| shifts.at(n.depth));
            let (at_m, [mut ym, mut vm]) = if decided != Verdict::Halve {
                // Unused: the interval is decided.
                (n.at0, [0.0; 2])
            } else if let Some(shift) = shift {
                let at = n.at0.shifted(shift, self.undamped.is_some());
                let [y, v, ..] = self.values(&at);
                (at, [y, v])
            } else {
                let ([y, v, ..], _, dm) = self.eval4(tm);
                (SearchState { d: dm, ..n.at0 }, [y, v])
            };
            // Non-finite data would fail every test below and make the
            // subdivision exponential; settle for the point value instead.
            if decided == Verdict::Halve
                && !(ym.is_finite() && vm.is_finite() && m2.is_finite() && m3.is_finite())
            {
                offer(&mut best, tm, exact(tm, ym));
                continue;
            }
            // The midpoint's values decide where the end data cannot: always
            // on the direct path, and on the fast path where the data's own
            // errors, not the interval's width, keep the end tests from
            // deciding (so that its subdivision stops where the direct one's
            // does; they share MAX_NODES).
            if decided == Verdict::Halve && limited {
                let peak = best.0 * (1.0 + TIE);
                (decided, [ym, vm]) =
                    self.midpoint_verdict(&n, shift, [m0, m1, m2, m3, m4], peak, floor);
            }
            match decided {
                Verdict::Drop => continue,
                Verdict::Monotone => {
                    if n.v0 == 0.0 {
                        // The search starts from (|y(0)|, 0), by `eval_at_zero`,
                        // which is `eval(0)` bit for bit
                        // (`start_values_are_the_closed_form_at_zero`): offering
                        // it again could change nothing.
                        if n.t0 > 0.0 {
                            offer(&mut best, n.t0, exact(n.t0, n.y0));
                        }
                    } else if n.v1 == 0.0 {
                        offer(&mut best, n.t1, exact(n.t1, n.y1));
                    } else if (n.v0 < 0.0) != (n.v1 < 0.0) {
                        let t = if fast {
                            // From the secant's root; Halley keeps to the bracket.
                            let guess = n.t0 - n.v0 * (n.t1 - n.t0) / (n.v1 - n.v0);
                            halley_bracketed(
                                |t| self.velocity_derivatives(t),
                                n.t0,
                                n.t1,
                                n.v0 < 0.0,
                                guess,
                                // An infinite bound would stop it at once.
                                if m1.is_finite() { ROOT_NOISE * m1 } else { 0.0 },
                            )
                        } else {
                            brent(|t| self.eval(t).1, n.t0, n.t1, n.v0, n.v1)
                        };
                        offer(&mut best, t, self.eval(t).0);
                    }
                    continue;
                }
                Verdict::Halve => {}
            }
            // Undecided: halve, the right half below the left so that the left
            // (earlier times) is resolved first. The left half is written
            // first: the right one then leaves in place what it shares with
            // the node's own slot, `t1`, `y1` and `v1`.
            stack[len + 1].write(PeakNode {
                t1: tm,
                y1: ym,
                v1: vm,
                depth: n.depth + 1,
                ..n
            });
            stack[len].write(PeakNode {
                t0: tm,
                y0: ym,
                v0: vm,
                at0: at_m,
                depth: n.depth + 1,
                ..n
            });
            len += 2;
        }
        offer(&mut best, horizon, y_end);
        best
    }

    /// The depth at which the fast peak search starts (see
    /// [`Response::peak_search`]): the first at which the intervals' width
    /// `horizon / 2^depth` times the fastest rate of the motion (`wn`, `wf`
    /// or the fast mode's decay) is at most [`START_WIDTH`], where the first
    /// interval's verdict usually decides it; 0 when the root already is.
    fn start_depth(&self, horizon: f64) -> u32 {
        let rate = self.wn.max(self.osc.wf).max(self.h.modes.fastest_rate());
        let x = horizon * rate / START_WIDTH;
        if !(x > 1.0 && x < 1e300) {
            return 0;
        }
        // floor(log2 x) + 1 from the exponent (x is normal).
        let floor_log2 = ((x.to_bits() >> 52) & 0x7ff) as i64 - 1023;
        (floor_log2 + 1).clamp(0, i64::from(START_MAX_DEPTH)) as u32
    }

    /// Writes to `stack` the intervals that halving the `root` of a peak
    /// search down to `depth` along its left edge leaves, `[0, r]` on top,
    /// then `[r, 2r]`, `[2r, 4r]`, ... `[horizon/2, horizon]`, with
    /// `r = horizon / 2^depth`, and returns how many: the same intervals,
    /// with the same values at their ends (each one shift from 0, see
    /// [`Response::make_shifts`]), as the halving, without the verdicts of
    /// the intervals `[0, 2^j r]` above them, which intervals so wide all but
    /// never pass. Returns 0, leaving the root to the halving, for `depth` 0
    /// or when a value is not finite. Out of the search's loop, whose code it
    /// would otherwise slow.
    #[inline(never)]
    fn spine<Q: Factors>(
        &self,
        root: &PeakNode<Q>,
        depth: u32,
        horizon: f64,
        stack: &mut [MaybeUninit<PeakNode<Q>>; STACK_LEN],
        shifts: &mut SearchShifts<'_>,
    ) -> usize {
        if depth == 0 {
            return 0;
        }
        // The depths above the spine's start: 0..depth (depth <= 24).
        let depths = (1 << depth) - 1;
        if (shifts.known & depths) != depths {
            self.make_new_shifts(shifts, depths);
        }
        let mut right = *root;
        for (len, d) in (1..=depth).enumerate() {
            let at = root.at0.shifted(shifts.at(d - 1), self.undamped.is_some());
            let [y, v, ..] = self.values(&at);
            if !(y.is_finite() && v.is_finite()) {
                return 0;
            }
            let t = half_width(horizon, d - 1);
            stack[len].write(PeakNode {
                t0: t,
                y0: y,
                v0: v,
                at0: at,
                depth: d,
                ..right
            });
            right = PeakNode {
                t1: t,
                y1: y,
                v1: v,
                depth: d,
                ..*root
            };
        }
        stack[depth as usize].write(right);
        depth as usize + 1
    }

    /// Makes the shifts by the half-width at `depth` of the search of
    /// `shifts` (see [`SearchShifts`]), unless they are made: the basis's and
    /// the drive's in the sweep's caches (see [`Response::peak_with`]), the
    /// undamped drive's for this search.
    #[inline(always)]
    fn make_shifts(&self, shifts: &mut SearchShifts<'_>, depth: u32) {
        if shifts.known & (1 << depth) == 0 {
            self.make_new_shifts(shifts, 1 << depth);
        }
    }

    /// Makes the shifts at each depth whose bit is set in `depths`, some of
    /// which this search has not made (see [`Response::make_shifts`]): the
    /// caches' in one test each when they hold them all, as they mostly do.
    /// Out of the search's loop.
    #[inline(never)]
    fn make_new_shifts(&self, shifts: &mut SearchShifts<'_>, depths: u64) {
        shifts.drive.ensure(depths);
        if let Some(u) = shifts.undamped {
            for d in depths_of(depths & !shifts.known) {
                let r = half_width(shifts.horizon, d);
                shifts.own[d as usize].write(self.undamped_shift(&u, r));
            }
        } else {
            shifts.basis.ensure(depths);
        }
        shifts.known |= depths;
    }

    /// What the values at the midpoint of node `n` prove about its interval
    /// (the bounds `m` of `|y^(n)|` on it), and the midpoint's `[y, y']` for
    /// its halves: from the shifts by its depth's half-width when `shift` is
    /// given (the fast path), from the closed form otherwise. Out of the
    /// search's loop, which on the fast path rarely needs it.
    #[inline(never)]
    fn midpoint_verdict<Q: Factors>(
        &self,
        n: &PeakNode<Q>,
        shift: Option<Shift<'_>>,
        [m0, m1, m2, m3, m4]: [f64; 5],
        peak: f64,
        floor: f64,
    ) -> (Verdict, [f64; 2]) {
        let tm = 0.5 * (n.t0 + n.t1);
        let r = 0.5 * (n.t1 - n.t0);
        // What the values at the midpoint prove about the interval, each
        // value known to within `err`. Each test bounds a derivative's
        // change over the interval by Taylor's theorem, of first order
        // from the bound of the next derivative (`r m2` for y') or of
        // second order from the midpoint's next derivative and the
        // bound of the one after (`r |y''(tm)| + r² m3 / 2`), whichever
        // is smaller: near a zero of y'' (where |y| is smallest and y'
        // largest) the second is much the smaller.
        let verdict = |[ym, vm, am, jm]: [f64; 4], err: [f64; 4]| {
            // Upper bounds of |y''| and |y'''| at the midpoint.
            let a_hi = am.abs() + err[2] + SLACK * m2;
            let j_hi = jm.abs() + err[3] + SLACK * m3;
            // |v(t) - v(tm)| <= r min(m2, a_hi + r m3 / 2) on the
            // interval: no stationary point, so |y| is monotone and its
            // maximum is at a shared endpoint, which is 0, the horizon,
            // or covered by a neighbouring interval.
            if vm.abs() > r * m2.min(a_hi + 0.5 * r * m3) + SLACK * m1 + err[1] {
                return Verdict::Drop;
            }
            // Taylor bound on |y|: nothing here can beat the current peak,
            // or reach the value at the horizon.
            let curve = m2.min(a_hi + r * m3 / 3.0);
            let bound = ym.abs() + err[0] + r * (vm.abs() + err[1] + 0.5 * r * curve);
            if bound <= peak || bound < floor {
                return Verdict::Drop;
            }
            // |a(t) - a(tm)| <= r min(m3, j_hi + r m4 / 2): v is strictly
            // monotone, so it has at most one zero, bracketed by a sign
            // change or at an endpoint.
            if am.abs() > r * m3.min(j_hi + 0.5 * r * m4) + SLACK * m2 + err[2] {
                return Verdict::Monotone;
            }
            Verdict::Halve
        };
        let (mut values, mut err) = if let Some(shift) = shift {
            let (values, err, _) =
                self.shifted_values(&n.at0, shift, n.depth, n.t1, [m0, m1, m2, m3, m4]);
            (values, err)
        } else {
            let (values, [a_err, j_err], _) = self.eval4(tm);
            (values, [0.0, 0.0, a_err, j_err])
        };
        let mut decided = verdict(values, err);
        // Where only the shifts' allowance keeps a test from deciding, the
        // closed form decides instead.
        if shift.is_some()
            && decided == Verdict::Halve
            && verdict(values, [0.0; 4]) != Verdict::Halve
        {
            let (exact, [a_err, j_err], _) = self.eval4(tm);
            (values, err) = (exact, [0.0, 0.0, a_err, j_err]);
            decided = verdict(values, err);
        }
        (decided, [values[0], values[1]])
    }

    /// The steady state's coefficients `(p, q)`, `yp = p sin(wf t) + q cos(wf t)`,
    /// of a damped system (zero without force).
    fn steady(&self) -> (f64, f64) {
        match self.drive {
            Drive::Steady { p, q } => (p, q),
            _ => (0.0, 0.0),
        }
    }

    /// [`Response::start_as`] with the undamped drive's factors, for the
    /// tests.
    #[cfg(test)]
    pub(super) fn start(&self) -> SearchState {
        self.start_as()
    }

    /// The phase at `t = 0` (see [`SearchState`]), as a `SearchState<Q>`.
    fn start_as<Q: Factors>(&self) -> SearchState<Q> {
        if self.undamped.is_some() {
            return SearchState {
                b: [0.0, 1.0],
                p: [0.0, 1.0],
                d: [1.0; 2],
                q: Q::AT_ZERO,
            };
        }
        let (b, d) = self.h.modes.at_zero();
        SearchState {
            b,
            p: [0.0, 1.0],
            d,
            q: Q::AT_ZERO,
        }
    }

    /// `[y, y', y'', y''']` at the midpoint of an interval of the peak search at
    /// `depth`, ending at `t1`, with bounds `m` of `|y^(n)|` on it, by one
    /// shift from the phase `at0` at its left end; then the allowance for
    /// their error, and the midpoint's phase.
    ///
    /// The phase at depth `d` is the product of at most `d + 1` shifts, each
    /// rounding the basis and the drive's rotation by a few ulps of their
    /// bounds, hence `2 delta M_n` with `delta` from [`shift_error`] (the
    /// drive's `|p| + |q|` is at most `sqrt(2) |Y|`). The phase is that of the
    /// exact dyadic point, which differs from the float midpoint by at most
    /// [`time_drift`]: that times `M_(n+1)` more.
    pub(super) fn shifted_values<Q: Factors>(
        &self,
        at0: &SearchState<Q>,
        shift: Shift<'_>,
        depth: u32,
        t1: f64,
        m: [f64; 5],
    ) -> ([f64; 4], [f64; 4], SearchState<Q>) {
        let at = at0.shifted(shift, self.undamped.is_some());
        let delta = shift_error(depth);
        let dt = time_drift(depth, t1);
        let err = std::array::from_fn(|n| 2.0 * delta * m[n] + dt * m[n + 1]);
        (self.values(&at), err, at)
    }

    /// The shifts of a system by `r` (see [`SearchState::shifted`]), made as the
    /// search makes them.
    #[cfg(test)]
    pub(super) fn shift(&self, r: f64) -> OwnShift {
        let drive = sin_cos(self.osc.wf * r).into();
        let (basis, undamped) = match self.undamped {
            Some(u) => self.undamped_shift(&u, r),
            None => (self.h.modes.shift(r), [0.0; 5]),
        };
        OwnShift {
            basis,
            drive,
            undamped,
        }
    }

    /// The undamped drive's shifts by `r`: `b = [sin wn t, cos wn t]`
    /// rotates, with unit decay; so do `(sin s t, cos s t)`, and
    /// `(cos d t, sin(d t)/d)` by the sinc form of the same rotation, which
    /// stays exact to rounding as `d -> 0` (see [`SearchState::shifted`]).
    fn undamped_shift(&self, u: &UndampedDrive, r: f64) -> (BasisShift, [f64; 5]) {
        let (sr, cr) = sin_cos(self.wn * r);
        let (ss, cs) = sin_cos(u.s * r);
        let (cd, sd) = cos_sinc(u.d, r);
        (
            ([[cr, sr], [-sr, cr]], [1.0; 2]),
            [ss, cs, cd, sd, u.d * u.d * sd],
        )
    }

    /// `[y, y', y'', y''']` from the phase (see [`SearchState`]); for the undamped
    /// drive its cancellation-free form (see [`Response::eval`]) and the ODE.
    #[inline(always)]
    fn values<Q: Factors>(&self, at: &SearchState<Q>) -> [f64; 4] {
        if let Some(u) = self.undamped {
            let Oscillator { y0, v0, wf, .. } = self.osc;
            let wn = self.wn;
            let [sn, cn] = at.b;
            let [ss, cs, _, ts] = at.q.get();
            let y = y0 * cn + v0 * sn / wn + u.fm * (sn / wn - cs * ts) / (2.0 * u.s);
            let v = v0 * cn - y0 * wn * sn + u.fm * wf * ss * ts / (2.0 * u.s);
            let wn2 = wn * wn;
            return [
                y,
                v,
                u.fm * at.p[0] - wn2 * y,
                u.fm * wf * at.p[1] - wn2 * v,
            ];
        }
        let (p, q) = self.steady();
        let wf = self.osc.wf;
        let [s, c] = at.p;
        let yp = p * s + q * c;
        let vp = wf * (p * c - q * s);
        let h = |n: usize| self.h.coef[n][0] * at.b[0] + self.h.coef[n][1] * at.b[1];
        [
            yp + h(0),
            vp + h(1),
            h(2) - wf * wf * yp,
            h(3) - wf * wf * vp,
        ]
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
        self.settling_time_with(threshold, None)
    }

    /// [`Response::settling_time`] for the band of `guide`, the exit of a
    /// decaying oscillation refined from its table's estimate: the same
    /// root, in fewer evaluations.
    #[must_use]
    pub fn settling_time_guided(&self, guide: &SettlingGuide) -> Option<f64> {
        self.settling_time_with(guide.threshold(), guide.exit())
    }

    /// [`Response::settling_time`], from the estimates of `exit` if given.
    fn settling_time_with(&self, threshold: f64, exit: Option<&ExitTable>) -> Option<f64> {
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
        Some(self.h.last_exceedance_with(level, exit))
    }
}

/// The steady state `(yp, yp')` of `yp = p sin(wf t) + q cos(wf t)` from
/// `[sin wf t, cos wf t]`.
fn steady_state(p: f64, q: f64, wf: f64, [s, c]: [f64; 2]) -> (f64, f64) {
    (p * s + q * c, wf * (p * c - q * s))
}

/// The half-width `horizon / 2^(depth + 1)` of the peak search's intervals
/// at `depth` (exact: a power of two times `horizon`, for `depth < 1000`).
pub(super) fn half_width(horizon: f64, depth: u32) -> f64 {
    horizon * f64::from_bits(u64::from(1022 - depth.min(1000)) << 52)
}

/// The relative error of the peak search's shifted values at `depth`,
/// against the bounds (see [`Response::shifted_values`]).
pub(super) fn shift_error(depth: u32) -> f64 {
    SHIFT_ULPS * f64::EPSILON * f64::from(depth + 3)
}

/// The errors `[ey, ev]` of the end data (see [`Ends`]) of an interval at
/// `depth` on which `m` bounds `|y|`, `|y'|` and `|y''|`: each end is the
/// horizon, 0, or the shifted midpoint of an interval above it, so its values
/// carry at most [`Response::shifted_values`]' allowance at `depth`, with the
/// time drift of a point no later than the horizon.
pub(super) fn end_error(depth: u32, horizon: f64, m: [f64; 3]) -> [f64; 2] {
    let delta = 2.0 * shift_error(depth);
    let dt = time_drift(depth, horizon);
    [delta * m[0] + dt * m[1], delta * m[1] + dt * m[2]]
}

/// A bound on how far the float midpoint at `depth` of an interval ending at
/// `t1` lies from the exact dyadic point whose phase the shifts give. Each
/// halving rounds `(t0 + t1) / 2` once, by half an ulp of `t1` at most, on
/// top of the mean of its ends' offsets, so the offsets grow by at most
/// `eps t1` a level: `(depth + 4) eps t1` covers them with room.
pub(super) fn time_drift(depth: u32, t1: f64) -> f64 {
    f64::from(depth + 4) * f64::EPSILON * t1
}

#[cfg(test)]
thread_local! {
    /// How many times this thread has called [`Response::velocity_derivatives`]
    /// (for the tests).
    pub(super) static VELOCITY_EVALS: std::cell::Cell<u64> = const { std::cell::Cell::new(0) };
}

/// Where the peak search stands at an interval's left end, for the shifted
/// evaluation: the basis `b`, the drive's `p = [sin wf t, cos wf t]` and the
/// decay factors `d` at `t`. For the undamped drive `b` is
/// `[sin wn t, cos wn t]`, `d` is 1 and `q` holds its other factors,
/// `[sin s t, cos s t, cos d t, sin(d t)/d]` (see [`UndampedDrive`]); the
/// other searches' phases leave them out (`Q = ()`, see [`Factors`]).
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct SearchState<Q = [f64; 4]> {
    b: [f64; 2],
    p: [f64; 2],
    d: [f64; 2],
    q: Q,
}

/// The undamped drive's factors in a [`SearchState`]: `[f64; 4]`, or `()` in the
/// phases of the other searches, which do not use them and so do not carry
/// them from node to node.
pub(super) trait Factors: Copy + Default + std::fmt::Debug {
    /// The factors at `t = 0`.
    const AT_ZERO: Self;

    /// The factors at `t + r` from those at `t` and the undamped drive's
    /// shifts by `r` (see [`Shift`]).
    fn shifted(&self, s: &[f64; 5]) -> Self;

    /// `[sin s t, cos s t, cos d t, sin(d t)/d]` (zeros when left out).
    fn get(&self) -> [f64; 4];
}

impl Factors for () {
    const AT_ZERO: Self = ();

    fn shifted(&self, _: &[f64; 5]) -> Self {}

    fn get(&self) -> [f64; 4] {
        unreachable!("only the undamped drive reads its factors")
    }
}

impl Factors for [f64; 4] {
    const AT_ZERO: Self = [0.0, 1.0, 1.0, 0.0];

    // cos(d (t + r)) = cos cos - d² (sin/d)(sin/d), and
    // sin(d (t + r))/d = (sin/d) cos + cos (sin/d).
    #[inline(always)]
    fn shifted(&self, &[ssr, csr, cdr, sdr, d2sdr]: &[f64; 5]) -> Self {
        let [ss, cs, cd, sd] = *self;
        [
            ss * csr + cs * ssr,
            cs * csr - ss * ssr,
            cd * cdr - sd * d2sdr,
            sd * cdr + cd * sdr,
        ]
    }

    fn get(&self) -> [f64; 4] {
        *self
    }
}

impl<Q: Factors> SearchState<Q> {
    /// The decay factors at `t`.
    #[cfg(test)]
    pub(super) fn decay(&self) -> [f64; 2] {
        self.d
    }

    /// The phase at `t + r` from the phase at `t` and the shifts by `r`;
    /// `q` is shifted only for the `undamped` drive, which alone uses it.
    #[inline(always)]
    fn shifted(&self, s: Shift<'_>, undamped: bool) -> Self {
        let ([[m00, m01], [m10, m11]], decay) = *s.basis;
        let [b0, b1] = self.b;
        let [sn, cs] = self.p;
        let [sr, cr] = *s.drive;
        Self {
            b: [m00 * b0 + m01 * b1, m10 * b0 + m11 * b1],
            p: [sn * cr + cs * sr, cs * cr - sn * sr],
            d: [self.d[0] * decay[0], self.d[1] * decay[1]],
            q: if undamped {
                self.q.shifted(s.undamped)
            } else {
                self.q
            },
        }
    }
}

/// The shifts by one half-width `r`: the basis matrix of [`Modes::shift`]
/// and its decay factors (for the undamped drive, the rotation of
/// `[sin wn t, cos wn t]` with unit decay, see [`Response::undamped_shift`]),
/// and the drive's rotation `[sin wf r, cos wf r]`, where the search keeps
/// them (see [`SearchShifts`]).
#[derive(Clone, Copy, Debug)]
pub(super) struct Shift<'a> {
    basis: &'a BasisShift,
    drive: &'a [f64; 2],
    /// The undamped drive's `[sin s r, cos s r, cos d r, sin(d r)/d,
    /// d² sin(d r)/d]` (zeros for the others, whose phases do not use them).
    undamped: &'a [f64; 5],
}

/// A [`Shift`] of its own, for the tests.
#[cfg(test)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct OwnShift {
    basis: BasisShift,
    drive: [f64; 2],
    undamped: [f64; 5],
}

#[cfg(test)]
impl OwnShift {
    /// The shift, as the search reads it.
    pub(super) fn view(&self) -> Shift<'_> {
        Shift {
            basis: &self.basis,
            drive: &self.drive,
            undamped: &self.undamped,
        }
    }
}

/// The shifts of one peak search by the half-widths `horizon / 2^(d+1)` of
/// its depths `d`: the basis's and the drive's in the sweep's caches, which
/// rows share, and the undamped drive's, which are the row's own. Bit `d` of
/// `known` is set once those of depth `d` are made (see
/// [`Response::make_shifts`]), and only then are they read.
pub(super) struct SearchShifts<'c> {
    basis: &'c mut BasisShifts,
    drive: &'c mut DriveShifts,
    horizon: f64,
    known: u64,
    /// The undamped drive, whose shifts are kept in `own`.
    undamped: Option<UndampedDrive>,
    own: [MaybeUninit<(BasisShift, [f64; 5])>; STACK_LEN],
}

// `SearchShifts::known` has a bit for every depth a search can reach.
const _: () = assert!(STACK_LEN <= 64);
// The spine's mask of depths `0..START_MAX_DEPTH` fits a `u64`.
const _: () = assert!(START_MAX_DEPTH < 64);

impl<'c> SearchShifts<'c> {
    /// The shifts of a search of `r` over `horizon`, none made yet, with the
    /// sweep's caches `basis` and `drive` keyed to it.
    fn new(
        r: &Response,
        horizon: f64,
        basis: &'c mut BasisShifts,
        drive: &'c mut DriveShifts,
    ) -> Self {
        basis.prepare(&r.h.modes, horizon);
        drive.prepare(r.osc.wf, horizon);
        Self {
            basis,
            drive,
            horizon,
            known: 0,
            undamped: r.undamped,
            own: [const { MaybeUninit::uninit() }; STACK_LEN],
        }
    }

    /// The shifts at `depth`, which [`Response::make_shifts`] made.
    ///
    /// # Panics
    /// When it did not.
    #[inline(always)]
    fn at(&self, depth: u32) -> Shift<'_> {
        assert!(self.known & (1 << depth) != 0, "shifts made first");
        let drive = self.drive.at(depth);
        if self.undamped.is_some() {
            // SAFETY: bit `depth` of `known` is set only by
            // `make_new_shifts`, just after it writes `own[depth]` when
            // `undamped` is set.
            let (basis, undamped) = unsafe { self.own[depth as usize].assume_init_ref() };
            Shift {
                basis,
                drive,
                undamped,
            }
        } else {
            Shift {
                basis: self.basis.at(depth),
                drive,
                undamped: &[0.0; 5],
            }
        }
    }
}

/// An interval of the peak search, with `y` and `y'` at both ends and the
/// phase at its left end.
#[derive(Clone, Copy, Debug, Default)]
struct PeakNode<Q> {
    t0: f64,
    y0: f64,
    v0: f64,
    t1: f64,
    y1: f64,
    v1: f64,
    at0: SearchState<Q>,
    depth: u32,
}

/// What one node of the peak search proves about its interval.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Verdict {
    /// Nothing in it can be the peak.
    Drop,
    /// `y'` is strictly monotone on it: at most one extremum, refined if
    /// bracketed.
    Monotone,
    /// Undecided: halve it.
    Halve,
}
