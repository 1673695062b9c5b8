//! Stage 2: the raw grid checked against the model's rules, its axes
//! expanded, its tables validated.

use std::path::PathBuf;

use toml::Spanned;

use super::axes::*;
use super::diagnostics::Source;
use super::raw::*;
use super::*;

pub(super) fn validate(
    raw: RawGrid,
    src: &Source,
    stem: &str,
    limits: Limits,
) -> Result<Grid, GridError> {
    let model = match &raw.model {
        None => Model::Mechanical,
        Some(m) => Model::from_name(m.get_ref()).ok_or_else(|| {
            let known: Vec<String> = Model::ALL
                .iter()
                .map(|m| format!("\"{}\" ({})", m.name(), m.def().summary))
                .collect();
            src.error(
                "model",
                m.span(),
                format!("unknown model \"{}\"", m.get_ref()),
                &format!("use model = {}", known.join(" or ")),
            )
        })?,
    };
    let def = model.def();
    let specs = def.parameters;
    let params = raw.parameters.ok_or_else(|| {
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
    })?;
    let params_span = params.span();
    let params = params.into_inner();
    for key in params.keys() {
        let known = specs
            .iter()
            .any(|p| p.name == key.get_ref() || p.alias.is_some_and(|a| a.name == key.get_ref()));
        if !known {
            let names: Vec<_> = specs.iter().map(|p| p.name).collect();
            return Err(src.error(
                &format!("parameters.{}", key.get_ref()),
                key.span(),
                format!(
                    "unknown parameter `{}` for the {} model",
                    key.get_ref(),
                    model.name()
                ),
                &format!(
                    "the parameters are {} (keys are case-sensitive)",
                    names.join(", ")
                ),
            ));
        }
    }
    let find = |name: &str| {
        params
            .iter()
            .find(|(k, _)| k.get_ref() == name)
            .map(|(_, v)| v)
    };

    // Which key gives each parameter: its own, or its alias (never both).
    let mut given = Vec::with_capacity(specs.len());
    for spec in specs {
        let own = find(spec.name);
        let alias = spec.alias.and_then(|a| find(a.name).map(|v| (a, v)));
        if let (Some(_), Some((a, v))) = (own, alias) {
            return Err(src.error(
                &format!("parameters.{}", a.name),
                v.span(),
                format!(
                    "both `{}` ({}) and `{}` ({}) are given; they are the same parameter",
                    spec.name, spec.unit, a.name, a.unit
                ),
                &format!("keep one of `{}` and `{}`", spec.name, a.name),
            ));
        }
        given.push(match alias {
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
        });
    }

    // Lengths first, so the row count is checked before anything is allocated.
    let mut plans = Vec::with_capacity(specs.len());
    for (spec, g) in specs.iter().zip(&given) {
        let plan = match g.raw {
            Some(axis) => plan_axis(&g.key, axis, src)?,
            None => match spec.default {
                Some(v) => AxisPlan::Values(vec![v]),
                None => {
                    return Err(src.error(
                        &g.key,
                        params_span.clone(),
                        format!("missing required parameter `{}` ({})", spec.name, spec.doc),
                        &format!(
                            "add `{} = <value in {}>` under [parameters]",
                            spec.name, spec.unit
                        ),
                    ));
                }
            },
        };
        plans.push((g.key.clone(), plan));
    }
    let rows = count_rows(&plans, limits, src, &params_span)?;

    let mut axes = Vec::with_capacity(specs.len());
    let mut fast_alias = None;
    for ((spec, g), (_, plan)) in specs.iter().zip(&given).zip(plans) {
        let values = plan.materialize();
        check_physical(spec, g, &values, src)?;
        match g.alias {
            Some(factor) => {
                axes.push(values.iter().map(|&x| x * factor).collect());
                fast_alias = Some(values);
            }
            None => axes.push(values),
        }
    }
    if let Err(p) = (def.check_axes)(&axes) {
        let g = &given[p.parameter];
        let span = g.raw.map_or(params_span.clone(), |v| v.span());
        return Err(src.error(&g.key, span, p.message, &p.hint));
    }

    let metrics = validate_metrics(raw.metrics, src)?;
    let (output, compression, row_group_rows) = validate_output(raw.output, src, stem)?;
    let trajectory = raw
        .trajectory
        .map(|t| validate_trajectory(t, rows, limits, src))
        .transpose()?;
    Ok(Grid {
        model,
        axes,
        fast_alias,
        groups: metrics.groups,
        critical_tolerance: metrics.critical_tolerance,
        horizon: metrics.horizon,
        settling_threshold: metrics.settling_threshold,
        rise_limits: metrics.rise_limits,
        trajectory,
        output,
        compression,
        row_group_rows,
        rows,
        source: src.text.to_owned(),
    })
}

