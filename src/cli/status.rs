//! `msd-sweep status DIR`: the state of a sharded dataset.

use std::path::PathBuf;

use clap::Args;

use super::exit::report;
use super::out;
use crate::error::exit;
use crate::shard::status::Success;

/// The arguments of `status`.
#[derive(Args, Debug)]
pub(super) struct StatusArgs {
    /// The dataset directory (`-o DIR` of the sharded runs).
    dir: PathBuf,
    /// Print JSON instead of text.
    #[arg(long)]
    json: bool,
}

/// The complete, missing and stale shards of a dataset directory (and of
/// its trajectory's) and the rows present; writes or verifies
/// `DIR/_SUCCESS`. Exit 0 only when the dataset is complete, 1 when shards
/// are missing or differ from `_SUCCESS`.
pub(super) fn status(args: StatusArgs) -> i32 {
    let dir = &args.dir;
    let s = match crate::dataset_status(dir) {
        Ok(s) => s,
        Err(e) => return report(&e),
    };
    let missing = s.missing();
    let shell: Vec<String> = missing.iter().map(u64::to_string).collect();
    if args.json {
        out::print_json(&serde_json::json!({
            "dir": dir,
            "complete": s.is_complete(),
            "grid_hash": s.grid_hash,
            "version": s.version,
            "shards": s.count,
            "missing": missing,
            "missing_array": s.missing_array(),
            "missing_shell": shell.join(" "),
            "tables": s.tables,
        }));
    } else {
        let mut text = String::new();
        let mut line = |l: String| {
            text.push_str(&l);
            text.push('\n');
        };
        for t in &s.tables {
            line(format!(
                "{}: {}: {} of {} shards complete, {} missing, {} stale; {} of {} rows",
                t.dir.display(),
                t.table,
                t.complete.len(),
                s.count,
                t.missing.len(),
                t.stale.len(),
                t.rows_present,
                t.rows_expected
            ));
            for p in &t.stale {
                line(format!("stale: {}", p.display()));
            }
            for p in &t.damaged {
                line(format!(
                    "damaged (a page's CRC-32 does not match; delete it and rerun its shard): {}",
                    p.display()
                ));
            }
            let manifest = t.dir.join("_SUCCESS");
            match &t.success {
                Success::Absent => {}
                Success::Written => line(format!("wrote {}", manifest.display())),
                Success::Verified => line(format!(
                    "verified every part against {}",
                    manifest.display()
                )),
                Success::Mismatch(names) => line(format!(
                    "differs from {} (corrupt or gone; delete such a part and rerun its shard): {}",
                    manifest.display(),
                    names.join(" ")
                )),
                Success::Foreign => line(format!(
                    "{} is not an msd-sweep manifest: left as it is, nothing verified",
                    manifest.display()
                )),
            }
        }
        if !s.is_complete() {
            line(format!("missing: --array={}", s.missing_array()));
            line(format!("missing (shell): {}", shell.join(" ")));
        }
        out::print(&text);
    }
    if s.is_complete() { exit::OK } else { 1 }
}
