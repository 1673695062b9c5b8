//! Stage 2: the raw grid checked against the model's rules, its axes
//! expanded, its tables validated.

use std::path::PathBuf;

use toml::Spanned;

use super::axes::*;
use super::design::{Sampled, SampledParameter, validate_design, validate_dist};
use super::diagnostics::{Errors, Source, closest, did_you_mean};
use super::raw::*;
use super::*;
use crate::models::chain::{ChainSpec, Damping, Excitation, MAX_DOFS};
use crate::models::random::{Random, RandomInput};

pub(super) fn validate(
    raw: RawGrid,
    src: &Source,
    stem: &str,
    limits: Limits,
    errors: &mut Errors,
) -> Option<Grid> {
    // Each table is checked even when another is wrong, so that one run
    // reports them all; only what depends on a failed part is skipped.
    let model = validate_model(&raw.model, src, errors);
    let model = model.and_then(|m| validate_chain(m, &raw, src, errors));
    if let Some(def) = model.map(Model::def).filter(|d| !d.time_domain) {
        time_domain_absent(def.name, &raw, src, errors);
    }
    if let Some(m) = model {
        chain_groups_absent(m, &raw, src, errors);
    }
    // Whether the `random` group is asked for, from the raw list (the
    // groups are validated below, in their turn among the messages).
    let asks_random = raw
        .metrics
        .as_ref()
        .and_then(|m| m.groups.as_ref())
        .is_some_and(|g| g.get_ref().iter().any(|s| s.get_ref() == "random"));
    let random = model.and_then(|m| validate_random(raw.random, m, asks_random, src, errors));
    let damping_ratio = model.and_then(|m| validate_damping_ratio(m, &raw.parameters, src, errors));
    let def = match (model, random, damping_ratio) {
        (Some(m), Some(random), Some(ratio)) => {
            let base = match m.damping_ratio_def() {
                Some(def) if ratio => def,
                _ => m.def(),
            };
            Some(match random {
                Some(r) => crate::models::random::def(m, base, &r),
                None => base,
            })
        }
        _ => None,
    };
    let swept = model
        .zip(def)
        .and_then(|(m, d)| validate_parameters(m, d, raw.parameters, src, limits, errors));
    let design = swept
        .as_ref()
        .and_then(|s| validate_design(raw.design, &s.sampled, src, errors));
    let rows = match (&swept, &design) {
        (Some(s), Some(d)) => design_rows(s.rows, d.as_ref(), limits, src, errors),
        _ => None,
    };
    let metrics = validate_metrics(raw.metrics, src, errors);
    let output = validate_output(raw.output, src, stem, errors);
    let trajectory = raw
        .trajectory
        .map(|t| validate_trajectory(t, rows, limits, src, errors));
    let (
        model,
        swept,
        design,
        rows,
        metrics,
        random,
        damping_ratio,
        (output, compression, row_group_rows, float_encoding),
    ) = (
        model?,
        swept?,
        design?,
        rows?,
        metrics?,
        random?,
        damping_ratio?,
        output?,
    );
    let trajectory = match trajectory {
        None => None,
        Some(t) => Some(t?),
    };
    if !errors.is_empty() {
        return None;
    }
    let mut grid = Grid {
        model,
        axes: swept.axes,
        fast_alias: swept.fast_alias,
        groups: metrics.groups,
        critical_tolerance: metrics.critical_tolerance,
        horizon: metrics.horizon,
        settling_threshold: metrics.settling_threshold,
        rise_limits: metrics.rise_limits,
        trajectory,
        output,
        compression,
        float_encoding,
        row_group_rows: row_group_rows.unwrap_or(DEFAULT_ROW_GROUP_ROWS),
        rows,
        design,
        random,
        damping_ratio,
        source: src.text.to_owned(),
    };
    if row_group_rows.is_none() {
        grid.row_group_rows = default_row_group_rows(grid.per_row_columns());
    }
    Some(grid)
}

/// The rows of the sweep: the grid axes' combinations times the design's
/// points, within the row limit.
fn design_rows(
    grid_rows: u64,
    design: Option<&Sampled>,
    limits: Limits,
    src: &Source,
    errors: &mut Errors,
) -> Option<u64> {
    let Some(d) = design else {
        return Some(grid_rows);
    };
    let rows = grid_rows.checked_mul(d.points);
    match rows.filter(|&r| r <= limits.max_rows) {
        Some(r) => Some(r),
        None => {
            errors.push(src.error(
                "design.samples",
                0..0,
                format!(
                    "the {} design has {} points × {grid_rows} combinations of the other axes = {} rows, above the limit of {}",
                    d.kind_name(),
                    d.points,
                    rows.map_or_else(|| "more than 2^64".to_owned(), |r| r.to_string()),
                    limits.max_rows
                ),
                "give fewer samples or fewer axis values, or raise the row limit",
            ));
            None
        }
    }
}

