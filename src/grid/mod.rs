//! Grid files: TOML text → validated [`Grid`].
//!
//! Parsing happens in two stages. First serde deserializes the text into raw
//! structs that refuse unknown keys and keep the span of every value. Then
//! `validate` checks each value against the model's rules and expands the axes.
//! Every error names the key, the value, its line and column, and the fix.
//!
//! The number of combinations is computed from the axis lengths, with overflow
//! checks and a row limit, before any axis is materialized.

use std::collections::BTreeMap;
use std::fmt;
use std::ops::Range;
use std::path::{Path, PathBuf};

use serde::Deserialize;
use serde::de::value::{MapAccessDeserializer, SeqAccessDeserializer};
use serde::de::{self, Deserializer, MapAccess, SeqAccess, Visitor};
use toml::Spanned;

use crate::columns::{self, Group};
use crate::error::GridError;

/// Which physical system a grid sweeps.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Model {
    /// `m y'' + c y' + k y = f0 sin(wf t)`.
    Mechanical,
    /// Series RLC: `L q'' + R q' + q / C = V0 sin(wf t)`.
    Electrical,
}

impl Model {
    /// The name used in grid files.
    pub fn name(self) -> &'static str {
        match self {
            Model::Mechanical => "mechanical",
            Model::Electrical => "electrical",
        }
    }

    /// The mechanical twin of the six slow parameters of a row, in row order:
    /// the electrical (L, C, R, V0, q0, i0) map to (m, k, c, f0, y0, v0) =
    /// (L, 1/C, R, V0, q0, i0); mechanical parameters are returned as they are.
    pub fn mechanical(self, slow: [f64; 6]) -> [f64; 6] {
        match self {
            Model::Mechanical => slow,
            Model::Electrical => {
                let [l, c, r, v0, q0, i0] = slow;
                [l, 1.0 / c, r, v0, q0, i0]
            }
        }
    }
}

/// Parquet compression codec of the output.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Compression {
    /// zstd level 1 (the default): fast, and small on repetitive columns.
    Zstd,
    /// Snappy.
    Snappy,
    /// LZ4 (raw).
    Lz4,
    /// No compression.
    None,
}

/// Default row limit: refuse sweeps beyond ten billion rows unless overridden.
pub const DEFAULT_MAX_ROWS: u64 = 10_000_000_000;
/// Default `[output] row_group_rows`.
pub const DEFAULT_ROW_GROUP_ROWS: usize = 1 << 20;
/// Default `[metrics] critical_tolerance`.
pub const DEFAULT_CRITICAL_TOLERANCE: f64 = 1e-9;

/// A validated grid: axes, metric selection and output settings.
#[derive(Clone, Debug, PartialEq)]
pub struct Grid {
    /// The model swept.
    pub model: Model,
    /// Axis values in row order, slowest to fastest (see [`columns::parameters`]).
    pub axes: [Vec<f64>; 7],
    /// Selected metric groups, in output order.
    pub groups: Vec<Group>,
    /// |ζ − 1| at or below which a system counts as critically damped.
    pub critical_tolerance: f64,
    /// End of the window of the `transient` peak search, s.
    pub horizon: f64,
    /// Settling band as a fraction of the reference amplitude.
    pub settling_threshold: f64,
    /// Fractions of the final value between which the step rise time runs.
    pub rise_limits: (f64, f64),
    /// The optional trajectory table.
    pub trajectory: Option<Trajectory>,
    /// Output path from the grid file (relative to the working directory).
    pub output: PathBuf,
    /// Output compression.
    pub compression: Compression,
    /// Rows per Parquet row group.
    pub row_group_rows: usize,
    /// Number of combinations (rows).
    pub rows: u64,
    /// The grid file's text, stored in the output's metadata.
    pub source: String,
}

/// The `[trajectory]` table: y(t), v(t) of every combination at times `t`.
#[derive(Clone, Debug, PartialEq)]
pub struct Trajectory {
    /// Sample times, s.
    pub t: Vec<f64>,
    /// Output path from the grid file; `None`: the metrics output's name + `-trajectory`.
    pub output: Option<PathBuf>,
    /// Rows of the trajectory table (combinations × times).
    pub rows: u64,
}

/// Default `[metrics] horizon`, s.
pub const DEFAULT_HORIZON: f64 = 30.0;
/// Default `[metrics] settling_threshold`.
pub const DEFAULT_SETTLING_THRESHOLD: f64 = 0.02;
/// Default `[metrics] rise_limits`.
pub const DEFAULT_RISE_LIMITS: (f64, f64) = (0.1, 0.9);

