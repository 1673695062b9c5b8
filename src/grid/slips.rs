//! Values written the way other tools write them: a number followed by its
//! unit (`m = 120 kg`, or quoted, `m = "120 kg"`) and a pasted numpy repr
//! (`np.float64(1.0)`). Each gets a message that says what to write
//! instead, naming the unit the parameter is fixed in.

use std::ops::Range;

use super::GridError;
use super::diagnostics::{Source, key_at};
use crate::columns::ModelDef;
use crate::models::{Model, chain};

/// What a value was written as, and the number it meant.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(super) enum Slip {
    /// A number and a unit (`120 kg`).
    Unit {
        /// The number as written (`120`).
        number: String,
        /// The unit as written (`kg`).
        unit: String,
    },
    /// A numpy scalar's repr (`np.float64(1.0)`).
    Numpy {
        /// The number inside (`1.0`).
        number: String,
    },
}

/// The slip `written` is, if it is one.
pub(super) fn slip(written: &str) -> Option<Slip> {
    let w = written.trim();
    let is_number = |s: &str| {
        s.starts_with(|c: char| c.is_ascii_digit() || matches!(c, '+' | '-' | '.'))
            && s.replace('_', "").parse::<f64>().is_ok()
    };
    // `np.float64(1.0)`, `numpy.int64(3)`, `float32(2.5)`.
    if let Some((name, rest)) = w.split_once('(')
        && let Some(inner) = rest.strip_suffix(')')
        && !name.is_empty()
        && name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || matches!(c, '.' | '_'))
        && (name.contains("float") || name.contains("int"))
        && is_number(inner.trim())
    {
        return Some(Slip::Numpy {
            number: inner.trim().to_owned(),
        });
    }
    // The longest number the text starts with, then a unit.
    let numeric = w
        .find(|c: char| !(c.is_ascii_digit() || matches!(c, '+' | '-' | '.' | '_' | 'e' | 'E')))
        .unwrap_or(w.len());
    let cut = (1..=numeric)
        .rev()
        .find(|&cut| w.is_char_boundary(cut) && is_number(&w[..cut]))?;
    let unit = w[cut..].trim();
    let unit_like = unit.starts_with(|c: char| c.is_alphabetic() || matches!(c, '°' | '%'))
        && unit.chars().count() <= 16
        && !unit.contains(['=', '"', '\'', ',', '[', ']', '{', '}', '#', '(', ')']);
    unit_like.then(|| Slip::Unit {
        number: w[..cut].to_owned(),
        unit: unit.to_owned(),
    })
}

/// The error for `written` (a slip) as the value of `key`, at `span`.
pub(super) fn error(
    src: &Source,
    key: &str,
    span: Range<usize>,
    written: &str,
    slip: &Slip,
) -> GridError {
    let name = name_of(key);
    let fixed = fixed_unit(model_in(src.text), key);
    match slip {
        Slip::Numpy { number } => src.error(
            key,
            span,
            format!("`{written}` is a numpy value's repr, not a number"),
            &format!("write the number alone: {number} instead of {written}"),
        ),
        Slip::Unit { number, unit } => {
            let (fixed_text, hint) = match fixed {
                Some("") => (
                    format!("`{name}` has no unit"),
                    format!("write the number alone: {number} instead of {written}"),
                ),
                Some(fixed) if fixed == unit => (
                    format!("`{name}` is in {fixed}"),
                    format!("write the number alone: {number} instead of {written}"),
                ),
                Some(fixed) => (
                    format!("`{name}` is in {fixed}"),
                    format!("write the value in {fixed} as a bare number instead of {written}"),
                ),
                None => (
                    "each key's unit is given in the README".to_owned(),
                    format!("write the number alone: {number} instead of {written}"),
                ),
            };
            src.error(
                key,
                span,
                format!(
                    "`{written}` is a number with a unit, but units are fixed ({fixed_text}): only the number goes there"
                ),
                &hint,
            )
        }
    }
}

/// The error of a TOML syntax error at byte `at` that is a slip on its
/// line (`m = 120 kg` does not parse), if it is one.
pub(super) fn in_syntax_error(src: &Source, at: usize) -> Option<GridError> {
    let at = at.min(src.text.len());
    let line_start = src.text[..at].rfind('\n').map_or(0, |i| i + 1);
    let line = src.text[line_start..].lines().next().unwrap_or("");
    // The values on the line: after its key, cut at commas and brackets;
    // inside an inline table, after each key. Comments cut naively.
    let line = line.split('#').next().unwrap_or("");
    let value_start = line.find('=').map_or(0, |i| i + 1);
    let value = &line[value_start..];
    let mut from = 0;
    let ends = value.char_indices().chain([(value.len(), ',')]);
    for (i, c) in ends {
        if !matches!(c, ',' | '[' | ']' | '{' | '}') {
            continue;
        }
        let piece = &value[from..i];
        let (offset, item) = match piece.rfind('=') {
            Some(e) => (from + e + 1, &piece[e + 1..]),
            None => (from, piece),
        };
        from = i + c.len_utf8();
        let written = item.trim();
        let Some(s) = slip(written) else { continue };
        let start = line_start + value_start + offset + (item.len() - item.trim_start().len());
        let key = key_at(src.text, start);
        return Some(error(src, &key, start..start + written.len(), written, &s));
    }
    None
}

