//! Chains of n masses (1 ≤ n ≤ [`MAX_DOFS`]): mass i tied to mass i − 1 by a
//! spring k_i and a damper c_i, mass 0 being the ground, driven by a force
//! f0 sin(wf t) on one mass or by the ground moving as u0 sin(wf t).
//!
//! The grid gives `dofs`, `excitation`, `forced_mass` and `damping` at its
//! top level; the parameters and columns depend on n, the excitation and
//! how the damping is given ([`Damping`]: dashpots c1..cn, `modal_zeta`, or
//! Rayleigh's `alpha` and `beta`), so each (n, excitation, damping) has its
//! own [`ModelDef`], built once on first use. Rows run in the order of the
//! parameters as listed: m1..mn, k1..kn, the damping's, f0 (or u0), wf.
//!
//! Columns, one per mode r or per mass j (1-based):
//!
//! - `system`: `wn_r` (undamped natural frequencies, ascending), `zeta_r`,
//!   `wd_r`, `damping_class_r` (the damped modes, ordered by |λ|),
//!   `peak_amplitude_j`, `resonance_frequency_j`, `resonance_count_j`;
//! - `response`: `amplitude_j`, `phase_j`, and with a moving ground
//!   `transmissibility_j`.
//!
//! The time-domain groups and the trajectory table do not exist for chains.

use std::sync::OnceLock;

use crate::columns::{Alias, Metric, ModelDef, ParameterSpec, Rule, view_at};

/// The most masses a chain may have.
pub const MAX_DOFS: usize = 16;

/// How a chain is driven.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Excitation {
    /// A force f0 sin(wf t) on one mass (`forced_mass`).
    Force,
    /// The ground moving as u0 sin(wf t) under mass 1.
    Base,
}

impl Excitation {
    /// The name used in grid files (`excitation = "..."`).
    pub fn name(self) -> &'static str {
        match self {
            Excitation::Force => "force",
            Excitation::Base => "base",
        }
    }

    /// Looks an excitation up by its grid-file name.
    pub fn from_name(name: &str) -> Option<Excitation> {
        [Excitation::Force, Excitation::Base]
            .into_iter()
            .find(|e| e.name() == name)
    }
}

/// How a chain's damping is given (`damping = "..."`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum Damping {
    /// Dashpots c1..cn beside the springs (the default).
    #[default]
    Dashpots,
    /// The ratio `modal_zeta` in every mode: C = M Φ diag(2ζω_r) Φᵀ M.
    Modal,
    /// Rayleigh's C = αM + βK, from `alpha` and `beta`.
    Rayleigh,
}

impl Damping {
    /// Every way, in the order the messages list them.
    pub const ALL: [Damping; 3] = [Damping::Dashpots, Damping::Modal, Damping::Rayleigh];

    /// The name used in grid files (`damping = "..."`).
    pub fn name(self) -> &'static str {
        match self {
            Damping::Dashpots => "dashpots",
            Damping::Modal => "modal",
            Damping::Rayleigh => "rayleigh",
        }
    }

    /// Looks a way up by its grid-file name.
    pub fn from_name(name: &str) -> Option<Damping> {
        Damping::ALL.into_iter().find(|d| d.name() == name)
    }

    /// The parameters that give the damping, after m1..mn and k1..kn, for
    /// a chain of n masses.
    pub fn parameters(self, n: usize) -> Vec<String> {
        match self {
            Damping::Dashpots => (1..=n).map(|i| format!("c{i}")).collect(),
            Damping::Modal => vec!["modal_zeta".into()],
            Damping::Rayleigh => vec!["alpha".into(), "beta".into()],
        }
    }
}

/// What a chain grid says of its chain, besides the parameters.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct ChainSpec {
    /// Number of masses n.
    pub dofs: usize,
    /// How it is driven.
    pub excitation: Excitation,
    /// The mass the force acts on, 1..=n (1 with a moving ground).
    pub forced_mass: usize,
    /// How its damping is given.
    pub damping: Damping,
}

impl Default for ChainSpec {
    fn default() -> Self {
        ChainSpec {
            dofs: 1,
            excitation: Excitation::Force,
            forced_mass: 1,
            damping: Damping::Dashpots,
        }
    }
}

