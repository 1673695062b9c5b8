//! Sampled designs in the grid file: the distributions written as a
//! parameter's value (`mu = { dist = "uniform", min = 0.01, max = 0.1 }`) and
//! the `[design]` table that samples them, checked and turned into a
//! [`Sampled`] design. The design's points are computed per index by
//! [`crate::design`]; nothing here is materialized.

use toml::Spanned;

use super::GridError;
use super::diagnostics::{Errors, Source, closest, did_you_mean};
use super::raw::{RawDesign, RawDist};
use crate::columns::ParameterSpec;
use crate::design::{Design, DesignKind, Dist, MAX_SOBOL_DIMS};

/// A sampled design over some of the model's parameters: each row of the
/// sweep takes those parameters from one design point (see
/// [`Grid::design`](super::Grid::design)).
#[derive(Clone, Debug, PartialEq)]
pub struct Sampled {
    /// The design: kind, base samples N, seed, dimensions D.
    pub design: Design,
    /// The parameter (index in the model's parameter order) of each design
    /// dimension, in that order.
    pub parameters: Vec<usize>,
    /// The distribution of each dimension.
    pub dists: Vec<Dist>,
    /// Design points: rows per combination of the grid axes and per value
    /// of the fastest axis.
    pub points: u64,
    /// What the user should know about the design (an N that weakens a
    /// Sobol′ sequence's balance), for the command to print.
    pub warnings: Vec<String>,
}

impl Sampled {
    /// The parameter values of design point `i` into `out`, one per model
    /// parameter: only the sampled parameters' slots are written; `unit`
    /// is scratch for the unit-cube point (at least D long).
    pub fn values_into(&self, i: u64, unit: &mut [f64], out: &mut [f64]) {
        let unit = &mut unit[..self.dists.len()];
        self.design.unit_point(i, unit);
        self.map_into(unit, out);
    }

    /// The parameter values of the unit-cube point `unit` into the sampled
    /// parameters' slots of `out`.
    pub fn map_into(&self, unit: &[f64], out: &mut [f64]) {
        for ((&p, dist), &u) in self.parameters.iter().zip(&self.dists).zip(unit) {
            out[p] = dist.quantile(u);
        }
    }

    /// The kind's name as the grid file writes it.
    pub fn kind_name(&self) -> &'static str {
        match self.design.kind {
            DesignKind::Random => "random",
            DesignKind::Lhs => "lhs",
            DesignKind::Sobol { .. } => "sobol",
            DesignKind::Saltelli { .. } => "saltelli",
            DesignKind::Morris { .. } => "morris",
        }
    }
}

/// `design` of `grid` in a line: kind, samples, points, each sampled
/// parameter's distribution, seed.
pub fn describe(grid: &super::Grid, design: &Sampled) -> String {
    let d = &design.design;
    let per = match d.kind {
        DesignKind::Saltelli { second_order, .. } => {
            let n = if second_order {
                2 * d.dims + 2
            } else {
                d.dims + 2
            };
            format!(" base samples × {n}")
        }
        DesignKind::Morris { levels } => {
            format!(" trajectories × {} ({levels} levels)", d.dims + 1)
        }
        _ => String::new(),
    };
    let dists: Vec<String> = design
        .parameters
        .iter()
        .zip(&design.dists)
        .map(|(&p, dist)| format!("{} ~ {}", grid.parameters()[p].name, dist_text(dist)))
        .collect();
    format!(
        "{}, {}{per} = {} points, seed {}: {}",
        design.kind_name(),
        d.samples,
        design.points,
        d.seed,
        dists.join(", ")
    )
}

/// A distribution as the grid file writes it, in short: `uniform(0.01, 0.1)`.
pub fn dist_text(dist: &Dist) -> String {
    let args = match *dist {
        Dist::Uniform { min, max } | Dist::LogUniform { min, max } => format!("{min}, {max}"),
        Dist::Normal { mean, sd } => format!("mean {mean}, sd {sd}"),
        Dist::LogNormal { mu, sigma } => format!("mu {mu}, sigma {sigma}"),
        Dist::TruncNormal { mean, sd, min, max } => format!("mean {mean}, sd {sd}, {min} to {max}"),
        Dist::Triangular { min, mode, max } => format!("{min}, mode {mode}, {max}"),
    };
    format!("{}({args})", dist.name())
}

/// One parameter given as a distribution, validated.
pub(super) struct SampledParameter {
    /// Index in the model's parameter order.
    pub(super) index: usize,
    /// The dotted key, and the span of its value, for messages.
    pub(super) key: String,
    pub(super) span: std::ops::Range<usize>,
    pub(super) dist: Dist,
}

