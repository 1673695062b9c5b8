//! Stage 1: the grid file's TOML read into raw structs that keep the span of
//! every value.
//!
//! The TOML parser gives a tree of spanned values; this module walks it and
//! checks each key's type, in the grid's own words ("`num` must be a whole
//! number of values, got 5.5"), not a deserializer's. It goes on past a
//! wrong key, so that every unknown key and every value of the wrong type is
//! reported together; only a TOML syntax error stops the reading, as nothing
//! else can be known then.

use std::ops::Range;

use toml::Spanned;
use toml::de::{DeInteger, DeTable, DeValue};

use super::GridError;
use super::count::CountError;
use super::diagnostics::{Errors, Source, closest, did_you_mean, key_at, line_col};

/// A key that validation must see in one of three states. `Invalid` is a key
/// that is present but whose error is already reported: validation neither
/// reports it again nor takes it for absent (which would add a false
/// "missing" error).
pub(super) enum Field<T> {
    Absent,
    Invalid,
    Given(Spanned<T>),
}

impl<T> Field<T> {
    fn from_read(read: Option<Spanned<T>>) -> Field<T> {
        read.map_or(Field::Invalid, Field::Given)
    }
}

pub(super) struct RawGrid {
    pub(super) model: Field<String>,
    /// A chain's top-level keys.
    pub(super) dofs: Option<Spanned<i64>>,
    pub(super) excitation: Option<Spanned<String>>,
    pub(super) forced_mass: Option<Spanned<i64>>,
    pub(super) damping: Option<Spanned<String>>,
    pub(super) output: Option<RawOutput>,
    pub(super) parameters: Field<Vec<RawParameter>>,
    pub(super) metrics: Option<RawMetrics>,
    pub(super) trajectory: Option<Spanned<RawTrajectory>>,
    pub(super) design: Option<Spanned<RawDesign>>,
    pub(super) random: Option<Spanned<RawRandom>>,
}

/// The `[random]` table; a key of the wrong type is reported and left out.
#[derive(Default)]
pub(super) struct RawRandom {
    pub(super) input: Option<Spanned<String>>,
    pub(super) filter: Option<Spanned<String>>,
    pub(super) road_class: Option<Spanned<String>>,
    pub(super) duration: Option<Spanned<f64>>,
}

/// The `[design]` table; a key of the wrong type is reported and left out.
#[derive(Default)]
pub(super) struct RawDesign {
    pub(super) kind: Option<Spanned<String>>,
    pub(super) samples: Option<Spanned<i64>>,
    pub(super) seed: Option<Spanned<i64>>,
    pub(super) scramble: Option<Spanned<bool>>,
    pub(super) second_order: Option<Spanned<bool>>,
    pub(super) levels: Option<Spanned<i64>>,
}

/// One key of `[parameters]`: which parameter is the validator's to say.
pub(super) struct RawParameter {
    pub(super) key: Spanned<String>,
    /// The values, or what is wrong with them: reported by the validator
    /// only if the key is one of the model's (an unknown key's error says
    /// enough).
    pub(super) axis: Result<Spanned<RawAxis>, Vec<GridError>>,
}

pub(super) struct RawTrajectory {
    pub(super) t: Field<RawAxis>,
    pub(super) output: Option<Spanned<String>>,
}

/// The `[metrics]` keys; a key of the wrong type is reported and left out.
#[derive(Default)]
pub(super) struct RawMetrics {
    pub(super) groups: Option<Spanned<Vec<Spanned<String>>>>,
    pub(super) critical_tolerance: Option<Spanned<f64>>,
    pub(super) horizon: Option<Spanned<f64>>,
    pub(super) settling_threshold: Option<Spanned<f64>>,
    pub(super) rise_limits: Option<Spanned<Vec<Spanned<f64>>>>,
}

/// `output = "path"`, or an `[output]` table with `path`, `compression`,
/// `row_group_rows`; both become these fields.
#[derive(Default)]
pub(super) struct RawOutput {
    pub(super) path: Option<Spanned<String>>,
    pub(super) compression: Option<Spanned<String>>,
    pub(super) row_group_rows: Option<Spanned<i64>>,
    pub(super) float_encoding: Option<Spanned<String>>,
}