impl Grid {
    /// The parameter values of row `point`, slowest axis first: the digits of
    /// `point` in the mixed radix of the axis lengths (SPEC §3).
    pub fn parameters_at(&self, point: u64) -> [f64; 7] {
        let mut rest = point;
        let mut v = [0.0; 7];
        for i in (0..7).rev() {
            let size = self.axes[i].len() as u64;
            v[i] = self.axes[i][(rest % size) as usize];
            rest /= size;
        }
        v
    }

    /// Number of values of the fastest axis (wf): rows that share one system.
    pub fn inner_len(&self) -> usize {
        self.axes[6].len()
    }
}

/// Options of validation that come from the command line, not the file.
#[derive(Clone, Copy, Debug)]
pub struct Limits {
    /// Refuse grids with more rows than this.
    pub max_rows: u64,
}

impl Default for Limits {
    fn default() -> Self {
        Limits {
            max_rows: DEFAULT_MAX_ROWS,
        }
    }
}

// ---------------------------------------------------------------------------
// Stage 1: raw deserialization, unknown keys refused, spans kept.

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawGrid {
    model: Option<Spanned<String>>,
    output: Option<Spanned<RawOutput>>,
    parameters: Option<Spanned<BTreeMap<Spanned<String>, Spanned<RawAxis>>>>,
    metrics: Option<Spanned<RawMetrics>>,
    trajectory: Option<Spanned<RawTrajectory>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawTrajectory {
    t: Option<Spanned<RawAxis>>,
    output: Option<Spanned<String>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawMetrics {
    groups: Option<Spanned<Vec<Spanned<String>>>>,
    critical_tolerance: Option<Spanned<f64>>,
    horizon: Option<Spanned<f64>>,
    settling_threshold: Option<Spanned<f64>>,
    rise_limits: Option<Spanned<Vec<Spanned<f64>>>>,
}

/// `output = "path"`, or an `[output]` table with `path`, `compression`,
/// `row_group_rows`; both become the table's fields.
struct RawOutput(RawOutputTable);

#[derive(Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawOutputTable {
    path: Option<Spanned<String>>,
    compression: Option<Spanned<String>>,
    row_group_rows: Option<Spanned<i64>>,
}

impl<'de> Deserialize<'de> for RawOutput {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = RawOutput;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a file path, or a table with path, compression, row_group_rows")
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<RawOutput, E> {
                // A bare string has no inner span; the caller uses the outer one.
                Ok(RawOutput(RawOutputTable {
                    path: Some(Spanned::new(0..0, v.to_owned())),
                    ..RawOutputTable::default()
                }))
            }
            fn visit_map<A: MapAccess<'de>>(self, map: A) -> Result<RawOutput, A::Error> {
                RawOutputTable::deserialize(MapAccessDeserializer::new(map)).map(RawOutput)
            }
        }
        d.deserialize_any(V)
    }
}

/// One parameter's values as written: a number, a list, or a range table.
enum RawAxis {
    Number(f64),
    List(Vec<Spanned<f64>>),
    Range(RawRange),
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawRange {
    start: Spanned<f64>,
    stop: Spanned<f64>,
    num: Option<Spanned<i64>>,
    step: Option<Spanned<f64>>,
    scale: Option<Spanned<String>>,
}

impl<'de> Deserialize<'de> for RawAxis {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = RawAxis;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a number, a list of numbers, or a range table {start, stop, num|step}")
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> Result<RawAxis, E> {
                Ok(RawAxis::Number(v))
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<RawAxis, E> {
                Ok(RawAxis::Number(v as f64))
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<RawAxis, E> {
                Ok(RawAxis::Number(v as f64))
            }
            fn visit_seq<A: SeqAccess<'de>>(self, seq: A) -> Result<RawAxis, A::Error> {
                Vec::deserialize(SeqAccessDeserializer::new(seq)).map(RawAxis::List)
            }
            fn visit_map<A: MapAccess<'de>>(self, map: A) -> Result<RawAxis, A::Error> {
                RawRange::deserialize(MapAccessDeserializer::new(map)).map(RawAxis::Range)
            }
        }
        d.deserialize_any(V)
    }
}

// ---------------------------------------------------------------------------
// Stage 2: validation.