fn validate_model(raw: &Field<String>, src: &Source, errors: &mut Errors) -> Option<Model> {
    match raw {
        Field::Absent => Some(Model::Mechanical),
        Field::Invalid => None,
        Field::Given(m) => {
            let model = Model::from_name(m.get_ref());
            if model.is_none() {
                let known: Vec<String> = Model::ALL
                    .iter()
                    .map(|m| format!("\"{}\" ({})", m.name(), m.def().summary))
                    .collect();
                let guess = closest(m.get_ref(), Model::ALL.iter().map(|m| m.name()));
                errors.push(src.error(
                    "model",
                    m.span(),
                    format!("unknown model \"{}\"", m.get_ref()),
                    &format!(
                        "{}use model = {}",
                        did_you_mean(guess).replace('`', "\""),
                        known.join(" or ")
                    ),
                ));
            }
            model
        }
    }
}

/// A chain's `dofs`, `excitation` and `forced_mass`, checked and put in
/// its [`Model`]; for the other models, these keys are refused. `None`
/// when the chain cannot be known (its parameters are then not checked).
fn validate_chain(model: Model, raw: &RawGrid, src: &Source, errors: &mut Errors) -> Option<Model> {
    let keys = [
        ("dofs", raw.dofs.as_ref().map(Spanned::span)),
        ("excitation", raw.excitation.as_ref().map(Spanned::span)),
        ("forced_mass", raw.forced_mass.as_ref().map(Spanned::span)),
        ("damping", raw.damping.as_ref().map(Spanned::span)),
    ];
    if model.chain().is_none() {
        for (key, span) in keys {
            if let Some(span) = span {
                errors.push(src.error(
                    key,
                    span,
                    format!(
                        "`{key}` is a key of chain grids, not of the {} model",
                        model.name()
                    ),
                    "remove it, or set model = \"chain\"",
                ));
            }
        }
        return Some(model);
    }
    let excitation = match &raw.excitation {
        None => Some(Excitation::Force),
        Some(e) => {
            let found = Excitation::from_name(e.get_ref());
            if found.is_none() {
                let guess = closest(e.get_ref(), ["force", "base"]);
                errors.push(src.error(
                    "excitation",
                    e.span(),
                    format!("unknown excitation \"{}\"", e.get_ref()),
                    &format!(
                        "{}use excitation = \"force\" (f0 sin(wf t) on forced_mass) or \"base\" (the ground moving as u0 sin(wf t))",
                        did_you_mean(guess).replace('`', "\"")
                    ),
                ));
            }
            found
        }
    };
    let dofs = match &raw.dofs {
        None => {
            errors.push(src.error(
                "dofs",
                0..0,
                "a chain grid has no `dofs`, its number of masses".into(),
                &format!("add dofs = N at the top (1 <= N <= {MAX_DOFS}), with m1..mN and k1..kN under [parameters]"),
            ));
            None
        }
        Some(d) => {
            let n = *d.get_ref();
            if (1..=MAX_DOFS as i64).contains(&n) {
                Some(n as usize)
            } else {
                errors.push(src.error(
                    "dofs",
                    d.span(),
                    format!("dofs is {n}, but a chain has 1 to {MAX_DOFS} masses"),
                    &format!("set dofs between 1 and {MAX_DOFS}"),
                ));
                None
            }
        }
    };
    let forced_mass = match (&raw.forced_mass, excitation) {
        (None, _) => Some(1),
        (Some(f), Some(Excitation::Base)) => {
            errors.push(src.error(
                "forced_mass",
                f.span(),
                "forced_mass is given, but with excitation = \"base\" no mass is forced: the ground moves".into(),
                "remove forced_mass, or use excitation = \"force\"",
            ));
            None
        }
        (Some(f), _) => {
            let j = *f.get_ref();
            match dofs {
                Some(n) if !(1..=n as i64).contains(&j) => {
                    errors.push(src.error(
                        "forced_mass",
                        f.span(),
                        format!("forced_mass is {j}, but the chain's masses are 1 to {n}"),
                        &format!("set forced_mass between 1 and {n} (dofs = {n})"),
                    ));
                    None
                }
                _ => Some(j.max(1) as usize),
            }
        }
    };
    let damping = match &raw.damping {
        None => Some(Damping::Dashpots),
        Some(d) => {
            let found = Damping::from_name(d.get_ref());
            if found.is_none() {
                let guess = closest(d.get_ref(), Damping::ALL.map(Damping::name));
                errors.push(src.error(
                    "damping",
                    d.span(),
                    format!("unknown damping \"{}\"", d.get_ref()),
                    &format!(
                        "{}use damping = \"dashpots\" (c1..cn, the default), \"modal\" (the ratio modal_zeta in every mode) or \"rayleigh\" (C = alpha M + beta K)",
                        did_you_mean(guess).replace('`', "\"")
                    ),
                ));
            }
            found
        }
    };
    Some(Model::Chain(ChainSpec {
        dofs: dofs?,
        excitation: excitation?,
        forced_mass: forced_mass?,
        damping: damping?,
    }))
}

