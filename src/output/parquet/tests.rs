//! Per-row float columns encoded as `BYTE_STREAM_SPLIT` pages by
//! [`super::pages`], written into a file by [`super::file`] (byte for
//! byte the file the stock writer splices from the same chunks) and read back
//! by the parquet crate: values, nulls, chunk statistics (equal to the stock
//! Arrow writer's for the same values) and the page index, over seeded random
//! pages that include nulls, all-null pages, ±0 and infinities.

use std::sync::Arc;

use arrow_array::cast::AsArray;
use arrow_array::types::Float64Type;
use arrow_array::{ArrayRef, Float64Array, RecordBatch};
use arrow_schema::{DataType, Field, Schema};
use bytes::Bytes;
use parquet::arrow::ArrowWriter;
use parquet::arrow::arrow_reader::{ArrowReaderOptions, ParquetRecordBatchReaderBuilder};
use parquet::basic::{BoundaryOrder, Encoding};
use parquet::file::metadata::{KeyValue, PageIndexPolicy, ParquetMetaData, SortingColumn};
use parquet::file::page_index::column_index::ColumnIndexMetaData;
use parquet::file::properties::{WriterProperties, WriterVersion};
use parquet::schema::types::{ColumnDescPtr, ColumnPath};
use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed};

use crate::table::{Compression, FloatEncoding};

thread_local! {
    /// The float encoding of the pages the helpers below write and of the
    /// stock writer they are compared with; [`check`] runs both.
    static FLOAT: std::cell::Cell<FloatEncoding> = const { std::cell::Cell::new(FloatEncoding::ByteStreamSplit) };
}
use super::encode::{self, EncodedChunk};
use super::file::ChunkFileWriter;
use super::pages::{FloatColumn, encode_float_page};

/// Columns `a` (required) and `b` (optional: NaN is null).
fn schema() -> Arc<Schema> {
    Arc::new(Schema::new(vec![
        Field::new("a", DataType::Float64, false),
        Field::new("b", DataType::Float64, true),
    ]))
}

fn properties(codec: Compression) -> WriterProperties {
    let mut b = WriterProperties::builder()
        .set_writer_version(WriterVersion::PARQUET_1_0)
        .set_compression(encode::parquet_codec(codec));
    for c in ["a", "b"] {
        b = b
            .set_column_dictionary_enabled(ColumnPath::from(c), false)
            .set_column_encoding(ColumnPath::from(c), FLOAT.get().encoding());
    }
    b.build()
}

fn array(values: &[f64], nullable: bool) -> ArrayRef {
    let nulls = nullable.then(|| values.iter().map(|v| !v.is_nan()).collect());
    Arc::new(Float64Array::new(values.to_vec().into(), nulls))
}

/// The column chunks of one row group of (a, b) pages, encoded page by page
/// with [`super::pages`].
fn chunks(
    codec: Compression,
    descrs: &[ColumnDescPtr],
    pages: &[(Vec<f64>, Vec<f64>)],
) -> Vec<EncodedChunk> {
    [(0, false), (1, true)]
        .into_iter()
        .map(|(leaf, nullable)| {
            let mut column = FloatColumn::default();
            for (a, b) in pages {
                let values = if leaf == 0 { a } else { b };
                column.push(encode_float_page(codec, FLOAT.get(), values, nullable));
            }
            column.finish(descrs[leaf].clone(), codec)
        })
        .collect()
}

/// The two leaf columns of `file`'s schema.
fn leaves<W: std::io::Write>(file: &ChunkFileWriter<'_, W>) -> Vec<ColumnDescPtr> {
    let descr = file.schema_descr();
    (0..2).map(|i| descr.column(i)).collect()
}

