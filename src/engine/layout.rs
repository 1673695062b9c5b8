//! The tables of a grid as the writer sees them: which column comes from
//! which buffer, in file order, with the grid's codec and metadata.

use std::sync::Arc;

use crate::columns::{Kind, Metric, POINT, SAMPLE, T};
use crate::grid::Grid;
use crate::physics::sdof::DampingClass;
use crate::table::{Column, Layout, META_GRID, META_VERSION, Source};

/// The metrics table: `point`, every parameter (and an alias's column), the
/// selected metrics.
pub fn metrics(grid: &Grid) -> Layout {
    let mut columns = vec![point()];
    if let Some(d) = &grid.design {
        columns.push(Column {
            name: SAMPLE.name,
            unit: SAMPLE.unit,
            nullable: false,
            source: Source::Sample(d.points),
        });
    }
    columns.extend(parameters(grid, |i| {
        if i == grid.slow_len() {
            Source::Cyclic(Arc::from(grid.fast_axis()))
        } else {
            Source::RunParam(i)
        }
    }));
    for s in grid.selected_metrics() {
        let i = s.slot;
        let source = match (s.kind, s.constant_along_wf()) {
            (Kind::Category, _) if s.metric == Metric::DampingClass => {
                Source::Category(&DampingClass::NAMES)
            }
            (Kind::Category, _) => Source::CategoryRun(i, &DampingClass::NAMES),
            (_, true) => Source::RunMetric(i),
            (_, false) => Source::RowMetric(i),
        };
        columns.push(Column {
            name: s.name,
            unit: s.unit,
            nullable: s.nullable,
            source,
        });
    }
    layout(grid, columns)
}

/// The trajectory table: `point`, every parameter (and an alias's column),
/// `t`, the model's time-domain columns.
pub fn trajectory(grid: &Grid) -> Layout {
    let mut columns = vec![point()];
    columns.extend(parameters(grid, |_| Source::Repeated));
    let unique = |name, unit| Column {
        name,
        unit,
        nullable: false,
        source: Source::RowValues,
    };
    columns.push(unique(T.name, T.unit));
    for c in grid.def().trajectory {
        columns.push(unique(c.name, c.unit));
    }
    layout(grid, columns)
}

fn point() -> Column {
    Column {
        name: POINT.name,
        unit: POINT.unit,
        nullable: false,
        source: Source::Point,
    }
}

/// The parameter columns, each from `source(i)`; an alias's column is cyclic
/// in the values the grid gave.
fn parameters(grid: &Grid, source: impl Fn(usize) -> Source) -> Vec<Column> {
    let mut columns = Vec::new();
    for (i, p) in grid.parameters().iter().enumerate() {
        columns.push(Column {
            name: p.name,
            unit: p.unit,
            nullable: false,
            source: source(i),
        });
        if let (Some(alias), Some(values)) = (p.alias, &grid.fast_alias)
            && grid.has_alias_column(i)
        {
            let source = match source(i) {
                Source::Cyclic(_) => Source::Cyclic(Arc::from(values.as_slice())),
                other => other,
            };
            columns.push(Column {
                name: alias.name,
                unit: alias.unit,
                nullable: false,
                source,
            });
        }
    }
    columns
}

fn layout(grid: &Grid, columns: Vec<Column>) -> Layout {
    Layout {
        columns,
        compression: grid.compression,
        float_encoding: grid.float_encoding,
        row_group_rows: grid.row_group_rows,
        distinct_runs: grid.design.is_some(),
        metadata: vec![
            (META_GRID.to_owned(), grid.source.clone()),
            (
                META_VERSION.to_owned(),
                env!("CARGO_PKG_VERSION").to_owned(),
            ),
        ],
    }
}
