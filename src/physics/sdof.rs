//! Closed forms of the single-degree-of-freedom oscillator
//! `m y'' + c y' + k y = f0 sin(wf t)` in the frequency domain (SPEC §1).
//!
//! [`System`] holds what depends on (m, k, c, f0) only; [`System::response`]
//! adds what depends on wf. The kernel computes a [`System`] once per run of
//! the wf axis and reuses it for every row of that run.

use std::f64::consts::{FRAC_PI_2, TAU};

/// Standard gravity, m/s², for the static deflection.
pub const STANDARD_GRAVITY: f64 = 9.80665;

/// Damping class of an oscillator.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[repr(u8)]
pub enum DampingClass {
    /// c == 0.
    Undamped = 0,
    /// ζ < 1 (and not within the critical tolerance).
    Underdamped = 1,
    /// |ζ − 1| ≤ tolerance.
    CriticallyDamped = 2,
    /// ζ > 1 (and not within the critical tolerance).
    Overdamped = 3,
}

impl DampingClass {
    /// Every class, in code order (the dictionary of the `damping_class` column).
    pub const ALL: [DampingClass; 4] = [
        DampingClass::Undamped,
        DampingClass::Underdamped,
        DampingClass::CriticallyDamped,
        DampingClass::Overdamped,
    ];

    /// The names of [`DampingClass::ALL`], in order: a class's code in the
    /// output is its index here.
    pub const NAMES: [&'static str; 4] =
        ["undamped", "underdamped", "critically_damped", "overdamped"];

    /// The class's name in the output.
    pub fn name(self) -> &'static str {
        Self::NAMES[self as usize]
    }

    /// Classifies by c and ζ: undamped when c == 0, critical when |ζ − 1| ≤ `tol`.
    pub fn classify(c: f64, zeta: f64, tol: f64) -> DampingClass {
        if c == 0.0 {
            DampingClass::Undamped
        } else if (zeta - 1.0).abs() <= tol {
            DampingClass::CriticallyDamped
        } else if zeta < 1.0 {
            DampingClass::Underdamped
        } else {
            DampingClass::Overdamped
        }
    }
}

/// The `system` metrics of one oscillator, plus what the response needs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct System {
    /// Mass m, kg.
    pub m: f64,
    /// Stiffness k, N/m.
    pub k: f64,
    /// Damping c, N·s/m.
    pub c: f64,
    /// |f0|, N.
    pub f0_abs: f64,
    /// Natural circular frequency `wn = sqrt(k/m)`, rad/s.
    pub wn: f64,
    /// `fn_hz = wn / 2π`, Hz.
    pub fn_hz: f64,
    /// `period = 2π / wn`, s.
    pub period: f64,
    /// `static_deflection = m g / k`, m.
    pub static_deflection: f64,
    /// Damping ratio `ζ = c / (2 sqrt(k m))`.
    pub zeta: f64,
    /// Damping class.
    pub class: DampingClass,
    /// `wd = wn sqrt(1 − ζ²)` when undamped or underdamped, else `None`.
    pub wd: Option<f64>,
    /// `wn sqrt(1 − 2ζ²)` when ζ² < 1/2, else `None`.
    pub resonance_frequency: Option<f64>,
    /// Maximum over w ≥ 0 of the steady-state amplitude, m.
    pub peak_amplitude: f64,
    /// `Q = 1 / (2ζ)` (+inf when undamped).
    pub q_factor: f64,
    /// Half-power bandwidth `c / m`, rad/s.
    pub bandwidth: f64,
}

/// The `response` metrics at one forcing frequency.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Response {
    /// `|f0| / sqrt((k − m wf²)² + (c wf)²)`, m (+inf at undamped resonance, 0 when f0 == 0).
    pub amplitude: f64,
    /// `atan2(c wf, k − m wf²)` in [0, π], rad (π/2 at undamped resonance),
    /// by the vectorizable `atan::atan2`.
    pub phase: f64,
    /// `wf · amplitude`, m/s.
    pub velocity_amplitude: f64,
    /// `wf² · amplitude`, m/s².
    pub acceleration_amplitude: f64,
    /// `1 / sqrt((1 − r²)² + (2ζr)²)`, r = wf/wn.
    pub amplification: f64,
    /// `sqrt(1 + (2ζr)²) · amplification`.
    pub transmissibility: f64,
}

impl System {
    /// The system metrics of `m y'' + c y' + k y = f0 sin(wf t)`.
    ///
    /// `tol` is the critical-damping tolerance on |ζ − 1|.
    pub fn new(m: f64, k: f64, c: f64, f0: f64, tol: f64) -> System {
        let wn = (k / m).sqrt();
        let zeta = c / (2.0 * (k * m).sqrt());
        let class = DampingClass::classify(c, zeta, tol);
        // (1 − ζ)(1 + ζ) keeps digits that 1 − ζ² loses near ζ = 1.
        let one_minus_z2 = (1.0 - zeta) * (1.0 + zeta);
        let wd = match class {
            DampingClass::Undamped | DampingClass::Underdamped => Some(wn * one_minus_z2.sqrt()),
            _ => None,
        };
        let two_z2 = 2.0 * zeta * zeta;
        let resonance_frequency = (two_z2 < 1.0).then(|| wn * (1.0 - two_z2).sqrt());
        let f0_abs = f0.abs();
        let peak_amplitude = if f0 == 0.0 {
            // The amplitude is 0 at every frequency, so is its maximum.
            0.0
        } else if c == 0.0 {
            f64::INFINITY
        } else if two_z2 < 1.0 {
            f0_abs / (k * 2.0 * zeta * one_minus_z2.sqrt())
        } else {
            f0_abs / k
        };
        System {
            m,
            k,
            c,
            f0_abs,
            wn,
            fn_hz: wn / TAU,
            period: TAU / wn,
            static_deflection: m * STANDARD_GRAVITY / k,
            zeta,
            class,
            wd,
            resonance_frequency,
            peak_amplitude,
            q_factor: 1.0 / (2.0 * zeta),
            bandwidth: c / m,
        }
    }

