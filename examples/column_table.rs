//! Prints the README's column tables from the column registry:
//! `cargo run --example column_table -- mechanical` (or `electrical`).

use msd_sweep::grid::Model;

fn main() {
    let model = match std::env::args().nth(1).as_deref() {
        Some("electrical") => Model::Electrical,
        _ => Model::Mechanical,
    };
    print!("{}", model.def().markdown_table());
}