/// A file of one row group per entry of `groups`, each a list of pages of
/// (a, b) values, written by [`ChunkFileWriter`].
fn direct_file(
    props: WriterProperties,
    codec: Compression,
    groups: &[Vec<(Vec<f64>, Vec<f64>)>],
) -> Vec<u8> {
    let mut out = Vec::new();
    let mut file = ChunkFileWriter::new(&mut out, &schema(), props).unwrap();
    let descrs = leaves(&file);
    for pages in groups {
        file.append_row_group(chunks(codec, &descrs, pages))
            .unwrap();
    }
    file.finish().unwrap();
    out
}

/// The same chunks spliced in by the stock file writer
/// (`SerializedRowGroupWriter::append_column`), each chunk's pages
/// concatenated first.
fn spliced_file(
    props: WriterProperties,
    codec: Compression,
    groups: &[Vec<(Vec<f64>, Vec<f64>)>],
) -> Vec<u8> {
    let writer = ArrowWriter::try_new(Vec::new(), schema(), Some(props)).unwrap();
    let (mut file, _) = writer.into_serialized_writer().unwrap();
    let descrs: Vec<_> = (0..2).map(|i| file.schema_descr().column(i)).collect();
    for pages in groups {
        let mut rg = file.next_row_group().unwrap();
        for chunk in chunks(codec, &descrs, pages) {
            let bytes = Bytes::from(chunk.bytes.parts().concat());
            rg.append_column(&bytes, chunk.close).unwrap();
        }
        rg.close().unwrap();
    }
    file.into_inner().unwrap()
}

/// The same rows through the stock Arrow writer, one row group per group.
fn stock_file(codec: Compression, groups: &[Vec<(Vec<f64>, Vec<f64>)>]) -> Vec<u8> {
    let mut w = ArrowWriter::try_new(Vec::new(), schema(), Some(properties(codec))).unwrap();
    for pages in groups {
        for (a, b) in pages {
            let batch = RecordBatch::try_new(schema(), vec![array(a, false), array(b, true)]);
            w.write(&batch.unwrap()).unwrap();
        }
        w.flush().unwrap();
    }
    w.into_inner().unwrap()
}

fn read(bytes: Vec<u8>) -> (Vec<RecordBatch>, ParquetMetaData) {
    let options = ArrowReaderOptions::new().with_page_index_policy(PageIndexPolicy::Required);
    let builder =
        ParquetRecordBatchReaderBuilder::try_new_with_options(Bytes::from(bytes), options).unwrap();
    let meta = builder.metadata().as_ref().clone();
    let batches = builder.build().unwrap().collect::<Result<_, _>>().unwrap();
    (batches, meta)
}

fn column(batches: &[RecordBatch], i: usize) -> Vec<Option<f64>> {
    batches
        .iter()
        .flat_map(|b| b.column(i).as_primitive::<Float64Type>().iter())
        .collect()
}

/// Checks the direct file against its input and against the stock file.
/// [`check_one`] for each float encoding: `BYTE_STREAM_SPLIT`, then `PLAIN`.
fn check(codec: Compression, groups: &[Vec<(Vec<f64>, Vec<f64>)>]) {
    for fe in [FloatEncoding::ByteStreamSplit, FloatEncoding::Plain] {
        FLOAT.set(fe);
        check_one(codec, groups);
        // Every page of every chunk in the encoding asked for.
        let (_, meta) = read(direct_file(properties(codec), codec, groups));
        for rg in meta.row_groups() {
            for c in rg.columns() {
                assert!(c.encodings().any(|e| e == fe.encoding()), "{fe:?}");
                let other = match fe {
                    FloatEncoding::Plain => Encoding::BYTE_STREAM_SPLIT,
                    FloatEncoding::ByteStreamSplit => Encoding::PLAIN,
                };
                assert!(c.encodings().all(|e| e != other), "{fe:?}");
            }
        }
    }
    FLOAT.set(FloatEncoding::ByteStreamSplit);
}