/// Refuses the time-domain groups and the trajectory table for a model that
/// has neither (chains).
fn time_domain_absent(name: &str, raw: &RawGrid, src: &Source, errors: &mut Errors) {
    let groups = raw.metrics.as_ref().and_then(|m| m.groups.as_ref());
    for g in groups.into_iter().flat_map(|g| g.get_ref()) {
        if matches!(g.get_ref().as_str(), "transient" | "step") {
            errors.push(src.error(
                "metrics.groups",
                g.span(),
                format!(
                    "the \"{}\" group is not available for the {name} model (its time-domain metrics are not computed)",
                    g.get_ref()
                ),
                "use groups = [\"system\", \"response\"]",
            ));
        }
    }
    if let Some(t) = &raw.trajectory {
        errors.push(src.error(
            "trajectory",
            t.span(),
            format!("a [trajectory] table is not available for the {name} model"),
            "remove the [trajectory] table",
        ));
    }
}

/// Whether the grid gives `model`'s damping as the ratio `zeta` (for the
/// oscillators, instead of c or R); `None`, with an error naming both,
/// when it gives both.
fn validate_damping_ratio(
    model: Model,
    raw: &Field<Vec<RawParameter>>,
    src: &Source,
    errors: &mut Errors,
) -> Option<bool> {
    let Some(def) = model.damping_ratio_def() else {
        return Some(false);
    };
    let given = |name: &str| match raw {
        Field::Given(p) => p.get_ref().iter().find(|x| x.key.get_ref() == name),
        _ => None,
    };
    let own = model.def().parameters[2].name;
    match (given(def.parameters[2].name), given(own)) {
        (Some(zeta), Some(_)) => {
            errors.push(src.error(
                "parameters.zeta",
                zeta.key.span(),
                format!("both `zeta` and `{own}` are given: the damping is one or the other"),
                &format!(
                    "keep `{own}` (the damping coefficient) or `zeta` (the damping ratio, {own} = {})",
                    if own == "c" { "2·zeta·sqrt(k·m)" } else { "2·zeta·sqrt(L/C)" }
                ),
            ));
            None
        }
        (zeta, _) => Some(zeta.is_some()),
    }
}

/// Refuses the chains' groups where they do not apply: `modes` for a model
/// that is not a chain nor a view of one (a single oscillator has one
/// mode, its wn), `peaks` for any model but the chain itself.
fn chain_groups_absent(model: Model, raw: &RawGrid, src: &Source, errors: &mut Errors) {
    let groups = raw.metrics.as_ref().and_then(|m| m.groups.as_ref());
    for g in groups.into_iter().flat_map(|g| g.get_ref()) {
        if g.get_ref() == "peaks" && model.chain().is_none() {
            errors.push(src.error(
                "metrics.groups",
                g.span(),
                format!(
                    "the \"peaks\" group is for model = \"chain\", not the {} model",
                    model.name()
                ),
                "remove \"peaks\" (the system group has each mass's largest peak), or sweep the chain the model is",
            ));
        }
        if g.get_ref() == "modes" && model.solved_chain().is_none() {
            errors.push(src.error(
                "metrics.groups",
                g.span(),
                format!(
                    "the \"modes\" group is for chains and their views (absorber, quarter_car), not the {} model, whose one mode is its wn",
                    model.name()
                ),
                "remove \"modes\", or use model = \"chain\" with dofs = 1",
            ));
        }
    }
}

/// The validated parameters: every axis, in the model's row order.
struct Swept {
    axes: Vec<Vec<f64>>,
    fast_alias: Option<Vec<f64>>,
    /// Combinations of the grid axes (a design multiplies them).
    rows: u64,
    /// The parameters given as distributions, in the model's order.
    sampled: Vec<SampledParameter>,
}