const DISTS: &[(&str, &[&str], &str)] = &[
    (
        "uniform",
        &["min", "max"],
        "{ dist = \"uniform\", min = 0.5, max = 2.0 }",
    ),
    (
        "loguniform",
        &["min", "max"],
        "{ dist = \"loguniform\", min = 0.01, max = 1.0 }",
    ),
    (
        "normal",
        &["mean", "sd"],
        "{ dist = \"normal\", mean = 1.0, sd = 0.05 }",
    ),
    (
        "lognormal",
        &["mu", "sigma"],
        "{ dist = \"lognormal\", mu = 0.0, sigma = 0.1 }",
    ),
    (
        "truncnormal",
        &["mean", "sd", "min", "max"],
        "{ dist = \"truncnormal\", mean = 1.0, sd = 0.05, min = 0.8, max = 1.2 }",
    ),
    (
        "triangular",
        &["min", "mode", "max"],
        "{ dist = \"triangular\", min = 0.9, mode = 1.0, max = 1.1 }",
    ),
];

/// A distribution given for parameter `spec`, checked: a known name, its
/// keys and no others, values that define a distribution, and a support
/// within the parameter's rule (a normal on a mass reaches m ≤ 0).
pub(super) fn validate_dist(
    key: &str,
    spec: &ParameterSpec,
    raw: &Spanned<RawDist>,
    src: &Source,
) -> Result<Dist, GridError> {
    let d = raw.get_ref();
    let name = d.name.get_ref().as_str();
    let Some(&(_, keys, example)) = DISTS.iter().find(|(n, ..)| *n == name) else {
        let guess = closest(name, DISTS.iter().map(|(n, ..)| *n));
        let names: Vec<&str> = DISTS.iter().map(|(n, ..)| *n).collect();
        return Err(src.error(
            &format!("{key}.dist"),
            d.name.span(),
            format!("unknown distribution \"{name}\""),
            &format!(
                "{}the distributions are {}",
                did_you_mean(guess).replace('`', "\""),
                names.join(", ")
            ),
        ));
    };
    let short = key.rsplit('.').next().unwrap_or(key);
    for (k, v) in &d.values {
        if !keys.contains(k) {
            return Err(src.error(
                &format!("{key}.{k}"),
                v.span(),
                format!("`{k}` is not a key of a {name} distribution"),
                &format!(
                    "a {name} distribution has {}: {short} = {example}",
                    keys.join(", ")
                ),
            ));
        }
        if !v.get_ref().is_finite() {
            return Err(src.error(
                &format!("{key}.{k}"),
                v.span(),
                format!("`{k}` is {}, which is not a finite number", v.get_ref()),
                "write a finite decimal number",
            ));
        }
    }
    if let Some(missing) = keys.iter().find(|k| d.get(k).is_none()) {
        return Err(src.error(
            key,
            raw.span(),
            format!("the {name} distribution of `{short}` has no `{missing}`"),
            &format!("write {short} = {example}"),
        ));
    }
    let x = |k: &str| *d.get(k).expect("checked above").get_ref();
    let at = |k: &str| d.get(k).expect("checked above").span();
    let bad = |k: &str, message: String, hint: &str| -> Result<(), GridError> {
        Err(src.error(&format!("{key}.{k}"), at(k), message, hint))
    };
    let ordered = |lo: &str, hi: &str| {
        if x(lo) < x(hi) {
            Ok(())
        } else {
            bad(
                lo,
                format!("`{lo}` = {} is not below `{hi}` = {}", x(lo), x(hi)),
                &format!("give {lo} < {hi}"),
            )
        }
    };
    let positive = |k: &str| {
        if x(k) > 0.0 {
            Ok(())
        } else {
            bad(
                k,
                format!("`{k}` = {} must be > 0", x(k)),
                &format!("give a {k} > 0"),
            )
        }
    };
    let dist = match name {
        "uniform" => {
            ordered("min", "max")?;
            Dist::Uniform {
                min: x("min"),
                max: x("max"),
            }
        }
        "loguniform" => {
            ordered("min", "max")?;
            positive("min")?;
            Dist::LogUniform {
                min: x("min"),
                max: x("max"),
            }
        }
        "normal" => {
            positive("sd")?;
            Dist::Normal {
                mean: x("mean"),
                sd: x("sd"),
            }
        }
        "lognormal" => {
            positive("sigma")?;
            Dist::LogNormal {
                mu: x("mu"),
                sigma: x("sigma"),
            }
        }
        "truncnormal" => {
            positive("sd")?;
            ordered("min", "max")?;
            Dist::TruncNormal {
                mean: x("mean"),
                sd: x("sd"),
                min: x("min"),
                max: x("max"),
            }
        }
        _ => {
            ordered("min", "max")?;
            if !(x("min") <= x("mode") && x("mode") <= x("max")) {
                bad(
                    "mode",
                    format!(
                        "`mode` = {} is outside [min, max] = [{}, {}]",
                        x("mode"),
                        x("min"),
                        x("max")
                    ),
                    "give min <= mode <= max",
                )?;
            }
            Dist::Triangular {
                min: x("min"),
                mode: x("mode"),
                max: x("max"),
            }
        }
    };
    // Every value the design can give: the quantiles of the unit interval's
    // ends (finite for every distribution, see `Dist::quantile`).
    let (lo, mid, hi) = (dist.quantile(0.0), dist.quantile(0.5), dist.quantile(1.0));
    if ![lo, mid, hi].iter().all(|v| v.is_finite()) {
        return Err(src.error(
            key,
            raw.span(),
            format!(
                "the {name} distribution of `{short}` gives values beyond 64-bit floats ({lo} to {hi})"
            ),
            "give a distribution of moderate values",
        ));
    }
    // The rule holds for every row when it holds at the lowest value a
    // design can give: a normal's is 8.2 sd below its mean (the quantile of
    // 2⁻⁵³, see `Dist::quantile`), so normal(0.95, 0.02) is a valid tuning
    // but normal(1, 0.5) is not a valid mass.
    if !spec.rule.holds(lo) {
        let rule = spec.rule.text();
        let how = match dist {
            Dist::Normal { .. } => " (a design's lowest normal value, 8.2 sd below the mean)",
            _ => "",
        };
        return Err(src.error(
            key,
            raw.span(),
            format!(
                "the {name} distribution of `{short}` reaches {short} = {lo}{how}, but {short} ({}) must be {rule}",
                spec.doc
            ),
            &format!(
                "use a truncnormal with min {rule} ({short} = {{ dist = \"truncnormal\", mean = .., sd = .., min = .., max = .. }}) or a lognormal ({short} = {{ dist = \"lognormal\", mu = .., sigma = .. }})"
            ),
        ));
    }
    Ok(dist)
}