fn check_one(codec: Compression, groups: &[Vec<(Vec<f64>, Vec<f64>)>]) {
    let direct = direct_file(properties(codec), codec, groups);
    // The file is the stock writer's from the same chunks, byte for byte.
    assert!(
        direct == spliced_file(properties(codec), codec, groups),
        "not the spliced file"
    );
    let (got, meta) = read(direct);
    let (want, ref_meta) = read(stock_file(codec, groups));
    // Values and nulls: the input, bit for bit.
    for leaf in 0..2 {
        let expected: Vec<Option<f64>> = groups
            .iter()
            .flatten()
            .flat_map(|(a, b)| if leaf == 0 { a } else { b })
            .map(|&v| (!v.is_nan()).then_some(v))
            .collect();
        let bits = |c: Vec<Option<f64>>| -> Vec<Option<u64>> {
            c.into_iter().map(|v| v.map(f64::to_bits)).collect()
        };
        assert_eq!(bits(column(&got, leaf)), bits(expected.clone()));
        assert_eq!(bits(column(&want, leaf)), bits(expected));
    }
    // Chunk statistics: the stock writer's.
    assert_eq!(meta.num_row_groups(), groups.len());
    assert_same_statistics(&meta, &ref_meta);
    // Page index: one entry per page, with the page's rows, nulls and bounds.
    for (g, pages) in groups.iter().enumerate() {
        let index = meta.page_index_for_row_group(g);
        for leaf in 0..2 {
            let locations = index.page_locations(leaf).expect("an offset index");
            assert_eq!(locations.len(), pages.len());
            let cim = index.column_index(leaf).expect("a column index");
            let ColumnIndexMetaData::DOUBLE(ci) = cim else {
                panic!("a double column index");
            };
            let mut first = 0;
            let (mut ascending, mut last) = (true, None::<(f64, f64)>);
            for (p, (a, b)) in pages.iter().enumerate() {
                let values = if leaf == 0 { a } else { b };
                assert_eq!(locations[p].first_row_index, first);
                first += values.len() as i64;
                let present: Vec<f64> = values.iter().copied().filter(|v| !v.is_nan()).collect();
                assert_eq!(
                    ci.null_count(p),
                    Some((values.len() - present.len()) as i64)
                );
                assert_eq!(ci.is_null_page(p), present.is_empty());
                if let (Some(lo), Some(hi)) = (
                    present
                        .iter()
                        .copied()
                        .reduce(|x, y| if y.total_cmp(&x).is_lt() { y } else { x }),
                    present
                        .iter()
                        .copied()
                        .reduce(|x, y| if y.total_cmp(&x).is_gt() { y } else { x }),
                ) {
                    assert_eq!(ci.min_value(p).map(|v| v.to_bits()), Some(lo.to_bits()));
                    assert_eq!(ci.max_value(p).map(|v| v.to_bits()), Some(hi.to_bits()));
                    if let Some((l, h)) = last {
                        ascending &= l.total_cmp(&lo).is_le() && h.total_cmp(&hi).is_le();
                    }
                    last = Some((lo, hi));
                }
            }
            if ascending {
                assert_eq!(cim.get_boundary_order(), Some(BoundaryOrder::ASCENDING));
            } else {
                assert_ne!(cim.get_boundary_order(), Some(BoundaryOrder::ASCENDING));
            }
        }
    }
}

/// Asserts that two files' column chunks carry equal statistics, row group by
/// row group (the direct file's against the stock writer's).
fn assert_same_statistics(meta: &ParquetMetaData, reference: &ParquetMetaData) {
    assert_eq!(meta.num_row_groups(), reference.num_row_groups());
    for (rg, ref_rg) in meta.row_groups().iter().zip(reference.row_groups()) {
        for (col, ref_col) in rg.columns().iter().zip(ref_rg.columns()) {
            assert_eq!(
                col.statistics(),
                ref_col.statistics(),
                "{}",
                col.column_path()
            );
            assert_eq!(col.num_values(), ref_col.num_values());
        }
    }
}

fn value() -> impl Strategy<Value = f64> {
    prop_oneof![
        8 => -1e3..1e3f64,
        1 => prop::sample::select(vec![
            0.0, -0.0, f64::INFINITY, f64::NEG_INFINITY, f64::MIN_POSITIVE, -5e-324, 1e308
        ]),
        2 => Just(f64::NAN),
    ]
}