/// One parameter's values as written: a number, a list, or a range table.
pub(super) enum RawAxis {
    Number(f64),
    List(Vec<Spanned<f64>>),
    Range(RawRange),
    /// A distribution `{ dist = "...", ... }`, sampled by the `[design]`.
    Dist(RawDist),
}

/// A distribution as written: its name and its numeric keys.
#[derive(Clone)]
pub(super) struct RawDist {
    pub(super) name: Spanned<String>,
    pub(super) values: Vec<(&'static str, Spanned<f64>)>,
}

impl RawDist {
    /// The value of key `name`, if given.
    pub(super) fn get(&self, name: &str) -> Option<&Spanned<f64>> {
        self.values.iter().find(|(k, _)| *k == name).map(|(_, v)| v)
    }
}

pub(super) struct RawRange {
    pub(super) start: Spanned<f64>,
    pub(super) stop: Spanned<f64>,
    pub(super) num: Option<Spanned<i64>>,
    pub(super) step: Option<Spanned<f64>>,
    pub(super) scale: Option<Spanned<String>>,
}

const TOP_KEYS: &[&str] = &[
    "model",
    "dofs",
    "excitation",
    "forced_mass",
    "damping",
    "output",
    "parameters",
    "metrics",
    "trajectory",
    "design",
    "random",
];
const RANDOM_KEYS: &[&str] = &["input", "filter", "road_class", "duration"];
const METRICS_KEYS: &[&str] = &[
    "groups",
    "critical_tolerance",
    "horizon",
    "settling_threshold",
    "rise_limits",
];
const OUTPUT_KEYS: &[&str] = &["path", "compression", "row_group_rows", "float_encoding"];
const TRAJECTORY_KEYS: &[&str] = &["t", "output"];
const RANGE_KEYS: &[&str] = &["start", "stop", "num", "step", "scale"];
/// The keys of a distribution table: `dist` and every distribution's numbers.
const DIST_KEYS: &[&str] = &["dist", "min", "max", "mean", "sd", "mu", "sigma", "mode"];
const DESIGN_KEYS: &[&str] = &[
    "kind",
    "samples",
    "seed",
    "scramble",
    "second_order",
    "levels",
];

/// Reads the grid text. Problems of the file's keys go to `errors`; a TOML
/// syntax error is returned alone.
pub(super) fn read(src: &Source, errors: &mut Errors) -> Result<RawGrid, GridError> {
    let root = DeTable::parse(src.text).map_err(|e| syntax_error(src, &e))?;
    let mut r = Reader { src, errors };
    let top = r.entries(
        "",
        root.get_ref(),
        TOP_KEYS,
        "at the top level",
        "the top-level keys are `model` and `output` (and `dofs`, `excitation`, `forced_mass`, `damping` for a chain), and the tables are [parameters], [metrics], [trajectory], [design], [random] and [output]",
    );
    let model = top.field("model", |v| {
        r.string(
            "model",
            v,
            "a model name in quotes, such as model = \"electrical\"",
        )
    });
    let dofs = top
        .get("dofs")
        .and_then(|v| r.whole("dofs", v, "masses", "dofs = 2"));
    let excitation = top.get("excitation").and_then(|v| {
        r.string(
            "excitation",
            v,
            "an excitation in quotes, such as excitation = \"force\"",
        )
    });
    let forced_mass = top
        .get("forced_mass")
        .and_then(|v| r.whole("forced_mass", v, "the mass", "forced_mass = 1"));
    let damping = top.get("damping").and_then(|v| {
        r.string(
            "damping",
            v,
            "a way of damping in quotes, such as damping = \"modal\"",
        )
    });
    let output = top.get("output").and_then(|v| r.output(v));
    let parameters = top.field("parameters", |v| r.parameters(v));
    let metrics = top.get("metrics").and_then(|v| r.metrics(v));
    let trajectory = top.get("trajectory").and_then(|v| r.trajectory(v));
    let design = top.get("design").and_then(|v| r.design(v));
    let random = top.get("random").and_then(|v| r.random(v));
    Ok(RawGrid {
        model,
        dofs,
        excitation,
        forced_mass,
        damping,
        output,
        parameters,
        metrics,
        trajectory,
        design,
        random,
    })
}

/// The TOML parser's error, at its position; the one TOML error a grid file
/// invites by design (`output` both as a key and as a table) in our words.
fn syntax_error(src: &Source, e: &toml::de::Error) -> GridError {
    let span = e.span().unwrap_or(0..0);
    if let Some(clash) = output_clash(src, span.start) {
        return clash;
    }
    if let Some(slip) = super::slips::in_syntax_error(src, span.start) {
        return slip;
    }
    src.error(
        &key_at(src.text, span.start),
        span,
        e.message().trim_end().to_owned(),
        "see the grid format in the README",
    )
}

/// A top-level `output = "…"` and an `[output]` table define the key twice,
/// which TOML refuses. When the parser's error is on either line, say that
/// the two clash and how to write the path inside the table instead.
fn output_clash(src: &Source, at: usize) -> Option<GridError> {
    // Comments cut naively: only the key and the header are looked at.
    let strip = |l: &str| l.split('#').next().unwrap_or("").trim().to_owned();
    let mut offset = 0;
    let mut top_level = true;
    let mut key_line = None;
    let mut header = None;
    for line in src.text.split_inclusive('\n') {
        let l = strip(line);
        if l.starts_with('[') {
            top_level = false;
            let name = l.trim_start_matches('[').trim_end_matches(']').trim();
            if !l.starts_with("[[") && l.ends_with(']') && name.trim_matches('"') == "output" {
                header.get_or_insert(offset..offset + line.trim_end().len());
            }
        } else if top_level
            && let Some((k, _)) = l.split_once('=')
            && k.trim().trim_matches('"') == "output"
        {
            // The quoted path as written, if it is one.
            let rest = line.split_once('=').map_or("", |(_, v)| v.trim());
            let value = rest
                .strip_prefix('"')
                .and_then(|r| r.find('"'))
                .map_or("\"…\"", |end| &rest[..end + 2]);
            key_line.get_or_insert((offset..offset + line.trim_end().len(), value.to_owned()));
        }
        offset += line.len();
    }
    let ((key_span, value), header) = (key_line?, header?);
    let line = |s: &Range<usize>| line_col(src.text, s.start).0;
    let at_line = line_col(src.text, at).0;
    if at_line != line(&key_span) && at_line != line(&header) {
        return None;
    }
    Some(src.error(
        "output",
        header,
        format!(
            "the top-level `output = {value}` (line {}) and the [output] table clash: the file may name `output` only once",
            line(&key_span)
        ),
        &format!("remove the top-level key and put the path inside the table: [output] path = {value}"),
    ))
}

/// Walks the TOML tree, reporting each problem into `errors`.
struct Reader<'s, 'e> {
    src: &'s Source<'s>,
    errors: &'e mut Errors,
}

/// The known keys of one table, and the names that its unknown keys were
/// taken for.
struct Entries<'t, 'i> {
    found: Vec<(&'static str, &'t Spanned<DeValue<'i>>)>,
    guessed: Vec<&'static str>,
}

impl<'t, 'i> Entries<'t, 'i> {
    fn get(&self, name: &str) -> Option<&'t Spanned<DeValue<'i>>> {
        self.found.iter().find(|(k, _)| *k == name).map(|(_, v)| *v)
    }

