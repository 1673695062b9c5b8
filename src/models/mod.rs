//! The model registry: which physical systems a grid can sweep.
//!
//! Each model is a module with its [`ModelDef`]: its parameters in row order
//! (names, units, defaults, rules), the columns it shows and how a row maps
//! onto the oscillator the physics solves. Adding a model means a module
//! here, its variant in [`Model`] and its line in [`Model::def`]; the grid,
//! the kernel, the schema and the trajectory table learn the rest from the
//! definition.

pub mod absorber;
pub mod chain;
pub mod electrical;
pub mod mechanical;
pub mod quarter_car;
pub mod random;

use crate::columns::AxesProblem;
/// The registry's description of a model and of its parameters, for
/// introspection (see [`Model::def`]).
pub use crate::columns::{ModelDef, ParameterSpec};

/// Which physical system a grid sweeps.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Model {
    /// `m y'' + c y' + k y = f0 sin(wf t)`.
    Mechanical,
    /// Series RLC: `L q'' + R q' + q / C = V0 sin(wf t)`.
    Electrical,
    /// A chain of masses, springs and dampers (see [`chain`]).
    Chain(chain::ChainSpec),
    /// The tuned mass damper, a view of the 2-mass force chain (see [`absorber`]).
    Absorber,
    /// The quarter-car suspension, a view of the 2-mass base-excited chain
    /// (see [`quarter_car`]).
    QuarterCar,
}

impl Model {
    /// Every model, in the order the messages list them.
    /// A chain's entry stands for every chain: its [`chain::ChainSpec`] comes
    /// from the grid's `dofs`, `excitation` and `forced_mass`.
    pub const ALL: [Model; 5] = [
        Model::Mechanical,
        Model::Electrical,
        Model::Chain(chain::ChainSpec {
            dofs: 1,
            excitation: chain::Excitation::Force,
            forced_mass: 1,
            damping: chain::Damping::Dashpots,
        }),
        Model::Absorber,
        Model::QuarterCar,
    ];

    /// The model's definition in the registry.
    pub fn def(self) -> &'static ModelDef {
        match self {
            Model::Mechanical => &mechanical::MODEL,
            Model::Electrical => &electrical::MODEL,
            Model::Chain(spec) => chain::def(spec.dofs, spec.excitation, spec.damping),
            Model::Absorber => &absorber::MODEL,
            Model::QuarterCar => &quarter_car::MODEL,
        }
    }

    /// The chain a chain grid describes (`model = "chain"`, whose grid gives
    /// `dofs`, `excitation` and `forced_mass`).
    pub fn chain(self) -> Option<chain::ChainSpec> {
        match self {
            Model::Chain(spec) => Some(spec),
            _ => None,
        }
    }

    /// The chain the kernel solves: a chain grid's own, or the one a named
    /// view maps its parameters onto (through [`ModelDef::to_chain`]).
    pub fn solved_chain(self) -> Option<chain::ChainSpec> {
        let two = |excitation| chain::ChainSpec {
            dofs: 2,
            excitation,
            forced_mass: 1,
            damping: chain::Damping::Dashpots,
        };
        match self {
            Model::Chain(spec) => Some(spec),
            Model::Absorber => Some(two(chain::Excitation::Force)),
            Model::QuarterCar => Some(two(chain::Excitation::Base)),
            Model::Mechanical | Model::Electrical => None,
        }
    }

    /// The name used in grid files.
    pub fn name(self) -> &'static str {
        self.def().name
    }

    /// Looks a model up by its grid-file name.
    pub fn from_name(name: &str) -> Option<Model> {
        Model::ALL.into_iter().find(|m| m.name() == name)
    }
}

/// The damping-ratio form of `base` (a single oscillator): its damping
/// parameter (index 2, c or R) replaced by `zeta` (>= 0, meaning `zeta_doc`), its `zeta` metric
/// dropped (the input column holds it), the damping it implies added as
/// `damping` (a `system` column), and `twin` and `trajectory` mapping the
/// row through that damping. Built once per model by the model's module.
fn damping_ratio_form(
    base: &ModelDef,
    zeta_doc: &'static str,
    damping: crate::columns::MetricView,
    twin: fn(&[f64]) -> crate::columns::Twin,
    trajectory: &'static [crate::columns::TrajectoryColumn],
) -> ModelDef {
    use crate::columns::Metric;
    let mut parameters = base.parameters.to_vec();
    parameters[2] = ParameterSpec::new(
        "zeta",
        "",
        None,
        crate::columns::Rule::NonNegative,
        zeta_doc,
    );
    let mut metrics: Vec<_> = base
        .metrics
        .iter()
        .filter(|v| v.metric != Metric::Zeta)
        .copied()
        .collect();
    let at = metrics
        .iter()
        .position(|v| v.metric as usize > damping.metric as usize)
        .unwrap_or(metrics.len());
    metrics.insert(at, damping);
    ModelDef {
        parameters: Box::leak(parameters.into_boxed_slice()),
        metrics: Box::leak(metrics.into_boxed_slice()),
        twin: Some(twin),
        trajectory,
        ..*base
    }
}

impl Model {
    /// The model's definition with its damping given as a ratio (`zeta`
    /// instead of c or R), for the models that take one.
    pub fn damping_ratio_def(self) -> Option<&'static ModelDef> {
        match self {
            Model::Mechanical => Some(mechanical::damping_ratio()),
            Model::Electrical => Some(electrical::damping_ratio()),
            _ => None,
        }
    }
}