/// The definition of an n-mass chain driven by `excitation`, its damping
/// given as `damping` says.
///
/// # Panics
///
/// If `dofs` is not in 1..=[`MAX_DOFS`].
pub fn def(dofs: usize, excitation: Excitation, damping: Damping) -> &'static ModelDef {
    static DEFS: OnceLock<Vec<ModelDef>> = OnceLock::new();
    assert!(
        (1..=MAX_DOFS).contains(&dofs),
        "a chain has 1..={MAX_DOFS} masses"
    );
    let defs = DEFS.get_or_init(|| {
        (1..=MAX_DOFS)
            .flat_map(|n| {
                Damping::ALL.into_iter().flat_map(move |d| {
                    [
                        build(n, Excitation::Force, d),
                        build(n, Excitation::Base, d),
                    ]
                })
            })
            .collect()
    });
    let at = Damping::ALL.iter().position(|&d| d == damping).unwrap_or(0);
    &defs[6 * (dofs - 1) + 2 * at + usize::from(excitation == Excitation::Base)]
}

/// The index of parameter `m_i`, `k_i` or `c_i` (i 1-based) in a chain of n.
pub fn parameter_index(kind: char, i: usize, n: usize) -> usize {
    let block = match kind {
        'm' => 0,
        'k' => 1,
        'c' => 2,
        _ => panic!("chain parameters are m, k and c"),
    };
    block * n + i - 1
}

/// A string that lives as long as the program (the definitions are built
/// once, so this is bounded).
fn leak(s: String) -> &'static str {
    Box::leak(s.into_boxed_str())
}