/// How the grid file gives one parameter: under its own key or its alias's.
struct Given<'a> {
    /// Dotted key, for messages.
    key: String,
    /// The key's name and unit.
    name: &'static str,
    unit: &'static str,
    /// The value as written, if any.
    raw: Option<&'a Spanned<RawAxis>>,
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
    let span = match g.raw.map(|r| (r.get_ref(), r.span())) {
        Some((RawAxis::List(items), _)) => items[bad].span(),
        Some((_, s)) => s,
        None => 0..0,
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

pub(super) fn validate_metrics(
    raw: Option<Spanned<RawMetrics>>,
    src: &Source,
) -> Result<Metrics, GridError> {
    let default_groups = vec![Group::System, Group::Response];
    let Some(raw) = raw.map(Spanned::into_inner) else {
        return Ok(Metrics {
            groups: default_groups,
            critical_tolerance: DEFAULT_CRITICAL_TOLERANCE,
            horizon: DEFAULT_HORIZON,
            settling_threshold: DEFAULT_SETTLING_THRESHOLD,
            rise_limits: DEFAULT_RISE_LIMITS,
        });
    };
    let groups = match raw.groups {
        None => default_groups,
        Some(list) => {
            let list_span = list.span();
            let mut groups = Vec::new();
            for g in list.into_inner() {
                let group = Group::from_name(g.get_ref()).ok_or_else(|| {
                    let names: Vec<_> = Group::ALL.iter().map(|g| g.name()).collect();
                    src.error(
                        "metrics.groups",
                        g.span(),
                        format!("unknown metric group \"{}\"", g.get_ref()),
                        &format!("the groups are {}", names.join(", ")),
                    )
                })?;
                groups.push(group);
            }
            if groups.is_empty() {
                return Err(src.error(
                    "metrics.groups",
                    list_span,
                    "no metric group selected".into(),
                    "list at least one group, such as [\"system\", \"response\"]",
                ));
            }
            groups.sort();
            groups.dedup();
            groups
        }
    };
    let key = "metrics.critical_tolerance";
    let critical_tolerance = bounded(
        key,
        raw.critical_tolerance,
        DEFAULT_CRITICAL_TOLERANCE,
        |x| (0.0..1.0).contains(&x),
        "in [0, 1)",
        src,
    )?;
    let horizon = bounded(
        "metrics.horizon",
        raw.horizon,
        DEFAULT_HORIZON,
        |x| x > 0.0,
        "> 0 (seconds)",
        src,
    )?;
    let key = "metrics.settling_threshold";
    let settling_threshold = bounded(
        key,
        raw.settling_threshold,
        DEFAULT_SETTLING_THRESHOLD,
        |x| x > 0.0 && x < 1.0,
        "in (0, 1)",
        src,
    )?;
    let rise_limits = match raw.rise_limits {
        None => DEFAULT_RISE_LIMITS,
        Some(list) => {
            let span = list.span();
            let values = list
                .get_ref()
                .iter()
                .map(|v| finite("metrics.rise_limits", v, "a rise limit", src))
                .collect::<Result<Vec<_>, _>>()?;
            match values[..] {
                [lo, hi] if (0.0..hi).contains(&lo) && hi <= 1.0 => (lo, hi),
                _ => {
                    return Err(src.error(
                        "metrics.rise_limits",
                        span,
                        format!("rise_limits is {values:?}, but it must be two fractions 0 <= low < high <= 1"),
                        "write rise_limits = [0.1, 0.9]",
                    ));
                }
            }
        }
    };
    Ok(Metrics {
        groups,
        critical_tolerance,
        horizon,
        settling_threshold,
        rise_limits,
    })
}

pub(super) fn validate_trajectory(
    raw: Spanned<RawTrajectory>,
    rows: u64,
    limits: Limits,
    src: &Source,
) -> Result<Trajectory, GridError> {
    let span = raw.span();
    let raw = raw.into_inner();
    let t = raw.t.ok_or_else(|| {
        src.error(
            "trajectory.t",
            span.clone(),
            "the [trajectory] table has no sample times `t`".into(),
            "add t = { start = 0.0, stop = 10.0, num = 1001 }",
        )
    })?;
    let plan = plan_axis("trajectory.t", &t, src)?;
    let traj_rows = rows.checked_mul(plan.len()).filter(|&n| n <= limits.max_rows).ok_or_else(|| {
        src.error(
            "trajectory.t",
            t.span(),
            format!(
                "the trajectory table would have {rows} combinations × {} times, above the limit of {}",
                plan.len(),
                limits.max_rows
            ),
            "sample fewer times or sweep fewer combinations, or pass --max-rows",
        )
    })?;
    let values = plan.materialize();
    if let Some(bad) = values.iter().find(|&&x| x < 0.0) {
        return Err(src.error(
            "trajectory.t",
            t.span(),
            format!("sample time {bad} is negative"),
            "sample times start at t = 0 (the initial conditions)",
        ));
    }
    let output = match raw.output {
        Some(p) if p.get_ref().is_empty() => {
            return Err(src.error(
                "trajectory.output",
                p.span(),
                "the trajectory output path is empty".into(),
                "name a file, or remove the key for the default",
            ));
        }
        Some(p) => Some(PathBuf::from(p.into_inner())),
        None => None,
    };
    Ok(Trajectory {
        t: values,
        output,
        rows: traj_rows,
    })
}

pub(super) fn validate_output(
    raw: Option<Spanned<RawOutput>>,
    src: &Source,
    stem: &str,
) -> Result<(PathBuf, Compression, usize), GridError> {
    let default_path = PathBuf::from(format!("{stem}.parquet"));
    let Some(raw) = raw else {
        return Ok((default_path, Compression::Zstd, DEFAULT_ROW_GROUP_ROWS));
    };
    let outer = raw.span();
    let raw = raw.into_inner().0;
    let path = match raw.path {
        None => default_path,
        Some(p) => {
            let span = if p.span().is_empty() {
                outer.clone()
            } else {
                p.span()
            };
            if p.get_ref().is_empty() {
                return Err(src.error(
                    "output",
                    span,
                    "the output path is empty".into(),
                    "name a file such as \"sweep.parquet\", or remove the key for the default",
                ));
            }
            PathBuf::from(p.into_inner())
        }
    };
    let compression = match raw.compression {
        None => Compression::Zstd,
        Some(c) => match c.get_ref().as_str() {
            "zstd" => Compression::Zstd,
            "snappy" => Compression::Snappy,
            "lz4" => Compression::Lz4,
            "none" => Compression::None,
            other => {
                return Err(src.error(
                    "output.compression",
                    c.span(),
                    format!("unknown compression \"{other}\""),
                    "use \"zstd\", \"snappy\", \"lz4\" or \"none\"",
                ));
            }
        },
    };
    let row_group_rows = match raw.row_group_rows {
        None => DEFAULT_ROW_GROUP_ROWS,
        Some(r) => {
            let n = *r.get_ref();
            if !(1..=(1 << 26)).contains(&n) {
                return Err(src.error(
                    "output.row_group_rows",
                    r.span(),
                    format!("row_group_rows is {n}, outside 1..=67108864"),
                    "use a power of two near 1048576 (the default)",
                ));
            }
            n as usize
        }
    };
    Ok((path, compression, row_group_rows))
}