/// Whether every combination of a mass axis `m` and the stiffness bounds
/// `(k_lo, k_hi)` gives finite, non-zero k/m and k·m, so wn, ζ and everything
/// after them exist as numbers: each value may be valid alone and the pair
/// overflow. The extremes are the corners, since both are monotone.
/// `names` says how the message names the two axes; `stiffness` is the
/// parameter to blame.
pub(crate) fn check_mass_stiffness(
    m: &[f64],
    (k_lo, k_hi): (f64, f64),
    names: &str,
    stiffness: usize,
) -> Result<(), AxesProblem> {
    let (m_lo, m_hi) = bounds(m);
    let checks = [
        (k_hi / m_lo, "k/m"),
        (k_lo / m_hi, "k/m"),
        (k_hi * m_hi, "k·m"),
        (k_lo * m_lo, "k·m"),
    ];
    for (x, what) in checks {
        if !(x.is_finite() && x > 0.0) {
            return Err(AxesProblem {
                parameter: stiffness,
                message: format!(
                    "the axes of {names} reach {what} = {x:e}, which cannot be represented \
                     (m from {m_lo:e} to {m_hi:e}, k from {k_lo:e} to {k_hi:e})"
                ),
                hint: "rescale the units or narrow the ranges so that k/m and k·m stay within 1e-300..1e300".into(),
            });
        }
    }
    Ok(())
}

/// The smallest and largest of `v`.
pub(crate) fn bounds(v: &[f64]) -> (f64, f64) {
    v.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), &x| {
        (lo.min(x), hi.max(x))
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::columns::{Group, MAX_PARAMETERS, METRICS};

    #[test]
    fn every_model_is_consistent() {
        let chains = (1..=chain::MAX_DOFS).flat_map(|dofs| {
            [chain::Excitation::Force, chain::Excitation::Base].map(|excitation| {
                Model::Chain(chain::ChainSpec {
                    dofs,
                    excitation,
                    forced_mass: 1,
                    damping: chain::Damping::Dashpots,
                })
            })
        });
        for model in Model::ALL.into_iter().chain(chains) {
            let def = model.def();
            let found = Model::from_name(def.name).expect("a model by its name");
            assert_eq!(found.def().name, def.name);
            // Names are unique, also with every alias column.
            let mut names: Vec<_> = def
                .output_columns(&Group::ALL, |_| true)
                .iter()
                .map(|c| c.name)
                .collect();
            let n = names.len();
            names.sort_unstable();
            names.dedup();
            assert_eq!(names.len(), n, "{}", def.name);
            // Metrics follow the registry's order.
            let order: Vec<usize> = def.metrics.iter().map(|v| v.metric as usize).collect();
            assert!(order.windows(2).all(|w| w[0] <= w[1]), "{}", def.name);
            // Every column has its own buffer.
            let mut slots: Vec<usize> = def.metrics.iter().map(|v| v.slot).collect();
            slots.sort_unstable();
            slots.dedup();
            assert_eq!(slots.len(), def.metrics.len(), "{}", def.name);
            assert!(slots.iter().all(|&s| s < def.slots), "{}", def.name);
            assert!(order.iter().all(|&i| i < METRICS.len()));
            assert!(def.parameters.len() <= MAX_PARAMETERS, "{}", def.name);
            // Only the fastest axis has an alias (its column is cyclic).
            let slow = &def.parameters[..def.slow_len()];
            assert!(slow.iter().all(|p| p.alias.is_none()), "{}", def.name);
        }
    }

    #[test]
    fn selection_follows_groups() {
        let names = |m: Model, g| {
            m.def()
                .selected_metrics(&[g])
                .iter()
                .map(|s| s.name)
                .collect::<Vec<_>>()
        };
        let sys = names(Model::Mechanical, Group::System);
        assert_eq!(sys.len(), 11);
        assert_eq!(sys[0], "wn");
        let resp = names(Model::Mechanical, Group::Response);
        assert_eq!(resp.len(), 6);
        assert_eq!(resp[0], "amplitude");
        assert_eq!(
            names(Model::Electrical, Group::Response),
            [
                "charge_amplitude",
                "phase",
                "current_amplitude",
                "vout_amplitude",
                "vc_amplitude",
                "vl_amplitude"
            ]
        );
        assert!(names(Model::Electrical, Group::System).contains(&"peak_current_amplitude"));
        assert!(!names(Model::Electrical, Group::System).contains(&"static_deflection"));
        let all = Model::Mechanical
            .def()
            .output_columns(&Group::ALL, |_| false);
        assert_eq!(all.len(), 1 + 7 + 17 + 8 + 5);
        let hz = Model::Mechanical
            .def()
            .output_columns(&Group::ALL, |i| i == 6);
        assert_eq!((hz[7].name, hz[8].name, hz[8].unit), ("wf", "f_hz", "Hz"));
    }

    #[test]
    fn the_corner_check_blames_the_stiffness() {
        let e = check_mass_stiffness(&[1e-200], (1e200, 1e200), "m and k", 1).unwrap_err();
        assert_eq!(e.parameter, 1);
        assert!(e.message.contains("k/m"), "{}", e.message);
        assert!(check_mass_stiffness(&[1e-3, 1.0], (1e-2, 1e9), "m and k", 1).is_ok());
    }
}