/// A page: `a` never NaN; `b` with nulls, sometimes all null.
fn page() -> impl Strategy<Value = (Vec<f64>, Vec<f64>)> {
    (1usize..300, any::<bool>()).prop_flat_map(|(n, all_null)| {
        (
            prop::collection::vec(value().prop_filter("not NaN", |v| !v.is_nan()), n),
            if all_null {
                Just(vec![f64::NAN; n]).boxed()
            } else {
                prop::collection::vec(value(), n).boxed()
            },
        )
    })
}

fn codec() -> impl Strategy<Value = Compression> {
    prop::sample::select(vec![
        Compression::Zstd,
        Compression::Snappy,
        Compression::Lz4,
        Compression::None,
    ])
}

proptest! {
    #![proptest_config(Config { cases: 200, rng_seed: RngSeed::Fixed(0x9a6e5), failure_persistence: None, ..Config::default() })]

    #[test]
    fn random_pages_read_back_with_the_stock_writers_statistics(
        groups in prop::collection::vec(prop::collection::vec(page(), 1..6), 1..4),
        codec in codec(),
    ) {
        check(codec, &groups);
    }
}

#[test]
fn ascending_pages_have_an_ascending_boundary_order() {
    let pages: Vec<(Vec<f64>, Vec<f64>)> = (0..4)
        .map(|p| {
            let a: Vec<f64> = (0..1000).map(|i| (p * 1000 + i) as f64 * 0.5).collect();
            let b = a
                .iter()
                .map(|&v| if v % 3.0 == 0.0 { f64::NAN } else { v })
                .collect();
            (a, b)
        })
        .collect();
    check(Compression::Zstd, &[pages]);
}

#[test]
fn large_uncompressed_bodies_are_kept_whole() {
    // Bodies around the page writer's 8 KiB buffer: copied after the header
    // (below it) or passed through (above it), and one of a whole chunk.
    for n in [1000usize, 1022, 1023, 1024, 1100, 4096, 32768] {
        let a: Vec<f64> = (0..n).map(|i| (i as f64 * 0.37).sin() * 1e3).collect();
        let b = a
            .iter()
            .map(|&v| if v > 500.0 { f64::NAN } else { v })
            .collect();
        check(Compression::None, &[vec![(a.clone(), b)]]);
    }
}

#[test]
fn a_file_without_row_groups_is_the_stock_writers() {
    for codec in [Compression::Zstd, Compression::None] {
        let stock = ArrowWriter::try_new(Vec::new(), schema(), Some(properties(codec))).unwrap();
        let stock = stock.into_inner().unwrap();
        assert_eq!(direct_file(properties(codec), codec, &[]), stock);
        let (batches, meta) = read(direct_file(properties(codec), codec, &[]));
        assert!(batches.is_empty());
        assert_eq!(meta.file_metadata().num_rows(), 0);
    }
}

#[test]
fn chunks_that_do_not_fit_the_schema_are_refused() {
    let codec = Compression::Zstd;
    let mut out = Vec::new();
    let mut file = ChunkFileWriter::new(&mut out, &schema(), properties(codec)).unwrap();
    let descrs = leaves(&file);
    let page = (vec![1.0, 2.0, 3.0], vec![f64::NAN, 5.0, 6.0]);
    // One chunk for two columns.
    let mut one = chunks(codec, &descrs, std::slice::from_ref(&page));
    one.pop();
    let e = file.append_row_group(one).unwrap_err().to_string();
    assert!(e.contains("1 column chunks for 2 columns"), "{e}");
    // The columns swapped.
    let mut swapped = chunks(codec, &descrs, std::slice::from_ref(&page));
    swapped.reverse();
    let e = file.append_row_group(swapped).unwrap_err().to_string();
    assert!(e.contains("column chunk 0 is not of column \"a\""), "{e}");
    // Columns of different lengths.
    let mut uneven = chunks(codec, &descrs, std::slice::from_ref(&page));
    let longer = (vec![1.0; 4], vec![2.0; 4]);
    uneven[1] = chunks(codec, &descrs, &[longer]).pop().unwrap();
    let e = file.append_row_group(uneven).unwrap_err().to_string();
    assert!(e.contains("column chunk 1 has 4 rows, not 3"), "{e}");
}

