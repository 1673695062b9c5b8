//! The metrics file against the stock writer: the engine's chunks through
//! the sink's row groups and file writer.

use bytes::Bytes;

use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;

use arrow_schema::SchemaRef;
use parquet::arrow::ArrowWriter;
use parquet::arrow::arrow_writer::ArrowWriterOptions;
use parquet::schema::types::SchemaDescPtr;

use crate::engine::layout::metrics;
use crate::grid::Grid;
use crate::grid::{Limits, parse};
use crate::output::parquet::encode::EncodedChunk;
use crate::output::parquet::file::ChunkFileWriter;
use crate::output::row_groups::RowGroups;

/// The row groups of `grid`'s sweep, as the sink makes them.
fn row_groups(grid: &Grid, descr: &SchemaDescPtr) -> Vec<Vec<EncodedChunk>> {
    let layout = metrics(grid);
    let mut groups = RowGroups::new(&layout, descr);
    let encoder = groups.page_encoder();
    let (mut out, mut pages) = (Vec::new(), Vec::new());
    crate::engine::sweep::for_each_chunk(grid, |chunk| {
        encoder.encode(chunk, &mut pages);
        out.extend(groups.push(chunk, &mut pages));
        Ok::<(), ()>(())
    })
    .unwrap();
    out.extend(groups.take());
    out
}

/// `grid`'s file from [`ChunkFileWriter`], and from the stock file writer
/// splicing in the same column chunks.
fn both_files(grid: &Grid) -> (Vec<u8>, Vec<u8>) {
    let layout = metrics(grid);
    let (schema, props): (SchemaRef, _) = (layout.schema(), layout.writer_properties());
    let mut ours = Vec::new();
    let mut file = ChunkFileWriter::new(&mut ours, &schema, props.clone()).unwrap();
    let groups = row_groups(grid, &file.schema_descr().clone());
    let options = ArrowWriterOptions::new().with_properties(props);
    let stock = ArrowWriter::try_new_with_options(Vec::new(), schema, options).unwrap();
    let (mut stock, _) = stock.into_serialized_writer().unwrap();
    for group in groups {
        let mut rg = stock.next_row_group().unwrap();
        for chunk in &group {
            let bytes = Bytes::from(chunk.bytes.parts().concat());
            rg.append_column(&bytes, chunk.close.clone()).unwrap();
        }
        rg.close().unwrap();
        file.append_row_group(group).unwrap();
    }
    file.finish().unwrap();
    (ours, stock.into_inner().unwrap())
}

#[test]
fn the_file_is_the_stock_writers_splice_for_every_kind_of_column_and_model() {
    // Every plan: point (delta), parameters and system metrics (dictionary
    // pages, runs split across chunks and row groups), damping_class
    // (strings), wf (cyclic), per-row pages; nullable run and per-row
    // columns (c = 0 is undamped: no settling time, no Q); both models,
    // every codec, a short last row group.
    let codecs = ["zstd", "snappy", "lz4", "none"];
    for (i, codec) in codecs.iter().enumerate() {
        let model = if i % 2 == 0 {
            "mechanical"
        } else {
            "electrical"
        };
        let (a, b, c) = if model == "mechanical" {
            ("m", "k", "c")
        } else {
            ("L", "C", "R")
        };
        let text = format!(
            "model = \"{model}\"\n[parameters]\n{a} = [1.0, 2.0]\n{b} = [1.0, 4.0]\n\
             {c} = [0.0, 0.5, 3.0]\nwf = {{ start = 0.0, stop = 3.0, num = 3001 }}\n\
             [metrics]\ngroups = [\"system\", \"response\", \"transient\"]\nhorizon = 5.0\n\
             [output]\ncompression = \"{codec}\"\nrow_group_rows = 15000\n"
        );
        let grid = parse(&text, "t", Limits::default()).unwrap();
        let (ours, stock) = both_files(&grid);
        assert!(ours == stock, "{model} {codec}: not the stock splice");
        let meta = ParquetRecordBatchReaderBuilder::try_new(Bytes::from(ours)).unwrap();
        assert_eq!(meta.metadata().num_row_groups(), 3);
        assert_eq!(meta.metadata().file_metadata().num_rows(), 36012);
    }
}