fn validate_parameters(
    model: Model,
    def: &'static ModelDef,
    raw: Field<Vec<RawParameter>>,
    src: &Source,
    limits: Limits,
    errors: &mut Errors,
) -> Option<Swept> {
    let specs = def.parameters;
    let params = match raw {
        Field::Given(p) => p,
        Field::Invalid => return None,
        Field::Absent => {
            errors.push(no_parameters(src));
            return None;
        }
    };
    let params_span = params.span();
    let mut params = params.into_inner();
    // Every key the model takes, aliases too, for the "did you mean" of an
    // unknown one; a parameter an unknown key was taken for is not reported
    // missing as well.
    let known: Vec<&str> = specs
        .iter()
        .flat_map(|p| std::iter::once(p.name).chain(p.alias.map(|a| a.name)))
        .collect();
    let mut guessed = Vec::new();
    for p in &mut params {
        let key = p.key.get_ref();
        if known.contains(&key.as_str()) {
            // A value of the wrong type, reported here as its key is known.
            if let Err(e) = &mut p.axis {
                std::mem::take(e).into_iter().for_each(|e| errors.push(e));
            }
            continue;
        }
        if let Some(needs) = crate::models::random::input_parameter_needs(key) {
            errors.push(src.error(
                &format!("parameters.{key}"),
                p.key.span(),
                format!("`{key}` does not apply to this grid's random input (or it has none)"),
                needs,
            ));
            continue;
        }
        let guess = closest(key, known.iter().copied());
        guessed.extend(guess);
        // Each parameter, and the key it may be given under instead.
        let names: Vec<_> = specs
            .iter()
            .map(|p| match p.alias {
                Some(a) => format!("{} (or {} in {})", p.name, a.name, a.unit),
                None => p.name.to_owned(),
            })
            .collect();
        errors.push(src.error(
            &format!("parameters.{key}"),
            p.key.span(),
            format!("unknown parameter `{key}` for the {} model", model.name()),
            &format!(
                "{}{}the parameters are {} (keys are case-sensitive)",
                did_you_mean(guess),
                beyond_the_chain(model, key),
                names.join(", ")
            ),
        ));
    }
    let find = |name: &str| params.iter().find(|p| p.key.get_ref() == name);

    // Which key gives each parameter: its own, or its alias (never both).
    let mut given = Vec::with_capacity(specs.len());
    for spec in specs {
        let own = find(spec.name);
        let alias = spec.alias.and_then(|a| find(a.name).map(|v| (a, v)));
        if let (Some(_), Some((a, v))) = (own, alias) {
            let span = match &v.axis {
                Ok(axis) => axis.span(),
                Err(_) => v.key.span(),
            };
            errors.push(src.error(
                &format!("parameters.{}", a.name),
                span,
                format!(
                    "both `{}` ({}) and `{}` ({}) are given; they are the same parameter",
                    spec.name, spec.unit, a.name, a.unit
                ),
                &format!("keep one of `{}` and `{}`", spec.name, a.name),
            ));
            given.push(None);
            continue;
        }
        given.push(Some(match alias {
            Some((a, v)) => Given {
                key: format!("parameters.{}", a.name),
                name: a.name,
                unit: a.unit,
                raw: Some(v),
                alias: Some(a.factor),
            },
            None => Given {
                key: format!("parameters.{}", spec.name),
                name: spec.name,
                unit: spec.unit,
                raw: own,
                alias: None,
            },
        }));
    }

    // Lengths first, so the row count is checked before anything is allocated.
    let mut plans = Vec::with_capacity(specs.len());
    let mut sampled = Vec::new();
    for (spec, g) in specs.iter().zip(&given) {
        let Some(g) = g else {
            plans.push(None);
            continue;
        };
        let plan = match g.raw.map(|p| &p.axis) {
            Some(Ok(axis)) if matches!(axis.get_ref(), RawAxis::Dist(_)) => {
                let RawAxis::Dist(d) = axis.get_ref() else {
                    unreachable!("matched above")
                };
                let dist = Spanned::new(axis.span(), RawDist::clone(d));
                let fast = std::ptr::eq(spec, specs.last().expect("a model has parameters"));
                if fast {
                    errors.push(src.error(
                        &g.key,
                        axis.span(),
                        format!(
                            "`{}` is the frequency axis, swept for every sampled system; it cannot be a distribution",
                            g.name
                        ),
                        &format!("give {} as a list or a range", g.name),
                    ));
                    None
                } else {
                    errors
                        .keep(validate_dist(&g.key, spec, &dist, src))
                        .map(|d| {
                            sampled.push(SampledParameter {
                                index: plans.len(),
                                key: g.key.clone(),
                                span: axis.span(),
                                dist: d,
                            });
                            // The design gives each row's value; the axis holds
                            // the median, one value (see `Grid::axes`).
                            AxisPlan::Values(vec![d.quantile(0.5)])
                        })
                }
            }
            Some(Ok(axis)) => errors.keep(plan_axis(&g.key, axis, src)),
            // Its error is reported already.
            Some(Err(_)) => None,
            None => match spec.default {
                Some(v) => Some(AxisPlan::Values(vec![v])),
                None => {
                    let taken = |name| guessed.contains(&name);
                    if !taken(spec.name) && !spec.alias.is_some_and(|a| taken(a.name)) {
                        errors.push(src.error(
                            &g.key,
                            params_span.clone(),
                            format!("missing required parameter `{}` ({})", spec.name, spec.doc),
                            &match spec.unit {
                                "" => format!("add `{} = <value>` under [parameters]", spec.name),
                                unit => format!(
                                    "add `{} = <value in {unit}>` under [parameters]",
                                    spec.name
                                ),
                            },
                        ));
                    }
                    None
                }
            },
        };
        plans.push(plan.map(|p| (g.key.clone(), p)));
    }

    if plans.iter().any(Option::is_none) {
        // Some axis is wrong already: the row count cannot be known, but the
        // values of the others are checked, as long as they are few enough
        // that a grid with them would be accepted.
        let partial = plans
            .iter()
            .flatten()
            .try_fold(1u64, |n, (_, p)| n.checked_mul(p.len()));
        if partial.is_some_and(|n| n <= limits.max_rows) {
            for ((spec, g), plan) in specs.iter().zip(&given).zip(plans) {
                if let (Some(g), Some((_, plan))) = (g, plan) {
                    errors.keep(check_physical(spec, g, &plan.materialize(), src));
                }
            }
        }
        return None;
    }
    let plans: Vec<(String, AxisPlan)> = plans.into_iter().flatten().collect();
    let given: Vec<Given> = given.into_iter().flatten().collect();
    // Past the limit nothing is materialized, so nothing more is checked.
    let rows = errors.keep(count_rows(&plans, limits, src, &params_span))?;

    let mut axes = Vec::with_capacity(specs.len());
    let mut fast_alias = None;
    let mut physical = true;
    for ((spec, g), (_, plan)) in specs.iter().zip(&given).zip(plans) {
        let values = plan.materialize();
        physical &= errors.keep(check_physical(spec, g, &values, src)).is_some();
        match g.alias {
            Some(factor) => {
                axes.push(values.iter().map(|&x| x * factor).collect());
                fast_alias = Some(values);
            }
            None => axes.push(values),
        }
    }
    if !physical {
        return None;
    }
    // A sampled parameter's values lie between its quantiles of 0 and 1.
    let mut extent = axes.clone();
    for p in &sampled {
        extent[p.index] = vec![p.dist.quantile(0.0), p.dist.quantile(1.0)];
    }
    if let Err(p) = (def.check_axes)(&extent) {
        let g = &given[p.parameter];
        let span = match g.raw.map(|p| &p.axis) {
            Some(Ok(v)) => v.span(),
            _ => params_span.clone(),
        };
        errors.push(src.error(&g.key, span, p.message, &p.hint));
        return None;
    }
    Some(Swept {
        axes,
        fast_alias,
        rows,
        sampled,
    })
}