/// The parameter or setting a dotted key is of: `m` for
/// `parameters.m.start`, `horizon` for `metrics.horizon`.
fn name_of(key: &str) -> &str {
    let mut parts = key.split('.');
    match (parts.next(), parts.next()) {
        (Some(_), Some(name)) => name,
        (Some(name), None) => name,
        _ => key,
    }
}

/// The unit `key` is given in, as the registry fixes it (`""` for a
/// dimensionless one), if known.
fn fixed_unit(def: Option<&ModelDef>, key: &str) -> Option<&'static str> {
    let mut parts = key.split('.');
    match (parts.next()?, parts.next()) {
        ("parameters", Some(name)) => def?.parameters.iter().find_map(|p| {
            if p.name == name {
                Some(p.unit)
            } else {
                p.alias.filter(|a| a.name == name).map(|a| a.unit)
            }
        }),
        ("metrics", Some("horizon")) | ("trajectory", Some("t")) => Some("s"),
        ("metrics", Some("critical_tolerance" | "settling_threshold" | "rise_limits")) => Some(""),
        _ => None,
    }
}

/// The model a grid text names, as a scan of its top-level lines finds it
/// (the text may not parse): the mechanical one when it names none, a
/// chain of `dofs` masses (all the chain's parameters when unknown).
fn model_in(text: &str) -> Option<&'static ModelDef> {
    let top = |key: &str| {
        text.lines()
            .take_while(|l| !l.trim_start().starts_with('['))
            .find_map(|l| {
                let (k, v) = l.split('#').next()?.split_once('=')?;
                (k.trim().trim_matches('"') == key).then(|| v.trim().trim_matches('"').to_owned())
            })
    };
    let model = match top("model") {
        Some(name) => Model::from_name(&name)?,
        None => Model::Mechanical,
    };
    Some(match model {
        Model::Chain(_) => {
            let dofs = top("dofs")
                .and_then(|d| d.parse().ok())
                .unwrap_or(chain::MAX_DOFS)
                .clamp(1, chain::MAX_DOFS);
            let excitation = top("excitation")
                .and_then(|e| chain::Excitation::from_name(&e))
                .unwrap_or(chain::Excitation::Force);
            let damping = top("damping")
                .and_then(|d| chain::Damping::from_name(&d))
                .unwrap_or_default();
            chain::def(dofs, excitation, damping)
        }
        other => other.def(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn slips_are_told_from_numbers_and_from_other_strings() {
        let unit = |n: &str, u: &str| {
            Some(Slip::Unit {
                number: n.into(),
                unit: u.into(),
            })
        };
        assert_eq!(slip("120 kg"), unit("120", "kg"));
        assert_eq!(slip("120kg"), unit("120", "kg"));
        assert_eq!(slip("2.5e3 N/m"), unit("2.5e3", "N/m"));
        assert_eq!(slip("1e-3 H"), unit("1e-3", "H"));
        assert_eq!(slip("50 Hz"), unit("50", "Hz"));
        assert_eq!(slip("10 Ω"), unit("10", "Ω"));
        assert_eq!(
            slip("np.float64(1.0)"),
            Some(Slip::Numpy {
                number: "1.0".into()
            })
        );
        assert_eq!(
            slip("numpy.int64(3)"),
            Some(Slip::Numpy { number: "3".into() })
        );
        for not in [
            "120",
            "kg",
            "abc",
            "1.0.0",
            "x(1.0)",
            "np.float64(x)",
            "120 = kg",
            "",
        ] {
            assert_eq!(slip(not), None, "{not}");
        }
    }

    #[test]
    fn units_come_from_the_registry_of_the_model_named() {
        let mech = model_in("[parameters]\nm = 1\n");
        assert_eq!(fixed_unit(mech, "parameters.m"), Some("kg"));
        assert_eq!(fixed_unit(mech, "parameters.f_hz"), Some("Hz"));
        assert_eq!(fixed_unit(mech, "parameters.wf.start"), Some("rad/s"));
        let rlc = model_in("model = \"electrical\" # RLC\n[parameters]\nL = 1\n");
        assert_eq!(fixed_unit(rlc, "parameters.C"), Some("F"));
        let tmd = model_in("model = \"absorber\"\n");
        assert_eq!(fixed_unit(tmd, "parameters.mu"), Some(""));
        let chain = model_in("model = \"chain\"\ndofs = 3\n");
        assert_eq!(fixed_unit(chain, "parameters.m3"), Some("kg"));
        assert_eq!(fixed_unit(chain, "parameters.m4"), None);
        assert_eq!(fixed_unit(mech, "metrics.horizon"), Some("s"));
        assert_eq!(fixed_unit(None, "parameters.m"), None);
    }
}