    /// The key `name` read by `read`. A key that an unknown key was probably
    /// meant to be (`[parameter]` for `[parameters]`) counts as given but
    /// wrong: the unknown key's "did you mean" says all there is to say.
    fn field<T>(
        &self,
        name: &str,
        read: impl FnOnce(&'t Spanned<DeValue<'i>>) -> Option<Spanned<T>>,
    ) -> Field<T> {
        match self.get(name) {
            Some(v) => Field::from_read(read(v)),
            None if self.guessed.contains(&name) => Field::Invalid,
            None => Field::Absent,
        }
    }
}

/// `prefix.name`, or `name` at the top level.
fn dotted(prefix: &str, name: &str) -> String {
    if prefix.is_empty() {
        name.to_owned()
    } else {
        format!("{prefix}.{name}")
    }
}

/// The last part of a dotted key, as messages name it.
fn short(key: &str) -> &str {
    key.rsplit('.').next().unwrap_or(key)
}

impl<'s> Reader<'s, '_> {
    fn error(&mut self, key: &str, span: Range<usize>, message: String, hint: &str) {
        self.errors.push(self.src.error(key, span, message, hint));
    }

    /// What a value of the wrong type is, for "got …".
    fn found(&self, v: &Spanned<DeValue>) -> String {
        let text = self.src.snippet(v.span());
        match v.get_ref() {
            DeValue::String(_) => format!("the string {text}"),
            DeValue::Integer(_) | DeValue::Float(_) => text,
            DeValue::Boolean(b) => b.to_string(),
            DeValue::Datetime(d) => format!("the date-time {d}"),
            DeValue::Array(_) => format!("the list {text}"),
            DeValue::Table(_) if text.starts_with('{') => format!("the table {text}"),
            DeValue::Table(_) => "a table".to_owned(),
        }
    }

