//! Prints the README's column tables from the column registry:
//! `cargo run --example column_table -- mechanical` (or `electrical`,
//! `chain`: a 2-mass chain driven by a force, `absorber`, `quarter_car`).

use msd_sweep::grid::Model;
use msd_sweep::models::chain::{ChainSpec, Damping, Excitation};

/// The chain whose table the README shows.
pub const README_CHAIN: ChainSpec = ChainSpec {
    dofs: 2,
    excitation: Excitation::Force,
    forced_mass: 1,
    damping: Damping::Dashpots,
};

fn main() {
    let model = match std::env::args().nth(1).as_deref() {
        Some("electrical") => Model::Electrical,
        Some("chain") => Model::Chain(README_CHAIN),
        Some("absorber") => Model::Absorber,
        Some("quarter_car") => Model::QuarterCar,
        _ => Model::Mechanical,
    };
    print!("{}", model.def().markdown_table());
}
