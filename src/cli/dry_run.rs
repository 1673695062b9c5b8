//! `--dry-run`: what a run would do, printed without writing anything.

use std::path::Path;

use super::progress::bytes;
use super::space::Space;
use crate::columns::ColumnInfo;
use crate::error::exit;
use crate::grid::Compression;
use crate::{Grid, WriteOptions};

fn codec_name(codec: Compression) -> &'static str {
    match codec {
        Compression::Zstd => "zstd",
        Compression::Snappy => "snappy",
        Compression::Lz4 => "lz4",
        Compression::None => "none",
    }
}

/// What happens to `path` if it exists: without `--overwrite` the run stops
/// with 73 before writing anything; with it, the file is replaced once the
/// new one is complete.
fn existing_output_note(path: &Path, overwrite: bool) -> Option<String> {
    if !path.exists() {
        return None;
    }
    Some(if overwrite {
        "  exists: --overwrite replaces it once the new file is complete".to_owned()
    } else {
        format!(
            "  exists: the run would fail with exit code {} (--overwrite replaces it)",
            exit::CANT_CREATE
        )
    })
}

/// `columns` as `name type unit` lines, aligned to the widest name and type.
fn columns_text(
    title: &str,
    columns: &[ColumnInfo],
    name_width: usize,
    type_width: usize,
) -> String {
    let mut s = format!("{title}:\n");
    for c in columns {
        let unit = if c.unit.is_empty() { "-" } else { c.unit };
        s.push_str(&format!(
            "  {:<name_width$}  {:<type_width$}  {unit}\n",
            c.name, c.type_name
        ));
    }
    s
}

/// The dry run's report of `grid` under `options`, whose outputs' file
/// system has `space`.
pub(super) fn report(grid: &Grid, options: &WriteOptions, space: &Space) -> String {
    let mut s = String::new();
    let mut line = |l: String| {
        s.push_str(&l);
        s.push('\n');
    };
    let path = crate::output_path(grid, options);
    line(format!("grid: valid ({} model)", grid.model.name()));
    line(format!("rows: {}", grid.rows));
    let sampled = |i: usize| {
        grid.design
            .as_ref()
            .is_some_and(|d| d.parameters.contains(&i))
    };
    let sizes: Vec<String> = grid
        .given_axes()
        .iter()
        .enumerate()
        .filter(|&(i, _)| !sampled(i))
        .map(|(_, a)| format!("{}={}", a.name, a.values.len()))
        .collect();
    line(format!("axes: {}", sizes.join(" ")));
    if let Some(d) = &grid.design {
        line(format!("design: {}", crate::grid::describe(grid, d)));
    }
    line(format!("output: {}", path.display()));
    line(format!("row groups: {} rows each", grid.row_group_rows));
    if let Some(note) = existing_output_note(&path, options.overwrite) {
        line(note);
    }
    if let (Some(t), Some(tp)) = (&grid.trajectory, crate::trajectory_path(grid, options)) {
        line(format!(
            "trajectory: {} rows ({} times each) to {}",
            t.rows,
            t.t.len(),
            tp.display()
        ));
        if let Some(note) = existing_output_note(&tp, options.overwrite) {
            line(note);
        }
    }
    let size = &space.estimate;
    let how = if size.exact { "exact" } else { "sampled" };
    let codec = codec_name(grid.compression);
    line(match size.trajectory {
        Some(t) => format!(
            "estimated size ({codec}, {how}): metrics {}, trajectory {}, total {}",
            bytes(size.metrics),
            bytes(t),
            bytes(size.total())
        ),
        None => format!("estimated size ({codec}, {how}): {}", bytes(size.metrics)),
    });
    if let Some(note) = space.note() {
        line(note);
    }
    let columns = grid.output_columns();
    let trajectory = if grid.trajectory.is_some() {
        grid.trajectory_columns()
    } else {
        Vec::new()
    };
    let all = || columns.iter().chain(&trajectory);
    let name_width = all().map(|c| c.name.chars().count()).max().unwrap_or(0);
    let type_width = all()
        .map(|c| c.type_name.chars().count())
        .max()
        .unwrap_or(0);
    s.push_str(&columns_text("columns", &columns, name_width, type_width));
    if !trajectory.is_empty() {
        s.push_str(&columns_text(
            "trajectory columns",
            &trajectory,
            name_width,
            type_width,
        ));
    }
    s
}