/// The error of a grid file without `[parameters]`, naming what each model needs.
fn no_parameters(src: &Source) -> GridError {
    // "m, k and c (L, C and R for model = "electrical")".
    let required = |m: Model| {
        let names: Vec<&str> = m
            .def()
            .parameters
            .iter()
            .filter(|p| p.default.is_none())
            .map(|p| p.name)
            .collect();
        match names.split_last() {
            Some((last, [])) => last.to_string(),
            Some((last, rest)) => format!("{} and {last}", rest.join(", ")),
            None => String::new(),
        }
    };
    let others: Vec<String> = Model::ALL[1..]
        .iter()
        .map(|&m| format!("{} for model = \"{}\"", required(m), m.name()))
        .collect();
    src.error(
        "parameters",
        0..0,
        "the grid file has no [parameters] table".into(),
        &format!(
            "add [parameters] with {} ({}), as numbers, lists or ranges",
            required(Model::ALL[0]),
            others.join("; ")
        ),
    )
}

/// How the grid file gives one parameter: under its own key or its alias's.
struct Given<'a> {
    /// Dotted key, for messages.
    key: String,
    /// The key's name and unit.
    name: &'static str,
    unit: &'static str,
    /// The key and value as written, if any.
    raw: Option<&'a RawParameter>,
    /// The alias's factor to the parameter's unit, when given as the alias.
    alias: Option<f64>,
}

/// Physical validity of one parameter's values, as given (SPEC §1 table):
/// the rule of the registry, stated in the key and unit the file used.
fn check_physical(
    spec: &ParameterSpec,
    g: &Given,
    values: &[f64],
    src: &Source,
) -> Result<(), GridError> {
    let rule = spec.rule;
    let Some(bad) = values.iter().position(|&x| !rule.holds(x)) else {
        return Ok(());
    };
    let x = values[bad];
    // Point at the offending list element when there is one, else at the value.
    let span = match g.raw.map(|p| &p.axis) {
        Some(Ok(axis)) => match axis.get_ref() {
            RawAxis::List(items) => items[bad].span(),
            _ => axis.span(),
        },
        _ => 0..0,
    };
    let rule = rule.text();
    Err(src.error(
        &g.key,
        span,
        format!(
            "{} {} = {x} is not allowed: it must be {rule}",
            spec.doc, g.name
        ),
        &format!("give {} in {} with every value {rule}", g.name, g.unit),
    ))
}

/// The validated `[metrics]` table.
pub(super) struct Metrics {
    pub(super) groups: Vec<Group>,
    pub(super) critical_tolerance: f64,
    pub(super) horizon: f64,
    pub(super) settling_threshold: f64,
    pub(super) rise_limits: (f64, f64),
}