#[test]
fn sorting_columns_metadata_and_a_disabled_offset_index_are_the_stock_writers() {
    let codec = Compression::Zstd;
    let props = || {
        let mut b = WriterProperties::builder()
            .set_compression(encode::parquet_codec(codec))
            .set_sorting_columns(Some(vec![SortingColumn {
                column_idx: 0,
                descending: false,
                nulls_first: true,
            }]))
            .set_offset_index_disabled(true)
            .set_key_value_metadata(Some(vec![KeyValue::new("k".into(), "v".to_owned())]));
        for c in ["a", "b"] {
            b = b.set_column_encoding(ColumnPath::from(c), Encoding::BYTE_STREAM_SPLIT);
        }
        b.build()
    };
    let page = |x: f64| (vec![x, x + 1.0, x + 2.0], vec![x, f64::NAN, -x]);
    let groups = [vec![page(1.0), page(5.0)], vec![page(-3.0)]];
    let direct = direct_file(props(), codec, &groups);
    assert!(direct == spliced_file(props(), codec, &groups));
    let meta = read_meta(direct);
    let rg = meta.row_group(0);
    assert_eq!(rg.sorting_columns().map(|s| s.len()), Some(1));
    let kv = meta.file_metadata().key_value_metadata().unwrap();
    assert!(
        kv.iter()
            .any(|e| e.key == "k" && e.value.as_deref() == Some("v"))
    );
    assert!(kv.iter().any(|e| e.key == "ARROW:schema"));
    // No offset index written, though the chunks came with one.
    assert!(rg.column(0).offset_index_offset().is_none());
}

/// The metadata of `bytes`, page index not required.
fn read_meta(bytes: Vec<u8>) -> ParquetMetaData {
    let builder = ParquetRecordBatchReaderBuilder::try_new(Bytes::from(bytes)).unwrap();
    builder.metadata().as_ref().clone()
}

/// A writer that takes `left` bytes, then fails.
struct FailAfter {
    left: usize,
}

impl std::io::Write for FailAfter {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        if self.left == 0 {
            return Err(std::io::Error::other("device full"));
        }
        let n = buf.len().min(self.left);
        self.left -= n;
        Ok(n)
    }

    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}

#[test]
fn a_write_error_anywhere_is_returned() {
    let codec = Compression::Zstd;
    let groups = [vec![(vec![1.0; 500], vec![2.0; 500])]];
    let whole = direct_file(properties(codec), codec, &groups).len();
    // Failing in the pages, in the page index and in the footer's last bytes
    // (which reach the output only when the metadata writer drops its buffer).
    for left in [0, 100, whole / 2, whole - 10, whole - 1] {
        let mut out = FailAfter { left };
        let result = (|| {
            let mut file = ChunkFileWriter::new(&mut out, &schema(), properties(codec))?;
            let descrs = leaves(&file);
            file.append_row_group(chunks(codec, &descrs, &groups[0]))?;
            file.finish()
        })();
        let e = result
            .expect_err(&format!("a failed write at {left} of {whole}"))
            .to_string();
        assert!(e.contains("device full"), "{left}: {e}");
    }
    // With room for every byte, it succeeds.
    let mut out = FailAfter { left: whole };
    let mut file = ChunkFileWriter::new(&mut out, &schema(), properties(codec)).unwrap();
    let descrs = leaves(&file);
    file.append_row_group(chunks(codec, &descrs, &groups[0]))
        .unwrap();
    file.finish().unwrap();
}