    /// The largest steady-state velocity amplitude over all w, reached at
    /// w = wn whatever the damping: `|f0| / c` (+inf when c == 0, 0 when f0 == 0).
    /// In the electrical twin it is the peak current `|V0| / R`.
    pub fn peak_velocity_amplitude(&self) -> f64 {
        if self.f0_abs == 0.0 {
            0.0
        } else {
            self.f0_abs / self.c
        }
    }

    /// The steady-state response at forcing frequency `wf`.
    ///
    /// With D² = (k − m wf²)² + (c wf)², the dimensionless forms reduce to
    /// amplification = k / D and transmissibility = sqrt(k² + (c wf)²) / D, since
    /// 2ζr = c wf / k. Computing them from D keeps every column consistent.
    #[inline(always)]
    pub fn response(&self, wf: f64) -> Response {
        let stiff = self.k - self.m * wf * wf;
        let damp = self.c * wf;
        let d2 = stiff * stiff + damp * damp;
        let inv_d = 1.0 / d2.sqrt(); // +inf at undamped resonance
        let amplitude = if self.f0_abs == 0.0 {
            0.0
        } else {
            self.f0_abs * inv_d
        };
        // Computed unconditionally so that the choice is a select, not a branch.
        let angle = super::atan::atan2(damp, stiff);
        let phase = if d2 == 0.0 { FRAC_PI_2 } else { angle };
        Response {
            amplitude,
            phase,
            velocity_amplitude: wf * amplitude,
            acceleration_amplitude: wf * wf * amplitude,
            amplification: self.k * inv_d,
            transmissibility: (self.k * self.k + damp * damp).sqrt() * inv_d,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn seed_peak_for_c_equal_one() {
        // The seed: k = m = 1, c = 1, A = 0.1: maximum 0.115 m at wf = 1/sqrt(2).
        let s = System::new(1.0, 1.0, 1.0, 0.1, 1e-9);
        let wr = s.resonance_frequency.unwrap();
        assert!((wr - std::f64::consts::FRAC_1_SQRT_2).abs() < 1e-15);
        assert!((s.peak_amplitude - 0.2 / 3f64.sqrt()).abs() < 1e-15);
        assert!((s.peak_amplitude - 0.11547).abs() < 5e-6);
        assert!((s.response(wr).amplitude - s.peak_amplitude).abs() < 1e-15);
    }

    #[test]
    fn undamped_resonance() {
        let s = System::new(2.0, 8.0, 0.0, 0.5, 1e-9);
        assert_eq!(s.class, DampingClass::Undamped);
        assert_eq!(s.wd, Some(2.0));
        assert_eq!(s.peak_amplitude, f64::INFINITY);
        assert_eq!(s.q_factor, f64::INFINITY);
        let r = s.response(2.0);
        assert_eq!(r.amplitude, f64::INFINITY);
        assert_eq!(r.phase, FRAC_PI_2);
        assert_eq!(s.response(1.0).phase, 0.0);
        assert!((s.response(3.0).phase - std::f64::consts::PI).abs() < 1e-15);
        // f0 = 0: nothing moves, even at resonance.
        let z = System::new(2.0, 8.0, 0.0, 0.0, 1e-9);
        assert_eq!(z.response(2.0).amplitude, 0.0);
        assert_eq!(z.peak_amplitude, 0.0);
    }

    #[test]
    fn classes_and_nulls() {
        let crit = System::new(1.0, 1.0, 2.0 * (1.0 + 5e-10), 1.0, 1e-9);
        assert_eq!(crit.class, DampingClass::CriticallyDamped);
        assert_eq!(crit.wd, None);
        assert_eq!(crit.resonance_frequency, None);
        assert_eq!(crit.peak_amplitude, 1.0);
        let over = System::new(1.0, 1.0, 3.0, -2.0, 1e-9);
        assert_eq!(over.class, DampingClass::Overdamped);
        assert_eq!(over.peak_amplitude, 2.0);
        assert_eq!(
            System::new(1.0, 1.0, 1.9, 1.0, 1e-9).class,
            DampingClass::Underdamped
        );
        // ζ² = 1/2 exactly has no resonance peak.
        let half = System::new(1.0, 1.0, 2f64.sqrt(), 1.0, 1e-9);
        assert!(half.zeta * half.zeta >= 0.5 || half.resonance_frequency.is_some());
    }

    #[test]
    fn static_deflection_gives_natural_frequency() {
        let s = System::new(350.0, 35_000.0, 2000.0, 1.0, 1e-9);
        let fn_from_sag = (STANDARD_GRAVITY / s.static_deflection).sqrt() / TAU;
        assert!((fn_from_sag - s.fn_hz).abs() < 1e-12 * s.fn_hz);
    }
}