/// A finite number within `ok`, or an error naming `key` and the rule.
pub(super) fn bounded(
    key: &str,
    v: Option<Spanned<f64>>,
    default: f64,
    ok: impl Fn(f64) -> bool,
    rule: &str,
    src: &Source,
) -> Result<f64, GridError> {
    let Some(v) = v else { return Ok(default) };
    let name = key.rsplit('.').next().unwrap_or(key);
    let x = finite(key, &v, name, src)?;
    if ok(x) {
        Ok(x)
    } else {
        Err(src.error(
            key,
            v.span(),
            format!("{name} is {x}, but it must be {rule}"),
            &format!("set {name} {rule}"),
        ))
    }
}

/// The `[random]` table, checked against the model and the selected groups:
/// `Some(None)` without the `random` group, `None` on an error.
fn validate_random(
    raw: Option<Spanned<RawRandom>>,
    model: Model,
    selected: bool,
    src: &Source,
    errors: &mut Errors,
) -> Option<Option<Random>> {
    let span = raw.as_ref().map(Spanned::span);
    let raw = raw.map(Spanned::into_inner).unwrap_or_default();
    match (selected, span.clone()) {
        (false, Some(span)) => {
            errors.push(
                src.error(
                    "random",
                    span,
                    "a [random] table is given, but [metrics] groups does not include \"random\""
                        .into(),
                    "add \"random\" to groups, or remove the [random] table",
                ),
            );
            return None;
        }
        (false, None) => return Some(None),
        (true, _) => {}
    }
    let allowed = RandomInput::for_model(model);
    let input = match &raw.input {
        None => Some(allowed[0]),
        Some(i) => {
            let names: Vec<String> = allowed
                .iter()
                .map(|a| format!("\"{}\"", a.name()))
                .collect();
            match RandomInput::from_name(i.get_ref()) {
                Some(input) if allowed.contains(&input) => Some(input),
                found => {
                    let message = match found {
                        Some(_) => format!(
                            "the {} model takes no random input \"{}\"",
                            model.name(),
                            i.get_ref()
                        ),
                        None => format!("unknown random input \"{}\"", i.get_ref()),
                    };
                    let guess = closest(i.get_ref(), RandomInput::ALL.iter().map(|a| a.name()));
                    let hint = format!(
                        "{}the {} model takes input = {}",
                        if found.is_none() {
                            did_you_mean(guess).replace('`', "\"")
                        } else {
                            String::new()
                        },
                        model.name(),
                        names.join(" or ")
                    );
                    errors.push(src.error("random.input", i.span(), message, &hint));
                    None
                }
            }
        }
    };
    let kanai_tajimi = match (&raw.filter, input) {
        (None, _) => Some(false),
        (Some(f), Some(RandomInput::BaseAcceleration)) if f.get_ref() == "kanai_tajimi" => {
            Some(true)
        }
        (Some(f), Some(RandomInput::BaseAcceleration)) => {
            errors.push(src.error(
                "random.filter",
                f.span(),
                format!("unknown filter \"{}\"", f.get_ref()),
                "use filter = \"kanai_tajimi\" (with wg and zeta_g under [parameters]), or no filter for white noise",
            ));
            None
        }
        (Some(f), Some(other)) => {
            errors.push(src.error(
                "random.filter",
                f.span(),
                format!(
                    "filter = \"{}\" shapes a ground acceleration, but the input is \"{}\"",
                    f.get_ref(),
                    other.name()
                ),
                "remove the filter, or use input = \"base_acceleration\"",
            ));
            None
        }
        (Some(_), None) => None,
    };
    let classes: Vec<String> = crate::models::random::ROAD_CLASSES
        .iter()
        .map(|(c, _)| c.to_string())
        .collect();
    let road_class = match (&raw.road_class, input) {
        (None, Some(RandomInput::Road)) => {
            errors.push(src.error(
                "random.road_class",
                span.unwrap_or(0..0),
                "a road input needs its ISO 8608 class".into(),
                "add road_class = \"C\" (A to H, smoothest to roughest) under [random]",
            ));
            None
        }
        (None, _) => Some(None),
        (Some(c), Some(RandomInput::Road)) => match classes.iter().position(|x| x == c.get_ref()) {
            Some(i) => Some(Some(i)),
            None => {
                errors.push(src.error(
                    "random.road_class",
                    c.span(),
                    format!("unknown ISO 8608 road class \"{}\"", c.get_ref()),
                    &format!(
                        "use one of {} (capital letters, A the smoothest)",
                        classes.join(", ")
                    ),
                ));
                None
            }
        },
        (Some(c), Some(other)) => {
            errors.push(src.error(
                "random.road_class",
                c.span(),
                format!(
                    "road_class = \"{}\" is the class of a road, but the input is \"{}\"",
                    c.get_ref(),
                    other.name()
                ),
                "remove road_class, or use input = \"road\"",
            ));
            None
        }
        (Some(_), None) => None,
    };
    let duration = match &raw.duration {
        None => Some(crate::models::random::DEFAULT_DURATION),
        Some(d) if d.get_ref().is_finite() && *d.get_ref() > 0.0 => Some(*d.get_ref()),
        Some(d) => {
            errors.push(src.error(
                "random.duration",
                d.span(),
                format!(
                    "duration is {}, but it must be finite and > 0 (seconds)",
                    d.get_ref()
                ),
                "set duration = 30.0, the time over which the expected largest peak is taken",
            ));
            None
        }
    };
    Some(Some(Random {
        input: input?,
        kanai_tajimi: kanai_tajimi?,
        road_class: road_class?,
        duration: duration?,
    }))
}