const KINDS: &[&str] = &["grid", "random", "lhs", "sobol", "saltelli", "morris"];

/// The `[design]` table checked against the parameters given as
/// distributions: `None` (with errors) when wrong, `Some(None)` for a full
/// grid.
pub(super) fn validate_design(
    raw: Option<Spanned<RawDesign>>,
    sampled: &[SampledParameter],
    src: &Source,
    errors: &mut Errors,
) -> Option<Option<Sampled>> {
    let span = raw.as_ref().map_or(0..0, Spanned::span);
    let raw = raw.map(Spanned::into_inner).unwrap_or_default();
    let kind_name = raw.kind.as_ref().map_or("grid", |k| k.get_ref().as_str());
    if !KINDS.contains(&kind_name) {
        let k = raw.kind.as_ref().expect("a named kind");
        let guess = closest(kind_name, KINDS.iter().copied());
        errors.push(src.error(
            "design.kind",
            k.span(),
            format!("unknown design kind \"{kind_name}\""),
            &format!(
                "{}the kinds are {}",
                did_you_mean(guess).replace('`', "\""),
                KINDS.join(", ")
            ),
        ));
        return None;
    }
    // Keys that only some kinds take.
    let only = |given: Option<std::ops::Range<usize>>, key: &str, kinds: &[&str]| {
        given.filter(|_| !kinds.contains(&kind_name)).map(|s| {
            src.error(
                &format!("design.{key}"),
                s,
                format!(
                    "`{key}` is a key of {} designs, not of kind = \"{kind_name}\"",
                    kinds.join(" and ")
                ),
                "remove it",
            )
        })
    };
    let mut wrong = false;
    let sampling = ["random", "lhs", "sobol", "saltelli", "morris"];
    for e in [
        only(
            raw.samples.as_ref().map(Spanned::span),
            "samples",
            &sampling,
        ),
        only(raw.seed.as_ref().map(Spanned::span), "seed", &sampling),
        only(
            raw.scramble.as_ref().map(Spanned::span),
            "scramble",
            &["sobol", "saltelli"],
        ),
        only(
            raw.second_order.as_ref().map(Spanned::span),
            "second_order",
            &["saltelli"],
        ),
        only(
            raw.levels.as_ref().map(Spanned::span),
            "levels",
            &["morris"],
        ),
    ]
    .into_iter()
    .flatten()
    {
        errors.push(e);
        wrong = true;
    }
    if kind_name == "grid" {
        if let Some(p) = sampled.first() {
            errors.push(src.error(
                &p.key,
                p.span.clone(),
                format!(
                    "`{}` is a distribution, but the design is a full grid (kind = \"grid\"{})",
                    p.key.rsplit('.').next().unwrap_or(&p.key),
                    if raw.kind.is_none() { ", the default" } else { "" }
                ),
                "sample it with a [design] table (kind = \"lhs\", samples = 1000), or give a number, a list or a range",
            ));
            return None;
        }
        return (!wrong).then_some(None);
    }
    let dims = sampled.len();
    if dims == 0 {
        let at = raw.kind.as_ref().map_or(span.clone(), Spanned::span);
        errors.push(src.error(
            "design.kind",
            at,
            format!("a {kind_name} design samples the parameters given as distributions, but none is"),
            "give at least one parameter as a distribution, such as k = { dist = \"uniform\", min = 0.5, max = 2.0 }",
        ));
        return None;
    }
    let second_order = raw.second_order.as_ref().is_none_or(|s| *s.get_ref());
    let scramble = raw.scramble.as_ref().is_none_or(|s| *s.get_ref());
    let levels = match &raw.levels {
        None => 4,
        Some(l) => {
            let n = *l.get_ref();
            if n < 2 || n % 2 != 0 || n > 1 << 20 {
                errors.push(src.error(
                    "design.levels",
                    l.span(),
                    format!("`levels` = {n} must be an even number of grid levels, 2 or more"),
                    "write levels = 4 (SALib's default) or another even number",
                ));
                return None;
            }
            n as u32
        }
    };
    let kind = match kind_name {
        "random" => DesignKind::Random,
        "lhs" => DesignKind::Lhs,
        "sobol" => DesignKind::Sobol { scramble },
        "saltelli" => DesignKind::Saltelli {
            second_order,
            scramble,
        },
        _ => DesignKind::Morris { levels },
    };
    let sobol_dims = match kind {
        DesignKind::Sobol { .. } => dims,
        DesignKind::Saltelli { .. } => 2 * dims,
        _ => 0,
    };
    if sobol_dims > MAX_SOBOL_DIMS {
        errors.push(src.error(
            "design.kind",
            raw.kind.as_ref().map_or(span.clone(), Spanned::span),
            format!(
                "a {kind_name} design of {dims} distributions needs {sobol_dims} Sobol′ dimensions, more than the {MAX_SOBOL_DIMS} there are"
            ),
            "sample fewer parameters, or use kind = \"lhs\"",
        ));
        return None;
    }
    if matches!(kind, DesignKind::Saltelli { .. }) && dims == 1 {
        errors.push(src.error(
            &sampled[0].key,
            sampled[0].span.clone(),
            "a saltelli design needs two or more distributions; with one, its index is 1".into(),
            "give another parameter as a distribution, or sweep this one as a range",
        ));
        return None;
    }
    let seed = match &raw.seed {
        None => 0,
        Some(s) if *s.get_ref() < 0 => {
            errors.push(src.error(
                "design.seed",
                s.span(),
                format!("`seed` = {} is negative", s.get_ref()),
                "give a seed of 0 or more",
            ));
            return None;
        }
        Some(s) => *s.get_ref() as u64,
    };
    let Some(samples) = &raw.samples else {
        errors.push(src.error(
            "design",
            span,
            format!("the {kind_name} design has no `samples`"),
            match kind {
                DesignKind::Morris { .. } => "add samples = 100 (the number of trajectories)",
                DesignKind::Saltelli { .. } => "add samples = 1024 (N, base samples)",
                _ => "add samples = 1000",
            },
        ));
        return None;
    };
    let n = *samples.get_ref();
    let least = if matches!(
        kind,
        DesignKind::Saltelli { .. } | DesignKind::Morris { .. }
    ) {
        2
    } else {
        1
    };
    let most = Design::max_samples(kind, dims);
    if n < least || n as u64 > most {
        errors.push(src.error(
            "design.samples",
            samples.span(),
            format!("`samples` = {n} must be from {least} to {most}"),
            "give a number of samples in that range",
        ));
        return None;
    }
    if wrong {
        return None;
    }
    let design = Design {
        kind,
        samples: n as u64,
        seed,
        dims,
    };
    let Some(points) = design.points() else {
        errors.push(src.error(
            "design.samples",
            samples.span(),
            "the design's number of points overflows a 64-bit count".into(),
            "give fewer samples",
        ));
        return None;
    };
    let mut warnings = Vec::new();
    if matches!(kind, DesignKind::Sobol { .. } | DesignKind::Saltelli { .. })
        && !(n as u64).is_power_of_two()
    {
        warnings.push(format!(
            "design.samples = {n} is not a power of two: the Sobol′ points' balance properties weaken (the nearest are {} and {})",
            (n as u64).next_power_of_two() / 2,
            (n as u64).next_power_of_two()
        ));
    }
    Some(Some(Sampled {
        design,
        parameters: sampled.iter().map(|p| p.index).collect(),
        dists: sampled.iter().map(|p| p.dist).collect(),
        points,
        warnings,
    }))
}