    /// A hint for a value of the wrong type: quotes around a number are the
    /// usual slip.
    fn type_hint(&self, key: &str, v: &Spanned<DeValue>, example: &str) -> String {
        match v.get_ref() {
            DeValue::String(s) if s.trim().parse::<f64>().is_ok() => {
                format!("remove the quotes: {} = {}", short(key), s.trim())
            }
            _ => format!("write {example}"),
        }
    }

    /// Whether `v` is a string holding a number with its unit or a numpy
    /// repr (`"120 kg"`), reported then in those words.
    fn slipped(&mut self, key: &str, v: &Spanned<DeValue>) -> bool {
        let DeValue::String(s) = v.get_ref() else {
            return false;
        };
        let Some(slip) = super::slips::slip(s) else {
            return false;
        };
        let written = self.src.snippet(v.span());
        let e = super::slips::error(self.src, key, v.span(), &written, &slip);
        self.errors.push(e);
        true
    }

    /// The known keys of `table`; each unknown key is reported, with the
    /// known key it is closest to.
    fn entries<'t, 'i>(
        &mut self,
        prefix: &str,
        table: &'t DeTable<'i>,
        known: &[&'static str],
        place: &str,
        keys: &str,
    ) -> Entries<'t, 'i> {
        let mut entries = Entries {
            found: Vec::new(),
            guessed: Vec::new(),
        };
        for (k, v) in table.iter() {
            let name: &str = k.get_ref();
            if let Some(&known) = known.iter().find(|&&n| n == name) {
                entries.found.push((known, v));
                continue;
            }
            let guess = closest(name, known.iter().copied());
            entries.guessed.extend(guess);
            self.error(
                &dotted(prefix, name),
                k.span(),
                format!("unknown key `{name}` {place}"),
                &format!("{}{keys}", did_you_mean(guess)),
            );
        }
        entries
    }

    /// A table, or `None` with the error reported.
    fn table<'t, 'i>(
        &mut self,
        key: &str,
        v: &'t Spanned<DeValue<'i>>,
        example: &str,
    ) -> Option<&'t DeTable<'i>> {
        match v.get_ref() {
            DeValue::Table(t) => Some(t),
            _ => {
                let found = self.found(v);
                self.error(
                    key,
                    v.span(),
                    format!("`{key}` must be a table, got {found}"),
                    &format!("write {example}"),
                );
                None
            }
        }
    }

    fn string(&mut self, key: &str, v: &Spanned<DeValue>, what: &str) -> Option<Spanned<String>> {
        match v.get_ref() {
            DeValue::String(s) => Some(Spanned::new(v.span(), s.to_string())),
            _ => {
                let found = self.found(v);
                self.error(
                    key,
                    v.span(),
                    format!("`{}` must be a string, got {found}", short(key)),
                    &format!("write {what}"),
                );
                None
            }
        }
    }

    /// A number: an integer or a float, as f64.
    fn number(&mut self, key: &str, v: &Spanned<DeValue>, example: &str) -> Option<Spanned<f64>> {
        let x = match v.get_ref() {
            DeValue::Integer(i) => Some(integer(i).map_or_else(|| decimal(i), |n| n as f64)),
            DeValue::Float(f) => match f.as_str().parse::<f64>() {
                // TOML writes infinities as `inf`; any other text that
                // parses to one has overflowed.
                Ok(x) if x.is_infinite() && !f.as_str().contains("inf") => {
                    self.error(
                        key,
                        v.span(),
                        format!(
                            "`{}` is {}, beyond the largest 64-bit float (about 1.8e308)",
                            short(key),
                            f.as_str()
                        ),
                        "write a finite decimal number",
                    );
                    return None;
                }
                Ok(x) => Some(x),
                Err(_) => None,
            },
            _ => None,
        };
        if x.is_none() && !self.slipped(key, v) {
            let found = self.found(v);
            let hint = self.type_hint(key, v, example);
            self.error(
                key,
                v.span(),
                format!("`{}` must be a number, got {found}", short(key)),
                &hint,
            );
        }
        x.map(|x| Spanned::new(v.span(), x))
    }

    /// A whole number of `what` (`values`, `rows`). A float with no
    /// fraction (`1e6`) counts, as it names a whole number.
    fn whole(
        &mut self,
        key: &str,
        v: &Spanned<DeValue>,
        what: &str,
        example: &str,
    ) -> Option<Spanned<i64>> {
        let name = short(key);
        let n = match v.get_ref() {
            // Beyond i64 saturates: the range checks that follow refuse it.
            DeValue::Integer(i) => Some(integer(i).map_or_else(
                || {
                    if i.as_str().starts_with('-') {
                        i64::MIN
                    } else {
                        i64::MAX
                    }
                },
                |n| n.clamp(i64::MIN.into(), i64::MAX.into()) as i64,
            )),
            // Read exactly, as `--max-rows` reads its count; the sign is
            // for the range checks that follow to refuse.
            DeValue::Float(f) => {
                let text = f.as_str();
                let (sign, unsigned) = match text.strip_prefix('-') {
                    Some(rest) => (-1, rest),
                    None => (1, text),
                };
                match super::parse_count(unsigned) {
                    Ok(n) => Some(sign * n.min(i64::MAX as u64) as i64),
                    Err(CountError::TooLarge) => Some(sign * i64::MAX),
                    Err(_) => None,
                }
            }
            _ => None,
        };
        if n.is_none() {
            let found = self.found(v);
            let hint = self.type_hint(key, v, example);
            self.error(
                key,
                v.span(),
                format!("`{name}` must be a whole number of {what}, got {found}"),
                &hint,
            );
        }
        n.map(|n| Spanned::new(v.span(), n))
    }

    /// A list whose every element `read` accepts; each element that it does
    /// not is reported (and the list dropped).
    fn list<T>(
        &mut self,
        key: &str,
        v: &Spanned<DeValue>,
        example: &str,
        mut read: impl FnMut(&mut Self, &Spanned<DeValue>, usize) -> Option<Spanned<T>>,
    ) -> Option<Spanned<Vec<Spanned<T>>>> {
        let DeValue::Array(items) = v.get_ref() else {
            let found = self.found(v);
            self.error(
                key,
                v.span(),
                format!("`{}` must be a list, got {found}", short(key)),
                &format!("write {example}"),
            );
            return None;
        };
        let read: Vec<_> = items
            .iter()
            .enumerate()
            .map(|(i, item)| read(self, item, i + 1))
            .collect();
        let read: Option<Vec<_>> = read.into_iter().collect();
        read.map(|list| Spanned::new(v.span(), list))
    }

    /// Element `i` (from 1) of a list of numbers.
    fn element(
        &mut self,
        key: &str,
        v: &Spanned<DeValue>,
        i: usize,
        holds: &str,
        example: &str,
    ) -> Option<Spanned<f64>> {
        match v.get_ref() {
            DeValue::Integer(_) | DeValue::Float(_) => self.number(key, v, example),
            _ if self.slipped(key, v) => None,
            _ => {
                let found = self.found(v);
                let hint = match v.get_ref() {
                    DeValue::Array(_) => format!("lists do not nest: write {example}"),
                    _ => self.type_hint(key, v, example),
                };
                self.error(
                    key,
                    v.span(),
                    format!("{holds} must hold numbers, but element {i} is {found}"),
                    &hint,
                );
                None
            }
        }
    }

    /// A parameter's (or the trajectory's `t`) values: a number, a list of
    /// numbers or a range table.
    fn axis(&mut self, key: &str, v: &Spanned<DeValue>) -> Option<Spanned<RawAxis>> {
        let name = short(key);
        let list_example = format!("{name} = [0.5, 1.0]");
        let axis = match v.get_ref() {
            DeValue::Integer(_) | DeValue::Float(_) => self
                .number(key, v, &format!("{name} = 0.5"))
                .map(|x| RawAxis::Number(x.into_inner())),
            DeValue::Array(_) => {
                let holds = format!("the list of `{name}`");
                self.list(key, v, &list_example, |r, item, i| {
                    r.element(key, item, i, &holds, &list_example)
                })
                .map(|l| RawAxis::List(l.into_inner()))
            }
            DeValue::Table(t) if t.get("dist").is_some() => self.dist(key, t).map(RawAxis::Dist),
            DeValue::Table(t) => self.range(key, v.span(), t).map(RawAxis::Range),
            _ if self.slipped(key, v) => None,
            _ => {
                let found = self.found(v);
                let hint = self.type_hint(
                    key,
                    v,
                    &format!(
                        "{name} = 0.5, {list_example} or {name} = {{ start = 0.0, stop = 1.0, num = 11 }}"
                    ),
                );
                self.error(
                    key,
                    v.span(),
                    format!(
                        "`{name}` must be a number, a list of numbers or a range table {{ start, stop, num | step }}, got {found}"
                    ),
                    &hint,
                );
                None
            }
        };
        axis.map(|a| Spanned::new(v.span(), a))
    }

    fn range(&mut self, key: &str, span: Range<usize>, t: &DeTable) -> Option<RawRange> {
        let e = self.entries(
            key,
            t,
            RANGE_KEYS,
            &format!("in the range of `{}`", short(key)),
            "a range has `start`, `stop`, and `num` or `step`, and optionally `scale`",
        );
        let unknown = e.found.len() < t.len();
        let bound = |r: &mut Self, name: &str| match e.get(name) {
            Some(v) => r
                .number(&dotted(key, name), v, &format!("{name} = 1.0"))
                .map(Some),
            None => {
                r.error(
                    key,
                    span.clone(),
                    format!("the range of `{}` has no `{name}`", short(key)),
                    "write { start = .., stop = .., num = N } or { start = .., stop = .., step = h }",
                );
                Some(None)
            }
        };
        let start = bound(self, "start");
        let stop = bound(self, "stop");
        let num = e
            .get("num")
            .map(|v| self.whole(&dotted(key, "num"), v, "values", "num = 11"));
        let step = e
            .get("step")
            .map(|v| self.number(&dotted(key, "step"), v, "step = 0.1"));
        let scale = e.get("scale").map(|v| {
            self.string(
                &dotted(key, "scale"),
                v,
                "scale = \"log\" for geometric spacing, or omit it",
            )
        });
        if unknown {
            return None;
        }
        Some(RawRange {
            start: start??,
            stop: stop??,
            num: num.map_or(Some(None), |n| n.map(Some))?,
            step: step.map_or(Some(None), |n| n.map(Some))?,
            scale: scale.map_or(Some(None), |n| n.map(Some))?,
        })
    }

    /// A distribution table `{ dist = "uniform", min = .., max = .. }`: its
    /// keys' types; which keys the distribution needs is validation's to say.
    fn dist(&mut self, key: &str, t: &DeTable) -> Option<RawDist> {
        let e = self.entries(
            key,
            t,
            DIST_KEYS,
            &format!("in the distribution of `{}`", short(key)),
            "a distribution has `dist` and its numbers: min, max (uniform, loguniform); mean, sd (normal); mu, sigma (lognormal); mean, sd, min, max (truncnormal); min, mode, max (triangular)",
        );
        let unknown = e.found.len() < t.len();
        let name = e.get("dist").and_then(|v| {
            self.string(
                &dotted(key, "dist"),
                v,
                "dist = \"uniform\" (or loguniform, normal, lognormal, truncnormal, triangular)",
            )
        });
        let mut values = Vec::new();
        let mut ok = true;
        for &(k, v) in &e.found {
            if k == "dist" {
                continue;
            }
            match self.number(&dotted(key, k), v, &format!("{k} = 1.0")) {
                Some(x) => values.push((k, x)),
                None => ok = false,
            }
        }
        if unknown || !ok {
            return None;
        }
        Some(RawDist {
            name: name?,
            values,
        })
    }

    /// A boolean.
    fn boolean(&mut self, key: &str, v: &Spanned<DeValue>) -> Option<Spanned<bool>> {
        match v.get_ref() {
            DeValue::Boolean(b) => Some(Spanned::new(v.span(), *b)),
            _ => {
                let found = self.found(v);
                self.error(
                    key,
                    v.span(),
                    format!("`{}` must be true or false, got {found}", short(key)),
                    &format!("write {} = true or {} = false", short(key), short(key)),
                );
                None
            }
        }
    }

    fn design(&mut self, v: &Spanned<DeValue>) -> Option<Spanned<RawDesign>> {
        let t = self.table(
            "design",
            v,
            "[design] on a line of its own, then kind = \"lhs\" and samples = 1000",
        )?;
        let e = self.entries(
            "design",
            t,
            DESIGN_KEYS,
            "in [design]",
            "the keys of [design] are kind, samples, seed, scramble (sobol, saltelli), second_order (saltelli) and levels (morris)",
        );
        let kind = e.get("kind").and_then(|v| {
            self.string(
                "design.kind",
                v,
                "kind = \"random\", \"lhs\", \"sobol\", \"saltelli\", \"morris\" or \"grid\"",
            )
        });
        let samples = e
            .get("samples")
            .and_then(|v| self.whole("design.samples", v, "samples", "samples = 1024"));
        let seed = e
            .get("seed")
            .and_then(|v| self.whole("design.seed", v, "a seed", "seed = 1"));
        let scramble = e
            .get("scramble")
            .and_then(|v| self.boolean("design.scramble", v));
        let second_order = e
            .get("second_order")
            .and_then(|v| self.boolean("design.second_order", v));
        let levels = e
            .get("levels")
            .and_then(|v| self.whole("design.levels", v, "levels", "levels = 4"));
        Some(Spanned::new(
            v.span(),
            RawDesign {
                kind,
                samples,
                seed,
                scramble,
                second_order,
                levels,
            },
        ))
    }

    fn parameters(&mut self, v: &Spanned<DeValue>) -> Option<Spanned<Vec<RawParameter>>> {
        let t = self.table(
            "parameters",
            v,
            "[parameters] on a line of its own, then one key per parameter",
        )?;
        let params = t
            .iter()
            .map(|(k, v)| {
                let key = format!("parameters.{}", k.get_ref());
                let mut errors = Errors::default();
                let mut r = Reader {
                    src: self.src,
                    errors: &mut errors,
                };
                let axis = r.axis(&key, v);
                RawParameter {
                    key: Spanned::new(k.span(), k.get_ref().to_string()),
                    axis: axis.filter(|_| errors.is_empty()).ok_or(errors.into_vec()),
                }
            })
            .collect();
        Some(Spanned::new(v.span(), params))
    }

    fn metrics(&mut self, v: &Spanned<DeValue>) -> Option<RawMetrics> {
        let t = self.table(
            "metrics",
            v,
            "[metrics] on a line of its own, then its keys",
        )?;
        let e = self.entries(
            "metrics",
            t,
            METRICS_KEYS,
            "in [metrics]",
            "the keys of [metrics] are groups, critical_tolerance, horizon, settling_threshold and rise_limits",
        );
        let number = |r: &mut Self, name: &str, example: &str| {
            e.get(name)
                .and_then(|v| r.number(&format!("metrics.{name}"), v, example))
        };
        let critical_tolerance = number(self, "critical_tolerance", "critical_tolerance = 1e-9");
        let horizon = number(self, "horizon", "horizon = 30.0");
        let settling_threshold = number(self, "settling_threshold", "settling_threshold = 0.02");
        let groups_example = "groups = [\"system\", \"response\"]";
        let groups = e.get("groups").and_then(|v| {
            self.list("metrics.groups", v, groups_example, |r, item, i| match item.get_ref() {
                DeValue::String(s) => Some(Spanned::new(item.span(), s.to_string())),
                _ => {
                    let found = r.found(item);
                    r.error(
                        "metrics.groups",
                        item.span(),
                        format!("`groups` must hold group names in quotes, but element {i} is {found}"),
                        &format!("write {groups_example}"),
                    );
                    None
                }
            })
        });
        let rise_example = "rise_limits = [0.1, 0.9]";
        let rise_limits = e.get("rise_limits").and_then(|v| {
            self.list("metrics.rise_limits", v, rise_example, |r, item, i| {
                r.element(
                    "metrics.rise_limits",
                    item,
                    i,
                    "`rise_limits`",
                    rise_example,
                )
            })
        });
        Some(RawMetrics {
            groups,
            critical_tolerance,
            horizon,
            settling_threshold,
            rise_limits,
        })
    }

    fn output(&mut self, v: &Spanned<DeValue>) -> Option<RawOutput> {
        let t = match v.get_ref() {
            DeValue::String(s) => {
                return Some(RawOutput {
                    path: Some(Spanned::new(v.span(), s.to_string())),
                    ..RawOutput::default()
                });
            }
            DeValue::Table(t) => t,
            _ => {
                let found = self.found(v);
                self.error(
                    "output",
                    v.span(),
                    format!(
                        "`output` must be a file path in quotes or an [output] table, got {found}"
                    ),
                    "write output = \"sweep.parquet\"",
                );
                return None;
            }
        };
        let e = self.entries(
            "output",
            t,
            OUTPUT_KEYS,
            "in [output]",
            "the keys of [output] are path, compression, row_group_rows and float_encoding",
        );
        let path = e.get("path").and_then(|v| {
            self.string(
                "output.path",
                v,
                "a file path in quotes, such as path = \"sweep.parquet\"",
            )
        });
        let compression = e.get("compression").and_then(|v| {
            self.string(
                "output.compression",
                v,
                "compression = \"zstd\", \"snappy\", \"lz4\" or \"none\"",
            )
        });
        let row_group_rows = e.get("row_group_rows").and_then(|v| {
            self.whole(
                "output.row_group_rows",
                v,
                "rows",
                "row_group_rows = 1048576",
            )
        });
        let float_encoding = e.get("float_encoding").and_then(|v| {
            self.string(
                "output.float_encoding",
                v,
                "float_encoding = \"byte_stream_split\" or \"plain\"",
            )
        });
        Some(RawOutput {
            path,
            compression,
            row_group_rows,
            float_encoding,
        })
    }

    fn random(&mut self, v: &Spanned<DeValue>) -> Option<Spanned<RawRandom>> {
        let t = self.table(
            "random",
            v,
            "[random] on a line of its own, then input = \"force\"",
        )?;
        let e = self.entries(
            "random",
            t,
            RANDOM_KEYS,
            "in [random]",
            "the keys of [random] are input, filter, road_class and duration",
        );
        let string = |r: &mut Self, key: &str, what: &str| {
            e.get(key)
                .and_then(|v| r.string(&format!("random.{key}"), v, what))
        };
        let input = string(
            self,
            "input",
            "an input in quotes: input = \"force\", \"base_acceleration\" or \"road\"",
        );
        let filter = string(
            self,
            "filter",
            "a filter in quotes: filter = \"kanai_tajimi\"",
        );
        let road_class = string(
            self,
            "road_class",
            "an ISO 8608 class in quotes: road_class = \"C\"",
        );
        let duration = e
            .get("duration")
            .and_then(|v| self.number("random.duration", v, "duration = 30.0"));
        let raw = RawRandom {
            input,
            filter,
            road_class,
            duration,
        };
        Some(Spanned::new(v.span(), raw))
    }

    fn trajectory(&mut self, v: &Spanned<DeValue>) -> Option<Spanned<RawTrajectory>> {
        let t = self.table(
            "trajectory",
            v,
            "[trajectory] on a line of its own, then t = { start = 0.0, stop = 10.0, num = 1001 }",
        )?;
        let e = self.entries(
            "trajectory",
            t,
            TRAJECTORY_KEYS,
            "in [trajectory]",
            "the keys of [trajectory] are t and output",
        );
        let times = e.field("t", |v| self.axis("trajectory.t", v));
        let output = e.get("output").and_then(|v| {
            self.string(
                "trajectory.output",
                v,
                "a file path in quotes, such as output = \"sweep-trajectory.parquet\"",
            )
        });
        Some(Spanned::new(v.span(), RawTrajectory { t: times, output }))
    }
}

/// An integer's value, if it fits 128 bits (as the TOML parser reads it).
fn integer(i: &DeInteger) -> Option<i128> {
    i128::from_str_radix(i.as_str(), i.radix()).ok()
}

/// An integer too large for 128 bits, as the nearest f64 (a decimal one;
/// binary, octal and hex ones of that size are infinite).
fn decimal(i: &DeInteger) -> f64 {
    match i.radix() {
        10 => i.as_str().parse().unwrap_or(f64::INFINITY),
        _ => f64::INFINITY,
    }
}
