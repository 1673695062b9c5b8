//! Axis planning: each parameter's values as a plan whose length is known
//! before any value is computed, the row count checked against the limit,
//! then the values, computed as numpy computes them.

use std::ops::Range;

use toml::Spanned;

use super::GridError;
use super::Limits;
use super::diagnostics::Source;
use super::raw::{RawAxis, RawRange};

/// An axis whose length is known before its values are computed.
pub(super) enum AxisPlan {
    Values(Vec<f64>),
    Linear { start: f64, stop: f64, num: u64 },
    Log { start: f64, stop: f64, num: u64 },
    Step { start: f64, step: f64, num: u64 },
}

impl AxisPlan {
    pub(super) fn len(&self) -> u64 {
        match self {
            AxisPlan::Values(v) => v.len() as u64,
            AxisPlan::Linear { num, .. }
            | AxisPlan::Log { num, .. }
            | AxisPlan::Step { num, .. } => *num,
        }
    }

    /// The values, computed as numpy's linspace, geomspace and arange do, so that
    /// the same grid gives the same parameter values as a numpy script.
    pub(super) fn materialize(self) -> Vec<f64> {
        match self {
            AxisPlan::Values(v) => v,
            AxisPlan::Linear { start, stop, num } => linspace(start, stop, num as usize),
            AxisPlan::Log { start, stop, num } => {
                let mut v: Vec<f64> = linspace(start.log10(), stop.log10(), num as usize)
                    .into_iter()
                    .map(|e| 10f64.powf(e))
                    .collect();
                v[0] = start;
                if num > 1 {
                    v[num as usize - 1] = stop;
                }
                v
            }
            AxisPlan::Step { start, step, num } => {
                (0..num).map(|i| start + step * i as f64).collect()
            }
        }
    }
}

/// `num` evenly spaced values from `start` to `stop` inclusive (numpy's linspace).
pub fn linspace(start: f64, stop: f64, num: usize) -> Vec<f64> {
    if num == 1 {
        return vec![start];
    }
    let step = (stop - start) / (num - 1) as f64;
    let mut v: Vec<f64> = (0..num).map(|i| i as f64 * step + start).collect();
    v[num - 1] = stop;
    v
}

pub(super) fn finite(
    key: &str,
    v: &Spanned<f64>,
    what: &str,
    src: &Source,
) -> Result<f64, GridError> {
    let x = *v.get_ref();
    if x.is_finite() {
        Ok(x)
    } else {
        Err(src.error(
            key,
            v.span(),
            format!("{what} is {x}, which is not a finite number"),
            "write a finite decimal number",
        ))
    }
}

/// The most values one axis may have (80 MB of f64), checked before the
/// axis is materialized: the row limit alone would let one huge axis through.
pub const MAX_AXIS_VALUES: u64 = 10_000_000;

pub(super) fn plan_axis(
    key: &str,
    axis: &Spanned<RawAxis>,
    src: &Source,
) -> Result<AxisPlan, GridError> {
    let plan = plan_axis_unchecked(key, axis, src)?;
    if plan.len() > MAX_AXIS_VALUES {
        return Err(src.error(
            key,
            axis.span(),
            format!(
                "the axis has {} values, more than the {MAX_AXIS_VALUES} one axis may hold",
                plan.len()
            ),
            "use fewer values (a coarser step or a smaller num) on this axis",
        ));
    }
    Ok(plan)
}

pub(super) fn plan_axis_unchecked(
    key: &str,
    axis: &Spanned<RawAxis>,
    src: &Source,
) -> Result<AxisPlan, GridError> {
    match axis.get_ref() {
        RawAxis::Number(x) => {
            let x = finite(key, &Spanned::new(axis.span(), *x), "the value", src)?;
            Ok(AxisPlan::Values(vec![x]))
        }
        RawAxis::List(items) => {
            if items.is_empty() {
                return Err(src.error(
                    key,
                    axis.span(),
                    "the list is empty".into(),
                    "give at least one value, or remove the key to use its default",
                ));
            }
            let values = items
                .iter()
                .map(|v| finite(key, v, "a list element", src))
                .collect::<Result<Vec<_>, _>>()?;
            Ok(AxisPlan::Values(values))
        }
        RawAxis::Range(r) => plan_range(key, axis.span(), r, src),
        RawAxis::Dist(_) => Err(src.error(
            key,
            axis.span(),
            "a distribution is not a list of values here".into(),
            "give a number, a list or a range",
        )),
    }
}