pub(super) fn validate_metrics(
    raw: Option<RawMetrics>,
    src: &Source,
    errors: &mut Errors,
) -> Option<Metrics> {
    let raw = raw.unwrap_or_default();
    let groups = match raw.groups {
        None => Some(vec![Group::System, Group::Response]),
        Some(list) => {
            let list_span = list.span();
            let mut groups = Vec::new();
            let mut known = true;
            for g in list.into_inner() {
                match Group::from_name(g.get_ref()) {
                    Some(group) => groups.push(group),
                    None => {
                        known = false;
                        let names: Vec<_> = Group::ALL.iter().map(|g| g.name()).collect();
                        let guess = closest(g.get_ref(), names.iter().copied());
                        errors.push(src.error(
                            "metrics.groups",
                            g.span(),
                            format!("unknown metric group \"{}\"", g.get_ref()),
                            &format!(
                                "{}the groups are {}",
                                did_you_mean(guess).replace('`', "\""),
                                names.join(", ")
                            ),
                        ));
                    }
                }
            }
            if known && groups.is_empty() {
                errors.push(src.error(
                    "metrics.groups",
                    list_span,
                    "no metric group selected".into(),
                    "list at least one group, such as [\"system\", \"response\"]",
                ));
            }
            groups.sort();
            groups.dedup();
            (known && !groups.is_empty()).then_some(groups)
        }
    };
    let key = "metrics.critical_tolerance";
    let critical_tolerance = errors.keep(bounded(
        key,
        raw.critical_tolerance,
        DEFAULT_CRITICAL_TOLERANCE,
        |x| (0.0..1.0).contains(&x),
        "in [0, 1)",
        src,
    ));
    let horizon = errors.keep(bounded(
        "metrics.horizon",
        raw.horizon,
        DEFAULT_HORIZON,
        |x| x > 0.0,
        "> 0 (seconds)",
        src,
    ));
    let key = "metrics.settling_threshold";
    let settling_threshold = errors.keep(bounded(
        key,
        raw.settling_threshold,
        DEFAULT_SETTLING_THRESHOLD,
        |x| x > 0.0 && x < 1.0,
        "in (0, 1)",
        src,
    ));
    let rise_limits = match raw.rise_limits {
        None => Some(DEFAULT_RISE_LIMITS),
        Some(list) => {
            let span = list.span();
            let values: Vec<Option<f64>> = list
                .get_ref()
                .iter()
                .map(|v| errors.keep(finite("metrics.rise_limits", v, "a rise limit", src)))
                .collect();
            let values: Option<Vec<f64>> = values.into_iter().collect();
            match values.as_deref() {
                None => None,
                Some(&[lo, hi]) if (0.0..hi).contains(&lo) && hi <= 1.0 => Some((lo, hi)),
                Some(values) => {
                    errors.push(src.error(
                        "metrics.rise_limits",
                        span,
                        format!("rise_limits is {values:?}, but it must be two fractions 0 <= low < high <= 1"),
                        "write rise_limits = [0.1, 0.9]",
                    ));
                    None
                }
            }
        }
    };
    Some(Metrics {
        groups: groups?,
        critical_tolerance: critical_tolerance?,
        horizon: horizon?,
        settling_threshold: settling_threshold?,
        rise_limits: rise_limits?,
    })
}

/// The `[trajectory]` table; `rows`, the metrics table's row count, when
/// the parameters are valid (else the trajectory's own count is not checked).
pub(super) fn validate_trajectory(
    raw: Spanned<RawTrajectory>,
    rows: Option<u64>,
    limits: Limits,
    src: &Source,
    errors: &mut Errors,
) -> Option<Trajectory> {
    let span = raw.span();
    let raw = raw.into_inner();
    let output = match raw.output {
        Some(p) if p.get_ref().is_empty() => {
            errors.push(src.error(
                "trajectory.output",
                p.span(),
                "the trajectory output path is empty".into(),
                "name a file, or remove the key for the default",
            ));
            None
        }
        Some(p) => Some(Some(PathBuf::from(p.into_inner()))),
        None => Some(None),
    };
    let t = match raw.t {
        Field::Given(t) => t,
        Field::Invalid => return None,
        Field::Absent => {
            errors.push(src.error(
                "trajectory.t",
                span,
                "the [trajectory] table has no sample times `t`".into(),
                "add t = { start = 0.0, stop = 10.0, num = 1001 }",
            ));
            return None;
        }
    };
    let plan = errors.keep(plan_axis("trajectory.t", &t, src))?;
    let traj_rows = match rows {
        None => None,
        Some(rows) => {
            let n = rows
                .checked_mul(plan.len())
                .filter(|&n| n <= limits.max_rows);
            if n.is_none() {
                errors.push(src.error(
                    "trajectory.t",
                    t.span(),
                    format!(
                        "the trajectory table would have {rows} combinations × {} times, above the limit of {}",
                        plan.len(),
                        limits.max_rows
                    ),
                    "sample fewer times or sweep fewer combinations, or raise the row limit",
                ));
                return None;
            }
            n
        }
    };
    let values = plan.materialize();
    if let Some(bad) = values.iter().find(|&&x| x < 0.0) {
        errors.push(src.error(
            "trajectory.t",
            t.span(),
            format!("sample time {bad} is negative"),
            "sample times start at t = 0 (the initial conditions)",
        ));
        return None;
    }
    Some(Trajectory {
        t: values,
        output: output?,
        rows: traj_rows?,
    })
}

