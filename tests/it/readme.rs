//! The column tables of docs/models.md are the registry's.

use msd_sweep::grid::Model;
use msd_sweep::models::chain::{ChainSpec, Excitation};

#[test]
fn docs_column_tables_match_the_registry() {
    let docs = std::fs::read_to_string("docs/models.md").unwrap();
    for (model, arg) in [
        (Model::Mechanical, "mechanical"),
        (Model::Electrical, "electrical"),
        (
            Model::Chain(ChainSpec {
                dofs: 2,
                excitation: Excitation::Force,
                forced_mass: 1,
                damping: Default::default(),
            }),
            "chain",
        ),
        (Model::Absorber, "absorber"),
        (Model::QuarterCar, "quarter_car"),
    ] {
        assert!(
            docs.contains(&model.def().markdown_table()),
            "docs/models.md's {arg} column table is stale: regenerate it with `cargo run --example column_table -- {arg}`"
        );
    }
}