fn build(n: usize, excitation: Excitation, damping: Damping) -> ModelDef {
    let base = excitation == Excitation::Base;
    let mut parameters = Vec::with_capacity(3 * n + 2);
    for i in 1..=n {
        parameters.push(ParameterSpec::new(
            leak(format!("m{i}")),
            "kg",
            None,
            Rule::Positive,
            leak(format!("mass {i}")),
        ));
    }
    // What link i joins: the ground and mass 1, or masses i − 1 and i.
    let between = |i: usize| match i {
        1 => "the ground and mass 1".to_owned(),
        _ => format!("mass {} and mass {i}", i - 1),
    };
    for i in 1..=n {
        let doc = format!("spring stiffness between {}", between(i));
        let name = leak(format!("k{i}"));
        parameters.push(ParameterSpec::new(
            name,
            "N/m",
            None,
            Rule::Positive,
            leak(doc),
        ));
    }
    match damping {
        Damping::Dashpots => {
            for i in 1..=n {
                let doc = format!("viscous damping between {}", between(i));
                let name = leak(format!("c{i}"));
                let rule = Rule::NonNegative;
                parameters.push(ParameterSpec::new(
                    name,
                    "N·s/m",
                    Some(0.0),
                    rule,
                    leak(doc),
                ));
            }
        }
        Damping::Modal => parameters.push(ParameterSpec::new(
            "modal_zeta",
            "",
            None,
            Rule::NonNegative,
            "the damping ratio of every mode",
        )),
        Damping::Rayleigh => {
            parameters.push(ParameterSpec::new(
                "alpha",
                "1/s",
                Some(0.0),
                Rule::NonNegative,
                "Rayleigh's mass-proportional damping: C = alpha M + beta K",
            ));
            parameters.push(ParameterSpec::new(
                "beta",
                "s",
                Some(0.0),
                Rule::NonNegative,
                "Rayleigh's stiffness-proportional damping: C = alpha M + beta K",
            ));
        }
    }
    parameters.push(if base {
        ParameterSpec::new(
            "u0",
            "m",
            Some(1.0),
            Rule::Finite,
            "ground displacement amplitude",
        )
    } else {
        ParameterSpec::new(
            "f0",
            "N",
            Some(1.0),
            Rule::Finite,
            "forcing amplitude (on forced_mass)",
        )
    });
    parameters.push(
        ParameterSpec::new(
            "wf",
            "rad/s",
            Some(0.0),
            Rule::NonNegative,
            "forcing circular frequency",
        )
        .with_alias(F_HZ),
    );

    let mut metrics = Vec::new();
    // The column of mode or mass `number` (1-based), in the next buffer.
    let mut add = |metric, number: usize, name: String, unit, doc: String| {
        let slot = metrics.len();
        metrics.push(view_at(
            metric,
            slot,
            number - 1,
            leak(name),
            unit,
            leak(doc),
        ));
    };
    for r in 1..=n {
        add(
            Metric::ModeWn,
            r,
            format!("wn_{r}"),
            "rad/s",
            format!("undamped natural frequency {r}, ascending: sqrt of the eigenvalues of (K, M)"),
        );
    }
    for r in 1..=n {
        add(
            Metric::ModeZeta,
            r,
            format!("zeta_{r}"),
            "",
            format!("damping ratio −Re λ/|λ| of damped mode {r} (modes by |λ|)"),
        );
    }
    for r in 1..=n {
        add(
            Metric::ModeWd,
            r,
            format!("wd_{r}"),
            "rad/s",
            format!("damped frequency |Im λ| of mode {r}; null when its poles are real"),
        );
    }
    for r in 1..=n {
        add(
            Metric::ModeClass,
            r,
            format!("damping_class_{r}"),
            "",
            format!("mode {r}: undamped, underdamped, critically_damped or overdamped"),
        );
    }
    for j in 1..=n {
        add(
            Metric::MassPeakAmplitude,
            j,
            format!("peak_amplitude_{j}"),
            "m",
            format!(
                "maximum over wf ≥ 0 of mass {j}'s steady-state amplitude (exact); +inf when an undamped mode is excited"
            ),
        );
    }
    for j in 1..=n {
        add(
            Metric::MassResonanceFrequency,
            j,
            format!("resonance_frequency_{j}"),
            "rad/s",
            format!("where peak_amplitude_{j} is; null when it is at wf = 0"),
        );
    }
    for j in 1..=n {
        add(
            Metric::MassResonanceCount,
            j,
            format!("resonance_count_{j}"),
            "",
            format!("number of local maxima of mass {j}'s amplitude over wf > 0 (a whole number)"),
        );
    }
    let drive = if base { "the ground" } else { "the force" };
    for j in 1..=n {
        add(
            Metric::MassAmplitude,
            j,
            format!("amplitude_{j}"),
            "m",
            format!(
                "steady-state amplitude of mass {j} at wf, |X_{j}| of (K − wf²M + i·wf·C) X = F"
            ),
        );
    }
    for j in 1..=n {
        add(
            Metric::MassPhase,
            j,
            format!("phase_{j}"),
            "rad",
            format!("lag of mass {j} behind {drive}, in (−π, π]"),
        );
    }
    if base {
        for j in 1..=n {
            add(
                Metric::MassTransmissibility,
                j,
                format!("transmissibility_{j}"),
                "",
                format!("amplitude_{j} / abs(u0)"),
            );
        }
    }
    let relative = if base { " relative to the ground" } else { "" };
    let random: [(Metric, &str, &str, String); 5] = [
        (
            Metric::RmsDisplacement,
            "rms_displacement",
            "m",
            format!("stationary RMS displacement{relative} under the [random] input"),
        ),
        (
            Metric::RmsVelocity,
            "rms_velocity",
            "m/s",
            format!(
                "stationary RMS velocity ({}absolute on a road)",
                if base { "relative under a ground acceleration, " } else { "" }
            ),
        ),
        (
            Metric::RmsAcceleration,
            "rms_acceleration",
            "m/s²",
            "stationary RMS absolute acceleration; null where the white noise acts directly (the forced mass)".to_owned(),
        ),
        (
            Metric::ZeroUpcrossingRate,
            "zero_upcrossing_rate",
            "1/s",
            "mean rate of up-crossings of zero by the displacement; null when infinite (on a road)".to_owned(),
        ),
        (
            Metric::ExpectedPeak,
            "expected_peak",
            "m",
            "Davenport's expected largest displacement peak over [random] duration".to_owned(),
        ),
    ];
    for (metric, name, unit, doc) in random {
        for j in 1..=n {
            add(
                metric,
                j,
                format!("{name}_{j}"),
                unit,
                format!("mass {j}: {doc}"),
            );
        }
    }
    // The modes group: per mode r (by ascending wn_r), its shape at every
    // mass (view index (r − 1)·MAX_DOFS + (j − 1)), then its masses.
    let influence = if base {
        "ι = ones (the ground's motion)"
    } else {
        "ι = the unit vector of forced_mass"
    };
    for r in 1..=n {
        for j in 1..=n {
            // `add` takes the 1-based number whose index is one less.
            add(
                Metric::ModeShape,
                (r - 1) * MAX_DOFS + j,
                format!("mode_shape_{r}_{j}"),
                "",
                format!(
                    "undamped mode {r} (of wn_{r}) at mass {j}, scaled to a largest component of +1"
                ),
            );
        }
    }
    for r in 1..=n {
        add(
            Metric::ModalMass,
            r,
            format!("modal_mass_{r}"),
            "kg",
            format!(
                "φ_{r}ᵀ M φ_{r} of the scaled mode shape (divide mode_shape_{r}_j by its square root to mass-normalise)"
            ),
        );
    }
    for r in 1..=n {
        add(
            Metric::ParticipationFactor,
            r,
            format!("participation_factor_{r}"),
            "",
            format!("Γ_{r} = φ_{r}ᵀ M ι / φ_{r}ᵀ M φ_{r}, {influence}"),
        );
    }
    for r in 1..=n {
        add(
            Metric::EffectiveMass,
            r,
            format!("effective_mass_{r}"),
            "kg",
            format!(
                "Γ_{r}² φ_{r}ᵀ M φ_{r}; under the ground's motion the effective masses sum to the total mass"
            ),
        );
    }
    // The peaks group: every local maximum p (ascending in wf) of mass j,
    // at most 2n − 1 of them (view index (j − 1)·2·MAX_DOFS + (p − 1)).
    for (metric, name, unit, what) in [
        (
            Metric::LocalPeakFrequency,
            "resonance_frequency",
            "rad/s",
            "where",
        ),
        (
            Metric::LocalPeakAmplitude,
            "peak_amplitude",
            "m",
            "the amplitude at",
        ),
    ] {
        for j in 1..=n {
            for p in 1..=2 * n - 1 {
                add(
                    metric,
                    (j - 1) * 2 * MAX_DOFS + p,
                    format!("{name}_{j}_{p}"),
                    unit,
                    format!(
                        "{what} mass {j}'s local maximum {p} (ascending in wf) of its amplitude is; null beyond resonance_count_{j}"
                    ),
                );
            }
        }
    }
    let slots = metrics.len();
    ModelDef {
        name: "chain",
        summary: "a chain of masses, springs and dampers",
        parameters: Box::leak(parameters.into_boxed_slice()),
        metrics: Box::leak(metrics.into_boxed_slice()),
        trajectory: &[],
        twin: None,
        to_chain: None,
        slots,
        time_domain: false,
        check_axes: |_| Ok(()),
    }
}