pub(super) fn validate_output(
    raw: Option<RawOutput>,
    src: &Source,
    stem: &str,
    errors: &mut Errors,
) -> Option<(
    PathBuf,
    Compression,
    Option<usize>,
    crate::table::FloatEncoding,
)> {
    let raw = raw.unwrap_or_default();
    let path = match raw.path {
        None => Some(PathBuf::from(format!("{stem}.parquet"))),
        Some(p) if p.get_ref().is_empty() => {
            errors.push(src.error(
                "output",
                p.span(),
                "the output path is empty".into(),
                "name a file such as \"sweep.parquet\", or remove the key for the default",
            ));
            None
        }
        Some(p) => Some(PathBuf::from(p.into_inner())),
    };
    let compression = match raw.compression {
        None => Some(Compression::Zstd),
        Some(c) => match c.get_ref().as_str() {
            "zstd" => Some(Compression::Zstd),
            "snappy" => Some(Compression::Snappy),
            "lz4" => Some(Compression::Lz4),
            "none" => Some(Compression::None),
            other => {
                let guess = closest(other, ["zstd", "snappy", "lz4", "none"]);
                errors.push(src.error(
                    "output.compression",
                    c.span(),
                    format!("unknown compression \"{other}\""),
                    &format!(
                        "{}use \"zstd\", \"snappy\", \"lz4\" or \"none\"",
                        did_you_mean(guess).replace('`', "\"")
                    ),
                ));
                None
            }
        },
    };
    // Some(None): not given, the default for the grid's columns.
    let row_group_rows = match raw.row_group_rows {
        None => Some(None),
        Some(r) => {
            let n = *r.get_ref();
            if (1..=(1 << 26)).contains(&n) {
                Some(Some(n as usize))
            } else {
                errors.push(src.error(
                    "output.row_group_rows",
                    r.span(),
                    format!("row_group_rows is {n}, outside 1..=67108864"),
                    "use a power of two near 1048576 (the default)",
                ));
                None
            }
        }
    };
    let float_encoding = match raw.float_encoding {
        None => Some(crate::table::FloatEncoding::default()),
        Some(e) => match e.get_ref().as_str() {
            "byte_stream_split" => Some(crate::table::FloatEncoding::ByteStreamSplit),
            "plain" => Some(crate::table::FloatEncoding::Plain),
            other => {
                let guess = closest(other, ["byte_stream_split", "plain"]);
                errors.push(src.error(
                    "output.float_encoding",
                    e.span(),
                    format!("unknown float encoding \"{other}\""),
                    &format!(
                        "{}use \"byte_stream_split\" (the default) or \"plain\" (for readers \
                         without BYTE_STREAM_SPLIT, such as fastparquet)",
                        did_you_mean(guess).replace('`', "\"")
                    ),
                ));
                None
            }
        },
    };
    Some((path?, compression?, row_group_rows?, float_encoding?))
}

/// For a chain, a key such as `m3` with `dofs = 2` names a mass the chain
/// does not have: say so, and how to add it.
fn beyond_the_chain(model: Model, key: &str) -> String {
    let Some(spec) = model.chain() else {
        return String::new();
    };
    let ways = |d: Damping| d.parameters(spec.dofs).iter().any(|p| p == key);
    if let Some(way) = Damping::ALL
        .into_iter()
        .find(|&d| ways(d) && d != spec.damping)
    {
        return format!(
            "`{key}` gives the damping as damping = \"{}\" does, but this chain's damping is \"{}\" ({}): set damping = \"{}\" at the top, or remove `{key}`; ",
            way.name(),
            spec.damping.name(),
            spec.damping.parameters(spec.dofs).join(", "),
            way.name()
        );
    }
    let mut chars = key.chars();
    let kind = chars.next();
    match (kind, chars.as_str().parse::<usize>()) {
        (Some('m' | 'k' | 'c'), Ok(i)) if i > spec.dofs => format!(
            "the chain has dofs = {} masses, so there is no mass {i}: set dofs = {i} for a longer chain; ",
            spec.dofs
        ),
        _ => String::new(),
    }
}