pub(super) fn plan_range(
    key: &str,
    span: Range<usize>,
    r: &RawRange,
    src: &Source,
) -> Result<AxisPlan, GridError> {
    let start = finite(&format!("{key}.start"), &r.start, "start", src)?;
    let stop = finite(&format!("{key}.stop"), &r.stop, "stop", src)?;
    let log = match &r.scale {
        None => false,
        Some(s) => match s.get_ref().as_str() {
            "linear" => false,
            "log" => true,
            other => {
                return Err(src.error(
                    &format!("{key}.scale"),
                    s.span(),
                    format!("unknown scale \"{other}\""),
                    "use scale = \"log\" for geometric spacing, or omit it for even spacing",
                ));
            }
        },
    };
    match (&r.num, &r.step) {
        (Some(_), Some(_)) | (None, None) => Err(src.error(
            key,
            span,
            "a range needs exactly one of `num` or `step`".into(),
            "write { start = .., stop = .., num = N } or { start = .., stop = .., step = h }",
        )),
        (Some(num), None) => {
            let n = *num.get_ref();
            if n < 1 {
                return Err(src.error(
                    &format!("{key}.num"),
                    num.span(),
                    format!("num is {n}, but a range needs at least one value"),
                    "set num to 1 or more",
                ));
            }
            if log {
                if start <= 0.0 || stop <= 0.0 {
                    return Err(src.error(
                        key,
                        span,
                        format!("a log range needs start and stop > 0, got start = {start}, stop = {stop}"),
                        "use positive bounds, or drop scale = \"log\"",
                    ));
                }
                Ok(AxisPlan::Log {
                    start,
                    stop,
                    num: n as u64,
                })
            } else {
                Ok(AxisPlan::Linear {
                    start,
                    stop,
                    num: n as u64,
                })
            }
        }
        (None, Some(step)) => {
            let h = finite(&format!("{key}.step"), step, "step", src)?;
            if log {
                return Err(src.error(
                    &format!("{key}.scale"),
                    r.scale.as_ref().map_or(span.clone(), |s| s.span()),
                    "scale = \"log\" needs `num`, not `step`".into(),
                    "write { start, stop, num, scale = \"log\" }",
                ));
            }
            if h <= 0.0 {
                return Err(src.error(
                    &format!("{key}.step"),
                    step.span(),
                    format!("step is {h}, but it must be > 0"),
                    "use a positive step with stop >= start",
                ));
            }
            if stop < start {
                return Err(src.error(
                    key,
                    span,
                    format!("the range is empty: stop = {stop} is below start = {start}"),
                    "swap start and stop, or use num for a descending range",
                ));
            }
            // Same rule as numpy scripts: stop is included when hit up to rounding.
            let n = ((stop - start) / h * (1.0 + 1e-9)).floor() + 1.0;
            if n.is_nan() || n >= 9.0e15 {
                return Err(src.error(
                    &format!("{key}.step"),
                    step.span(),
                    format!("step {h} gives {n:e} values, more than can be swept"),
                    "use a larger step",
                ));
            }
            Ok(AxisPlan::Step {
                start,
                step: h,
                num: n as u64,
            })
        }
    }
}

pub(super) fn count_rows(
    plans: &[(String, AxisPlan)],
    limits: Limits,
    src: &Source,
    span: &Range<usize>,
) -> Result<u64, GridError> {
    let mut rows: u64 = 1;
    for (_, p) in plans {
        rows = rows.checked_mul(p.len()).ok_or_else(|| {
            src.error(
                "parameters",
                span.clone(),
                "the number of combinations overflows a 64-bit count".into(),
                "sweep fewer values per axis",
            )
        })?;
    }
    if rows > limits.max_rows {
        let sizes: Vec<String> = plans
            .iter()
            .map(|(k, p)| format!("{k}: {}", p.len()))
            .collect();
        return Err(src.error(
            "parameters",
            span.clone(),
            format!(
                "the grid has {rows} combinations ({}), above the limit of {}",
                sizes.join(", "),
                limits.max_rows
            ),
            "sweep fewer values, or raise the row limit",
        ));
    }
    Ok(rows)
}