/// The mass, damping and stiffness matrices of a chain, as ndarray arrays.
#[derive(Clone, Debug, PartialEq)]
pub struct Matrices {
    /// M = diag(m_1..m_n), kg.
    pub m: ndarray::Array2<f64>,
    /// C: c_i + c_{i+1} on the diagonal, −c_{i+1} beside it, N·s/m.
    pub c: ndarray::Array2<f64>,
    /// K: k_i + k_{i+1} on the diagonal, −k_{i+1} beside it, N/m.
    pub k: ndarray::Array2<f64>,
}

/// M, C and K of a chain from a row's parameters in row order
/// (m_1..m_n, k_1..k_n, c_1..c_n, and optionally the drive, which they do
/// not involve): the equations of motion M x'' + C x' + K x = F.
///
/// ```
/// let mats = msd_sweep::models::chain::matrices(&[1.0, 2.0, 10.0, 20.0, 0.1, 0.2]);
/// assert_eq!(mats.k, ndarray::array![[30.0, -20.0], [-20.0, 20.0]]);
/// assert_eq!(mats.m, ndarray::array![[1.0, 0.0], [0.0, 2.0]]);
/// ```
///
/// # Panics
/// When the length is not 3n or 3n + 1 for some n in 1..=[`MAX_DOFS`].
pub fn matrices(params: &[f64]) -> Matrices {
    let n = params.len() / 3;
    assert!(
        (1..=MAX_DOFS).contains(&n) && params.len() - 3 * n <= 1,
        "a chain's parameters are m_1..m_n, k_1..k_n, c_1..c_n (and the drive)"
    );
    let (m, k, c) = (&params[..n], &params[n..2 * n], &params[2 * n..3 * n]);
    let tridiagonal = |v: &[f64]| {
        ndarray::Array2::from_shape_fn((n, n), |(i, j)| {
            let beyond = |i: usize| if i + 1 < n { v[i + 1] } else { 0.0 };
            match (i, j) {
                _ if i == j => v[i] + beyond(i),
                _ if j == i + 1 => -v[j],
                _ if i == j + 1 => -v[i],
                _ => 0.0,
            }
        })
    };
    Matrices {
        m: ndarray::Array2::from_diag(&ndarray::ArrayView1::from(m)),
        c: tridiagonal(c),
        k: tridiagonal(k),
    }
}

