//! What `msd-sweep plot` draws: the request, the curves or heat map of a
//! table, and the points as CSV.

use std::path::Path;

use super::plot::{Frame, Heat, heat_map, kind, label, line_plot};
use super::select::{Curve, curves, select, table_grid};
use super::table::{Cond, Table, Values, ViewError, format_number};

/// What `msd-sweep plot` is asked to draw.
#[derive(Clone, Debug)]
pub struct PlotRequest {
    /// The x column.
    pub x: String,
    /// The y columns of a line plot (empty for a heat map).
    pub ys: Vec<String>,
    /// One curve per value of this column.
    pub by: Option<String>,
    /// The column a heat map colours its (x, y) cells by.
    pub heat: Option<String>,
    /// The y column of a heat map.
    pub heat_y: Option<String>,
    /// The `--where` conditions.
    pub conds: Vec<Cond>,
    /// Logarithmic axes, limits, title, size.
    pub frame: Frame,
}

/// What a plot drew: its curves or its heat map, and the `--where`
/// conditions as resolved to the values the table has.
#[derive(Clone, Debug, PartialEq)]
pub enum Drawn {
    /// A line plot's curves.
    Lines(Vec<Curve>),
    /// A heat map's cells.
    Heat(Heat),
}

/// The heat map of column `value` over (`x`, `y`) of the rows `conds` keep:
/// one cell per pair of values; several rows in one cell is an error that
/// names the columns to pin with `--where`.
pub fn heat_cells(
    table: &Table,
    x: &str,
    y: &str,
    value: &str,
    conds: &[Cond],
) -> Result<(Heat, Vec<Cond>), ViewError> {
    let wanted = vec![x.to_owned(), y.to_owned(), value.to_owned()];
    let (cols, resolved) = select(table, &wanted, conds)?;
    let distinct = |v: &Values| {
        let mut u: Vec<f64> = (0..v.len())
            .map(|i| v.num(i))
            .filter(|x| !x.is_nan())
            .collect();
        u.sort_by(f64::total_cmp);
        u.dedup();
        u
    };
    let (xs, ys) = (distinct(&cols[0]), distinct(&cols[1]));
    let mut cells: Vec<Option<f64>> = vec![None; xs.len() * ys.len()];
    let mut seen = vec![false; cells.len()];
    for r in 0..cols[0].len() {
        let (xv, yv) = (cols[0].num(r), cols[1].num(r));
        let (Ok(ix), Ok(iy)) = (
            xs.binary_search_by(|a| a.total_cmp(&xv)),
            ys.binary_search_by(|a| a.total_cmp(&yv)),
        ) else {
            continue;
        };
        let i = iy * xs.len() + ix;
        if seen[i] {
            let mut free: Vec<String> = table_grid(table)
                .map(|g| {
                    g.parameters()
                        .iter()
                        .zip(&g.axes)
                        .filter(|(p, a)| {
                            a.len() > 1
                                && p.name != x
                                && p.name != y
                                && !conds.iter().any(|c| c.column == p.name)
                        })
                        .map(|(p, _)| p.name.to_owned())
                        .collect()
                })
                .unwrap_or_default();
            if free.is_empty() {
                free.push("the other columns".into());
            }
            return Err(ViewError::Usage(format!(
                "--heat {value}: several rows in the cell {x}={}, {y}={}; pin {} with --where",
                format_number(xv),
                format_number(yv),
                free.join(", ")
            )));
        }
        seen[i] = true;
        let v = cols[2].num(r);
        cells[i] = v.is_finite().then_some(v);
    }
    let categories = match &cols[2] {
        Values::Cat(_, names) => Some(names.clone()),
        Values::Num(_) => None,
    };
    Ok((
        Heat {
            xs,
            ys,
            cells,
            categories,
        },
        resolved,
    ))
}

/// Reads what `req` asks of the table at `input` and draws it into `out`;
/// returns what was drawn and the resolved conditions.
pub fn plot(input: &Path, req: &PlotRequest, out: &Path) -> Result<(Drawn, Vec<Cond>), ViewError> {
    kind(out)?;
    let f = &req.frame;
    if req.heat.is_some() {
        if f.log_x || f.log_y || f.x_lim.is_some() || f.y_lim.is_some() {
            return Err(ViewError::Usage(
                "--log-x, --log-y, --xlim and --ylim are for line plots; a heat map takes --log-z"
                    .into(),
            ));
        }
    } else if f.log_z {
        return Err(ViewError::Usage(
            "--log-z is for heat maps (--heat COL); a line plot takes --log-y".into(),
        ));
    }
    let table = Table::open(input)?;
    let mut frame = req.frame.clone();
    if frame.x_label.is_empty() {
        frame.x_label = label(&req.x, &table.unit(&req.x));
    }
    match &req.heat {
        Some(value) => {
            let y = req
                .heat_y
                .as_deref()
                .ok_or_else(|| ViewError::Usage("--heat COL needs --x COL and --y COL".into()))?;
            let (heat, resolved) = heat_cells(&table, &req.x, y, value, &req.conds)?;
            if frame.y_label.is_empty() {
                frame.y_label = label(y, &table.unit(y));
            }
            let value_label = label(value, &table.unit(value));
            heat_map(&heat, &value_label, &frame, out)?;
            Ok((Drawn::Heat(heat), resolved))
        }
        None => {
            if req.ys.is_empty() {
                return Err(ViewError::Usage(
                    "give --y COL (one or more), or --heat COL with --y".into(),
                ));
            }
            let width = frame.width as usize;
            let (curves, resolved) = curves(
                &table,
                &req.x,
                &req.ys,
                req.by.as_deref(),
                &req.conds,
                width,
            )?;
            if frame.y_label.is_empty() {
                let units: Vec<String> = req.ys.iter().map(|y| table.unit(y)).collect();
                frame.y_label = if req.ys.len() == 1 {
                    label(&req.ys[0], &units[0])
                } else if units.iter().all(|u| *u == units[0]) {
                    label(&req.ys.join(", "), &units[0])
                } else {
                    req.ys.join(", ")
                };
            }
            line_plot(&curves, &frame, out)?;
            Ok((Drawn::Lines(curves), resolved))
        }
    }
}

/// The points drawn, as CSV: `curve,x,y` per point of a line plot (the
/// curve's legend), `x,y,value` per cell of a heat map (empty for none).
pub fn points_csv(drawn: &Drawn) -> String {
    use std::fmt::Write;
    let mut s = String::new();
    match drawn {
        Drawn::Lines(curves) => {
            s.push_str("curve,x,y\n");
            for c in curves {
                for (x, y) in &c.points {
                    let _ = writeln!(s, "\"{}\",{x:?},{y:?}", c.label.replace('"', "\"\""));
                }
            }
        }
        Drawn::Heat(h) => {
            s.push_str("x,y,value\n");
            for (iy, y) in h.ys.iter().enumerate() {
                for (ix, x) in h.xs.iter().enumerate() {
                    let v = h.cells[iy * h.xs.len() + ix];
                    let v = v.map(|v| format!("{v:?}")).unwrap_or_default();
                    let _ = writeln!(s, "{x:?},{y:?},{v}");
                }
            }
        }
    }
    s
}