/// Where each error points: converts byte spans to lines and columns.
struct Source<'a> {
    text: &'a str,
}

impl Source<'_> {
    fn error(&self, key: &str, span: Range<usize>, message: String, hint: &str) -> GridError {
        let (line, column) = line_col(self.text, span.start);
        GridError {
            key: key.to_owned(),
            line,
            column,
            message,
            hint: hint.to_owned(),
        }
    }
}

/// 1-based line and column (in characters) of byte offset `at` in `text`.
pub fn line_col(text: &str, at: usize) -> (usize, usize) {
    let at = at.min(text.len());
    let before = &text[..at];
    let line = before.matches('\n').count() + 1;
    let line_start = before.rfind('\n').map_or(0, |i| i + 1);
    (line, before[line_start..].chars().count() + 1)
}

/// The dotted key whose value contains byte offset `at`, as well as a line
/// scan can tell: the last `[table]` header above it and the key before the
/// `=` on its line. Used to name the key in errors the TOML parser reports
/// with a position only. Empty when no key is on that line.
pub fn key_at(text: &str, at: usize) -> String {
    let at = at.min(text.len());
    let line_start = text[..at].rfind('\n').map_or(0, |i| i + 1);
    let line = text[line_start..].lines().next().unwrap_or("");
    let table = text[..line_start].lines().rev().find_map(|l| {
        let l = l.trim();
        (l.starts_with('[') && !l.starts_with("[["))
            .then(|| l.trim_matches(['[', ']', ' ']).to_owned())
    });
    let key = line
        .split_once('=')
        .map(|(k, _)| k.trim().trim_matches('"').to_owned());
    match (table, key) {
        (_, None) => String::new(),
        (Some(t), Some(k)) if !k.is_empty() && !k.starts_with('[') => format!("{t}.{k}"),
        (None, Some(k)) if !k.is_empty() && !k.starts_with('[') => k,
        _ => String::new(),
    }
}

/// Parses and validates grid-file text. `stem` names the default output file.
pub fn parse(text: &str, stem: &str, limits: Limits) -> Result<Grid, GridError> {
    let src = Source { text };
    let raw: RawGrid = toml::from_str(text).map_err(|e| {
        let span = e.span().unwrap_or(0..0);
        src.error(
            &key_at(text, span.start),
            span,
            e.message().trim_end().to_owned(),
            "see the grid format in the README",
        )
    })?;
    validate(raw, &src, stem, limits)
}

/// Reads, parses and validates the grid file at `path`.
pub fn load(path: &Path, limits: Limits) -> Result<Grid, crate::Error> {
    let text = std::fs::read_to_string(path).map_err(|source| match source.kind() {
        // The file exists but is not text: an invalid grid, not a missing one.
        std::io::ErrorKind::InvalidData => crate::Error::Grid {
            path: path.to_owned(),
            error: Box::new(GridError {
                key: String::new(),
                line: 1,
                column: 1,
                message: format!("the file is not UTF-8 text ({source})"),
                hint: "save the grid file as UTF-8".into(),
            }),
        },
        _ => crate::Error::GridNotFound {
            path: path.to_owned(),
            source,
        },
    })?;
    let stem = path
        .file_stem()
        .map_or_else(|| "sweep".into(), |s| s.to_string_lossy().into_owned());
    parse(&text, &stem, limits).map_err(|error| crate::Error::Grid {
        path: path.to_owned(),
        error: Box::new(error),
    })
}

