//! `msd-sweep verify FILE|DIR`: every page's CRC-32, and a dataset's parts
//! against `_SUCCESS`.

use std::path::PathBuf;

use clap::Args;

use super::{fail, out};
use crate::error::exit;
use crate::shard::verify::verify_path;

/// The arguments of `verify`.
#[derive(Args, Debug)]
pub(super) struct VerifyArgs {
    /// A Parquet file, or a dataset directory (`-o DIR` of sharded runs).
    path: PathBuf,
    /// Print JSON instead of text.
    #[arg(long)]
    json: bool,
}

/// Checks every page; exit 0 when all is intact (or carries no checksum to
/// check), 1 when damage is found. Writes nothing.
pub(super) fn verify(args: VerifyArgs) -> i32 {
    if !args.path.exists() {
        return fail(
            exit::NO_INPUT,
            format!("{}: no such file or directory", args.path.display()),
        );
    }
    let v = match verify_path(&args.path) {
        Ok(v) => v,
        Err(e) => return fail(exit::NO_INPUT, format!("{}: {e}", args.path.display())),
    };
    let intact = v.is_intact();
    if args.json {
        let mut json = serde_json::to_value(&v).expect("a report serializes");
        json["intact"] = intact.into();
        out::print_json(&json);
    } else {
        let mut text = String::new();
        for f in &v.files {
            for line in f.lines() {
                text.push_str(&line);
                text.push('\n');
            }
        }
        for m in v.manifest_mismatches.iter().chain(&v.manifest_missing) {
            text.push_str(&format!("differs from _SUCCESS: {m}\n"));
        }
        for m in &v.other_manifests {
            text.push_str(&format!(
                "{} is of another dataset than its parts (another grid, version or shard count): not compared; `msd-sweep status` replaces it\n",
                m.display()
            ));
        }
        if v.manifest && v.manifest_mismatches.is_empty() && v.manifest_missing.is_empty() {
            text.push_str("every part matches _SUCCESS (size and XXH64)\n");
        }
        out::print(&text);
    }
    if intact { exit::OK } else { 1 }
}