/// The forcing frequency in Hz, accepted instead of `wf` (rad/s).
pub const F_HZ: Alias = super::mechanical::F_HZ;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::columns::Group;

    #[test]
    fn parameters_and_columns_follow_n_and_the_excitation() {
        let d = def(2, Excitation::Force, Damping::Dashpots);
        let names: Vec<&str> = d.parameters.iter().map(|p| p.name).collect();
        assert_eq!(names, ["m1", "m2", "k1", "k2", "c1", "c2", "f0", "wf"]);
        assert_eq!(parameter_index('k', 2, 2), 3);
        assert_eq!(parameter_index('c', 1, 3), 6);
        let cols: Vec<&str> = d
            .selected_metrics(&Group::ALL)
            .iter()
            .map(|s| s.name)
            .collect();
        assert_eq!(
            cols,
            [
                "wn_1",
                "wn_2",
                "zeta_1",
                "zeta_2",
                "wd_1",
                "wd_2",
                "damping_class_1",
                "damping_class_2",
                "peak_amplitude_1",
                "peak_amplitude_2",
                "resonance_frequency_1",
                "resonance_frequency_2",
                "resonance_count_1",
                "resonance_count_2",
                "amplitude_1",
                "amplitude_2",
                "phase_1",
                "phase_2",
                "rms_displacement_1",
                "rms_displacement_2",
                "rms_velocity_1",
                "rms_velocity_2",
                "rms_acceleration_1",
                "rms_acceleration_2",
                "zero_upcrossing_rate_1",
                "zero_upcrossing_rate_2",
                "expected_peak_1",
                "expected_peak_2",
                "mode_shape_1_1",
                "mode_shape_1_2",
                "mode_shape_2_1",
                "mode_shape_2_2",
                "modal_mass_1",
                "modal_mass_2",
                "participation_factor_1",
                "participation_factor_2",
                "effective_mass_1",
                "effective_mass_2",
                "resonance_frequency_1_1",
                "resonance_frequency_1_2",
                "resonance_frequency_1_3",
                "resonance_frequency_2_1",
                "resonance_frequency_2_2",
                "resonance_frequency_2_3",
                "peak_amplitude_1_1",
                "peak_amplitude_1_2",
                "peak_amplitude_1_3",
                "peak_amplitude_2_1",
                "peak_amplitude_2_2",
                "peak_amplitude_2_3"
            ]
        );
        let b = def(3, Excitation::Base, Damping::Dashpots);
        assert_eq!(b.parameters[9].name, "u0");
        assert_eq!(b.parameters.len(), 11);
        assert!(
            b.metrics
                .iter()
                .any(|v| v.view.name == "transmissibility_3")
        );
        assert!(!def(3, Excitation::Force, Damping::Dashpots).shows(Metric::MassTransmissibility));
        // Built once: the same definition every time.
        assert!(std::ptr::eq(
            def(16, Excitation::Base, Damping::Dashpots),
            def(16, Excitation::Base, Damping::Dashpots)
        ));
        assert_eq!(
            def(16, Excitation::Force, Damping::Dashpots)
                .parameters
                .len(),
            50
        );
    }
}
