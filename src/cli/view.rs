//! `msd-sweep plot` and `msd-sweep inspect`: a look at a result.

use std::path::PathBuf;

use clap::Args;

use super::{fail, out};
use crate::error::exit;
use crate::view::{self, table::ViewError};

/// The arguments of `inspect`.
#[derive(Args, Debug)]
pub(super) struct InspectArgs {
    /// The Parquet file or dataset directory.
    input: PathBuf,
    /// Print JSON instead of text.
    #[arg(long)]
    json: bool,
}

/// The arguments of `plot`.
#[cfg(feature = "plot")]
#[derive(Args, Debug)]
pub(super) struct PlotArgs {
    /// The Parquet file or dataset directory.
    input: PathBuf,
    /// The x column.
    #[arg(long, value_name = "COL")]
    x: String,
    /// A y column (repeat for several); with --heat, the heat map's y.
    #[arg(long = "y", value_name = "COL")]
    y: Vec<String>,
    /// One curve per value of this column, with a legend.
    #[arg(long, value_name = "COL")]
    by: Option<String>,
    /// Keep only these rows: "c=0.5,k=1" (a number picks the column's
    /// nearest value; a category its name).
    #[arg(long = "where", value_name = "COL=V,...")]
    where_: Option<String>,
    /// A heat map of this column over (--x, --y).
    #[arg(long, value_name = "COL")]
    heat: Option<String>,
    /// Logarithmic x axis.
    #[arg(long)]
    logx: bool,
    /// Logarithmic y axis.
    #[arg(long)]
    logy: bool,
    /// The figure's title.
    #[arg(long)]
    title: Option<String>,
    /// The figure: .svg or .png.
    #[arg(short, long, value_name = "FIG")]
    output: PathBuf,
    /// Width x height in pixels.
    #[arg(long, default_value = "800x500", value_parser = size)]
    size: (u32, u32),
    /// Also write the points drawn as CSV (curve,x,y or x,y,value).
    #[arg(long, value_name = "CSV")]
    points: Option<PathBuf>,
    /// Replace an existing figure (or points file).
    #[arg(long)]
    overwrite: bool,
}

#[cfg(feature = "plot")]
fn size(s: &str) -> Result<(u32, u32), String> {
    let (w, h) = s
        .split_once(['x', 'X'])
        .ok_or_else(|| format!("{s}: give WIDTHxHEIGHT in pixels, as 800x500"))?;
    let px = |v: &str| -> Result<u32, String> {
        match v.trim().parse::<u32>() {
            Ok(n) if (64..=8192).contains(&n) => Ok(n),
            _ => Err(format!("{s}: each side must be 64 to 8192 pixels")),
        }
    };
    Ok((px(w)?, px(h)?))
}

/// What is wrong with the figure's name, if anything: its extension says
/// the format.
#[cfg(feature = "plot")]
fn figure_problem(c: &PlotArgs) -> Option<String> {
    let ext = c.output.extension().and_then(|e| e.to_str());
    if matches!(ext, Some("svg" | "png")) {
        return None;
    }
    Some(format!(
        "{}: a figure is written as .svg or .png, so give -o a name ending in one of them",
        c.output.display()
    ))
}

/// The exit code of a view's error.
fn view_exit(e: &ViewError) -> i32 {
    match e {
        ViewError::UnknownColumn { .. } | ViewError::NoMatch { .. } | ViewError::Usage(_) => {
            exit::USAGE
        }
        ViewError::Open { .. } | ViewError::Read { .. } => exit::NO_INPUT,
        ViewError::Draw(_) => exit::IO_ERR,
    }
}

/// Describes a result; returns the exit code.
pub(super) fn inspect(args: InspectArgs) -> i32 {
    let report =
        match view::table::Table::open(&args.input).and_then(|t| view::inspect::inspect(&t)) {
            Ok(r) => r,
            Err(e) => return fail(view_exit(&e), &e),
        };
    if args.json {
        out::print_json(&report);
    } else {
        out::print(&report.text());
    }
    exit::OK
}

/// Draws a figure (and its points); returns the exit code.
#[cfg(feature = "plot")]
pub(super) fn plot(c: PlotArgs) -> i32 {
    if let Some(msg) = figure_problem(&c) {
        return fail(exit::USAGE, msg);
    }
    for p in std::iter::once(&c.output).chain(&c.points) {
        if !c.overwrite && std::fs::symlink_metadata(p).is_ok() {
            let (code, msg) = out::file_error(p, &std::io::ErrorKind::AlreadyExists.into());
            return fail(code, msg);
        }
    }
    let conds = match c
        .where_
        .as_deref()
        .map(view::table::parse_where)
        .transpose()
    {
        Ok(w) => w.unwrap_or_default(),
        Err(e) => return fail(view_exit(&e), &e),
    };
    let (ys, heat_y) = if c.heat.is_some() {
        if c.y.len() != 1 {
            return fail(exit::USAGE, "--heat COL needs --x COL and one --y COL");
        }
        (Vec::new(), c.y.first().cloned())
    } else {
        (c.y.clone(), None)
    };
    let req = view::PlotRequest {
        x: c.x.clone(),
        ys,
        by: c.by.clone(),
        heat: c.heat.clone(),
        heat_y,
        conds,
        frame: view::plot::Frame {
            title: c.title.clone(),
            x_label: String::new(),
            y_label: String::new(),
            logx: c.logx,
            logy: c.logy,
            width: c.size.0,
            height: c.size.1,
        },
    };
    let mut drawn = None;
    let result = out::write_new(&c.output, c.overwrite, |temp| {
        match view::plot(&c.input, &req, temp) {
            Ok(d) => {
                drawn = Some(d);
                Ok(())
            }
            Err(e) => Err((view_exit(&e), e.to_string())),
        }
    });
    if let Err((code, msg)) = result {
        return fail(code, msg);
    }
    let (drawn, resolved) = drawn.expect("drawn when written");
    if !resolved.is_empty() {
        let r: Vec<String> = resolved
            .iter()
            .map(|c| format!("{}={}", c.column, c.value))
            .collect();
        eprintln!("msd-sweep: where {}", r.join(","));
    }
    if let Some(p) = &c.points {
        let csv = view::points_csv(&drawn);
        let written = out::write_new(p, c.overwrite, |temp| {
            std::fs::write(temp, &csv).map_err(|e| out::file_error(p, &e))
        });
        if let Err((code, msg)) = written {
            return fail(code, msg);
        }
    }
    eprintln!("msd-sweep: drew {}", c.output.display());
    exit::OK
}