fn validate(raw: RawGrid, src: &Source, stem: &str, limits: Limits) -> Result<Grid, GridError> {
    let model = match &raw.model {
        None => Model::Mechanical,
        Some(m) => match m.get_ref().as_str() {
            "mechanical" => Model::Mechanical,
            "electrical" => Model::Electrical,
            other => {
                return Err(src.error(
                    "model",
                    m.span(),
                    format!("unknown model \"{other}\""),
                    "use model = \"mechanical\" (mass-spring-damper) or \"electrical\" (series RLC)",
                ));
            }
        },
    };
    let specs = columns::parameters(model);
    let params = raw.parameters.ok_or_else(|| {
        src.error(
            "parameters",
            0..0,
            "the grid file has no [parameters] table".into(),
            "add [parameters] with m, k and c (L, C and R for model = \"electrical\"), as numbers, lists or ranges",
        )
    })?;
    let params_span = params.span();
    let params = params.into_inner();
    for key in params.keys() {
        if !specs.iter().any(|p| p.name == key.get_ref()) {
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

    // Lengths first, so the row count is checked before anything is allocated.
    let mut plans = Vec::with_capacity(7);
    for spec in specs {
        let key = format!("parameters.{}", spec.name);
        let plan = match find(spec.name) {
            Some(axis) => plan_axis(&key, axis, src)?,
            None => match spec.default {
                Some(v) => AxisPlan::Values(vec![v]),
                None => {
                    return Err(src.error(
                        &key,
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
        plans.push((key, plan));
    }
    let rows = count_rows(&plans, limits, src, &params_span)?;

    let mut axes: [Vec<f64>; 7] = Default::default();
    for (i, (key, plan)) in plans.into_iter().enumerate() {
        let values = plan.materialize();
        check_physical(model, i, &key, &values, find(specs[i].name), src)?;
        axes[i] = values;
    }
    let stiffness = find(specs[1].name).map_or(params_span.clone(), |v| v.span());
    check_derived(
        model,
        &axes,
        &format!("parameters.{}", specs[1].name),
        stiffness,
        src,
    )?;

    let metrics = validate_metrics(raw.metrics, src)?;
    let (output, compression, row_group_rows) = validate_output(raw.output, src, stem)?;
    let trajectory = raw
        .trajectory
        .map(|t| validate_trajectory(t, rows, limits, src))
        .transpose()?;
    Ok(Grid {
        model,
        axes,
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

/// An axis whose length is known before its values are computed.
enum AxisPlan {
    Values(Vec<f64>),
    Linear { start: f64, stop: f64, num: u64 },
    Log { start: f64, stop: f64, num: u64 },
    Step { start: f64, step: f64, num: u64 },
}

impl AxisPlan {
    fn len(&self) -> u64 {
        match self {
            AxisPlan::Values(v) => v.len() as u64,
            AxisPlan::Linear { num, .. }
            | AxisPlan::Log { num, .. }
            | AxisPlan::Step { num, .. } => *num,
        }
    }

    /// The values, computed as numpy's linspace, geomspace and arange do, so that
    /// the same grid gives the same parameter values as a numpy script.
    fn materialize(self) -> Vec<f64> {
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

fn finite(key: &str, v: &Spanned<f64>, what: &str, src: &Source) -> Result<f64, GridError> {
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

fn plan_axis(key: &str, axis: &Spanned<RawAxis>, src: &Source) -> Result<AxisPlan, GridError> {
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

fn plan_axis_unchecked(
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
    }
}

fn plan_range(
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

fn count_rows(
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
            "sweep fewer values, or pass --max-rows to raise the limit",
        ));
    }
    Ok(rows)
}

/// Physical validity of axis `index` of `model` (SPEC §1 table).
/// Checks that every combination of the mass and stiffness axes (L and 1/C)
/// gives finite, non-zero k/m and k·m, so wn, ζ and everything after them
/// exist as numbers: each value may be valid alone and the pair overflow.
/// The extremes are the corners of the two axes, since both are monotone.
fn check_derived(
    model: Model,
    axes: &[Vec<f64>; 7],
    key: &str,
    span: Range<usize>,
    src: &Source,
) -> Result<(), GridError> {
    let bounds = |v: &[f64]| {
        v.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), &x| {
            (lo.min(x), hi.max(x))
        })
    };
    let (m_lo, m_hi) = bounds(&axes[0]);
    let (k_lo, k_hi) = match model {
        Model::Mechanical => bounds(&axes[1]),
        Model::Electrical => {
            let (c_lo, c_hi) = bounds(&axes[1]);
            (1.0 / c_hi, 1.0 / c_lo)
        }
    };
    let checks = [
        (k_hi / m_lo, "k/m"),
        (k_lo / m_hi, "k/m"),
        (k_hi * m_hi, "k·m"),
        (k_lo * m_lo, "k·m"),
    ];
    for (x, what) in checks {
        if !(x.is_finite() && x > 0.0) {
            let names = match model {
                Model::Mechanical => "m and k",
                Model::Electrical => "L and C (k = 1/C)",
            };
            return Err(src.error(
                key,
                span,
                format!(
                    "the axes of {names} reach {what} = {x:e}, which cannot be represented \
                     (m from {m_lo:e} to {m_hi:e}, k from {k_lo:e} to {k_hi:e})"
                ),
                "rescale the units or narrow the ranges so that k/m and k·m stay within 1e-300..1e300",
            ));
        }
    }
    Ok(())
}

fn check_physical(
    model: Model,
    index: usize,
    key: &str,
    values: &[f64],
    raw: Option<&Spanned<RawAxis>>,
    src: &Source,
) -> Result<(), GridError> {
    let spec = &columns::parameters(model)[index];
    let (ok, rule): (fn(f64) -> bool, &str) = match (model, spec.name) {
        (Model::Mechanical, "m" | "k") | (Model::Electrical, "L" | "C") => (|x| x > 0.0, "> 0"),
        (Model::Mechanical, "c") | (Model::Electrical, "R") | (_, "wf") => (|x| x >= 0.0, ">= 0"),
        _ => (|x| x.is_finite(), "finite"),
    };
    let Some(bad) = values.iter().position(|&x| !(ok(x) && x.is_finite())) else {
        return Ok(());
    };
    let x = values[bad];
    // Point at the offending list element when there is one, else at the value.
    let span = match raw.map(|r| (r.get_ref(), r.span())) {
        Some((RawAxis::List(items), _)) => items[bad].span(),
        Some((_, s)) => s,
        None => 0..0,
    };
    Err(src.error(
        key,
        span,
        format!(
            "{} {} = {x} is not allowed: it must be {rule}",
            spec.doc, spec.name
        ),
        &format!(
            "give {} in {} with every value {rule}",
            spec.name, spec.unit
        ),
    ))
}

/// The validated `[metrics]` table.
struct Metrics {
    groups: Vec<Group>,
    critical_tolerance: f64,
    horizon: f64,
    settling_threshold: f64,
    rise_limits: (f64, f64),
}

/// A finite number within `ok`, or an error naming `key` and the rule.
fn bounded(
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

fn validate_metrics(raw: Option<Spanned<RawMetrics>>, src: &Source) -> Result<Metrics, GridError> {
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

fn validate_trajectory(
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

fn validate_output(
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

#[cfg(test)]
mod tests {
    use super::*;

    fn grid(text: &str) -> Result<Grid, GridError> {
        parse(text, "g", Limits::default())
    }

    #[test]
    fn ranges_expand_like_numpy() {
        let g = grid(
            "[parameters]\nm = 1\nk = [1.0, 2.0]\nc = { start = 0.0, stop = 1.0, num = 5 }\n\
             wf = { start = 0.0, stop = 0.3, step = 0.1 }\nf0 = { start = 0.01, stop = 100.0, num = 5, scale = \"log\" }\n",
        )
        .unwrap();
        assert_eq!(g.axes[0], vec![1.0]);
        assert_eq!(g.axes[1], vec![1.0, 2.0]);
        assert_eq!(g.axes[2], vec![0.0, 0.25, 0.5, 0.75, 1.0]);
        // 0.3 / 0.1 rounds below 3 in binary; the stop is still included.
        assert_eq!(g.axes[6].len(), 4);
        assert!((g.axes[6][3] - 0.3).abs() < 1e-15);
        assert_eq!(g.axes[3][0], 0.01);
        assert!((g.axes[3][2] - 1.0).abs() < 1e-15);
        assert_eq!(g.axes[3][4], 100.0);
        assert_eq!(g.rows, 2 * 5 * 4 * 5);
        assert_eq!(g.axes[4], vec![0.0]); // y0 default
        assert_eq!(g.output, PathBuf::from("g.parquet"));
    }

    #[test]
    fn output_table_and_string() {
        let g = grid("output = \"x.parquet\"\n[parameters]\nm=1\nk=1\nc=0\n").unwrap();
        assert_eq!(g.output, PathBuf::from("x.parquet"));
        let g = grid(
            "[parameters]\nm=1\nk=1\nc=0\n[output]\ncompression = \"snappy\"\nrow_group_rows = 1000\n",
        )
        .unwrap();
        assert_eq!(g.compression, Compression::Snappy);
        assert_eq!(g.row_group_rows, 1000);
    }

    #[test]
    fn errors_name_key_value_and_line() {
        let e = grid("[parameters]\nm = 1\nk = -2.5\nc = 0\n").unwrap_err();
        assert_eq!((e.key.as_str(), e.line, e.column), ("parameters.k", 3, 5));
        assert!(e.message.contains("-2.5"), "{}", e.message);

        let e = grid("[parameters]\nm = 1\nk = 1\nc = [0.1, -1]\n").unwrap_err();
        assert_eq!((e.line, e.column), (4, 11));

        let e = grid("[parameters]\nm = 1\nk = 1\nc = 0\nmass = 3\n").unwrap_err();
        assert_eq!((e.key.as_str(), e.line), ("parameters.mass", 5));

        let e =
            grid("[parameters]\nm = 1\nk = 1\nc = 0\n[metrics]\ngroups = [\"system\", \"nope\"]\n")
                .unwrap_err();
        assert_eq!(
            (e.key.as_str(), e.line, e.column),
            ("metrics.groups", 6, 21)
        );

        let e = grid("bogus = 1\n[parameters]\nm = 1\nk = 1\nc = 0\n").unwrap_err();
        assert_eq!(e.line, 1);
        assert!(e.message.contains("bogus"), "{}", e.message);

        let e = grid("[parameters]\nm = nan\nk = 1\nc = 0\n").unwrap_err();
        assert_eq!((e.key.as_str(), e.line), ("parameters.m", 2));

        let e = grid("[parameters]\nm = 1\nk = 1\nc = 0\nwf = { start = 0, stop = 1, num = 0 }\n")
            .unwrap_err();
        assert_eq!(e.key, "parameters.wf.num");

        let e = grid("[parameters]\nm = 1\nk = 1\nc = 0\nwf = { start = 0, stop = 1, step = 0 }\n")
            .unwrap_err();
        assert_eq!(e.key, "parameters.wf.step");
    }

    #[test]
    fn row_count_checked_before_allocation() {
        // Each case would need terabytes if the axes were materialized first.
        let axis = |n: u64| format!("{{ start = 1, stop = 2, num = {n} }}");
        let t = format!(
            "[parameters]\nm = {}\nk = {}\nc = 0\n",
            axis(10_000_000),
            axis(10_000_000)
        );
        let e = grid(&t).unwrap_err();
        assert!(
            e.message.contains("combinations") && e.hint.contains("--max-rows"),
            "{}",
            e.message
        );
        let big = axis(10_000_000);
        let t = format!("[parameters]\nm = {big}\nk = {big}\nc = {big}\n");
        let e = grid(&t).unwrap_err();
        assert!(e.message.contains("overflows"), "{}", e.message);
        let t = format!(
            "[parameters]\nm = 1\nk = 1\nc = {}\n",
            axis(1_000_000_000_000)
        );
        let e = grid(&t).unwrap_err();
        assert_eq!(e.key, "parameters.c");
        assert!(e.message.contains("1000000000000 values"), "{}", e.message);
        let t = "[parameters]\nm = 1\nk = 1\nc = { start = 0, stop = 1, step = 1e-300 }\n";
        assert!(grid(t).unwrap_err().message.contains("values"));
    }

    #[test]
    fn derived_quantities_must_be_representable() {
        let e = grid("[parameters]\nm = 1e-200\nk = 1e200\nc = 1.0\n").unwrap_err();
        assert_eq!((e.key.as_str(), e.line), ("parameters.k", 3));
        assert!(e.message.contains("k/m"), "{}", e.message);
        let e = grid("model = \"electrical\"\n[parameters]\nL = 1.0\nC = 1e-310\nR = 1.0\n")
            .unwrap_err();
        assert_eq!(e.key, "parameters.C");
        assert!(grid("[parameters]\nm = 1e-3\nk = [1e-2, 1e9]\nc = 1.0\n").is_ok());
    }

    #[test]
    fn parser_errors_name_the_key() {
        let e = grid("[parameters]\nm = \"heavy\"\nk = 1\nc = 0\n").unwrap_err();
        assert_eq!((e.key.as_str(), e.line, e.column), ("parameters.m", 2, 5));
        assert!(e.message.contains("heavy"), "{}", e.message);
        let e = grid("[parameters]\nm = 1\nk = 1\nc = 0\n[output]\nrow_group_rows = 1.5\n")
            .unwrap_err();
        assert_eq!(e.key, "output.row_group_rows");
        assert!(e.message.contains("1.5"), "{}", e.message);
        assert_eq!(key_at("a = 1\n[x]\n", 9), "");
    }

    #[test]
    fn line_col_counts_characters() {
        assert_eq!(line_col("ab\ncdé f", 8), (2, 5));
        assert_eq!(line_col("x", 0), (1, 1));
    }
}
