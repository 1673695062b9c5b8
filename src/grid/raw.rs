//! Stage 1: the grid file as written, deserialized by serde into structs
//! that refuse unknown keys and keep the span of every value.

use std::collections::BTreeMap;
use std::fmt;

use serde::Deserialize;
use serde::de::value::{MapAccessDeserializer, SeqAccessDeserializer};
use serde::de::{self, Deserializer, MapAccess, SeqAccess, Visitor};
use toml::Spanned;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawGrid {
    pub(super) model: Option<Spanned<String>>,
    pub(super) output: Option<Spanned<RawOutput>>,
    pub(super) parameters: Option<Spanned<BTreeMap<Spanned<String>, Spanned<RawAxis>>>>,
    pub(super) metrics: Option<Spanned<RawMetrics>>,
    pub(super) trajectory: Option<Spanned<RawTrajectory>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawTrajectory {
    pub(super) t: Option<Spanned<RawAxis>>,
    pub(super) output: Option<Spanned<String>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawMetrics {
    pub(super) groups: Option<Spanned<Vec<Spanned<String>>>>,
    pub(super) critical_tolerance: Option<Spanned<f64>>,
    pub(super) horizon: Option<Spanned<f64>>,
    pub(super) settling_threshold: Option<Spanned<f64>>,
    pub(super) rise_limits: Option<Spanned<Vec<Spanned<f64>>>>,
}

/// `output = "path"`, or an `[output]` table with `path`, `compression`,
/// `row_group_rows`; both become the table's fields.
pub(super) struct RawOutput(pub(super) RawOutputTable);

#[derive(Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawOutputTable {
    pub(super) path: Option<Spanned<String>>,
    pub(super) compression: Option<Spanned<String>>,
    pub(super) row_group_rows: Option<Spanned<i64>>,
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
pub(super) enum RawAxis {
    Number(f64),
    List(Vec<Spanned<f64>>),
    Range(RawRange),
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawRange {
    pub(super) start: Spanned<f64>,
    pub(super) stop: Spanned<f64>,
    pub(super) num: Option<Spanned<i64>>,
    pub(super) step: Option<Spanned<f64>>,
    pub(super) scale: Option<Spanned<String>>,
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
