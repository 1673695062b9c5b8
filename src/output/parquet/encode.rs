//! Direct Parquet encoding of the columns whose structure the sweep knows.
//!
//! Most columns of a sweep are not arbitrary data: the parameters and the
//! `system` metrics are constant along the wf axis (runs of `nw` equal rows),
//! `point` counts up by one, and `wf` cycles through its axis. A general
//! encoder pays per row to rediscover that (hashing every value into a
//! dictionary, scanning for min/max); here each such column chunk is written
//! in time proportional to its number of runs:
//!
//! - run columns: a dictionary page of the distinct run values, and one data
//!   page of RLE runs of dictionary indices (and RLE definition levels for
//!   nullable columns, where NaN marks null);
//! - `point`: `DELTA_BINARY_PACKED` with every delta 1 (a few bytes per 128 rows);
//! - `wf`: a dictionary page of the axis values used, and bit-packed indices.
//!
//! The result is standard Parquet (the encodings every reader implements),
//! written into the row group by [`crate::output::parquet::file::ChunkFileWriter`] beside the
//! per-row float pages of [`crate::output::parquet::pages`].

use std::cell::RefCell;
use std::collections::HashMap;
use std::hash::{BuildHasherDefault, Hasher};

use bytes::Bytes;
use parquet::basic::{Compression as Codec, Encoding, PageType};
use parquet::column::page::{CompressedPage, Page, PageWriteSpec};
use parquet::column::writer::ColumnCloseResult;
use parquet::file::metadata::{ColumnChunkMetaData, OffsetIndexBuilder};
use parquet::file::page_index::column_index::ColumnIndexMetaData;
use parquet::file::page_index::offset_index::OffsetIndexMetaData;
use parquet::file::statistics::{Statistics, ValueStatistics};
use parquet::file::writer::TrackedWrite;
use parquet::schema::types::ColumnDescPtr;

use crate::table::Compression;

/// The zstd level of every compressed page (the peers' level too).
pub const ZSTD_LEVEL: i32 = 1;

/// An encoded column chunk, ready to be appended to a row group.
pub struct EncodedChunk {
    /// The chunk's pages, dictionary first.
    pub bytes: ChunkBytes,
    /// Its metadata, with offsets relative to `bytes`.
    pub close: ColumnCloseResult,
}

/// What a column chunk's metadata records of its pages.
pub(crate) struct ChunkSummary {
    /// Rows (levels) in the chunk.
    pub rows: u64,
    /// The encodings of its pages and levels, as the metadata lists them.
    pub encodings: Vec<Encoding>,
    /// Chunk statistics.
    pub statistics: Statistics,
    /// Bytes of all pages, headers included.
    pub compressed: u64,
    /// The same with every body uncompressed.
    pub uncompressed: u64,
    /// Offset of the first data page, relative to the chunk's first page.
    pub data_page_offset: u64,
    /// Offset of the dictionary page, if there is one (it comes first).
    pub dictionary_page_offset: Option<u64>,
    /// The page index's column index, when the chunk has one.
    pub column_index: Option<ColumnIndexMetaData>,
    /// The page index's offset index (every chunk has one, as from the stock
    /// writer, so that readers requiring it accept the file).
    pub offset_index: OffsetIndexMetaData,
}

impl EncodedChunk {
    /// The chunk of `bytes` (pages of column `descr`, compressed with `codec`)
    /// with the metadata the parquet crate's column writer records when it
    /// closes a chunk (`ColumnCloseResult`), built from `summary`: the one
    /// place the metadata of both kinds of chunk is assembled. No bloom filter.
    ///
    /// The crate's `GenericColumnWriter` takes values only: the methods that
    /// would let it take pages encoded elsewhere and close the chunk
    /// (`write_dictionary_page`, `write_data_page`, `build_column_metadata`)
    /// are private.
    pub(crate) fn new(
        descr: ColumnDescPtr,
        codec: Compression,
        bytes: ChunkBytes,
        summary: ChunkSummary,
    ) -> EncodedChunk {
        let ChunkSummary {
            rows,
            encodings,
            statistics,
            compressed,
            uncompressed,
            data_page_offset,
            dictionary_page_offset,
            column_index,
            offset_index,
        } = summary;
        let metadata = ColumnChunkMetaData::builder(descr)
            .set_compression(parquet_codec(codec))
            .set_encodings(encodings)
            .set_num_values(rows as i64)
            .set_total_compressed_size(compressed as i64)
            .set_total_uncompressed_size(uncompressed as i64)
            .set_data_page_offset(data_page_offset as i64)
            .set_dictionary_page_offset(dictionary_page_offset.map(|d| d as i64))
            .set_statistics(statistics)
            .build()
            .expect("complete column metadata");
        EncodedChunk {
            bytes,
            close: ColumnCloseResult {
                bytes_written: compressed,
                rows_written: rows,
                metadata,
                bloom_filter: None,
                column_index,
                offset_index: Some(offset_index),
            },
        }
    }
}

/// A column chunk's bytes as the sequence of buffers it was encoded in (one
/// per page), written out one after the other without being concatenated.
#[derive(Clone, Debug, Default)]
pub struct ChunkBytes {
    parts: Vec<Bytes>,
}

impl ChunkBytes {
    /// The concatenation of `parts`.
    pub fn new(parts: Vec<Bytes>) -> Self {
        ChunkBytes { parts }
    }

    /// The buffers, in order.
    pub fn parts(&self) -> &[Bytes] {
        &self.parts
    }

    /// Bytes in all.
    pub fn len(&self) -> u64 {
        self.parts.iter().map(|p| p.len() as u64).sum()
    }
}

/// Appends `v` as an unsigned LEB128 varint.
fn varint(out: &mut Vec<u8>, mut v: u64) {
    while v >= 0x80 {
        out.push((v as u8) | 0x80);
        v >>= 7;
    }
    out.push(v as u8);
}

/// Appends `v` zigzag-encoded as a varint.
fn zigzag(out: &mut Vec<u8>, v: i64) {
    varint(out, ((v << 1) ^ (v >> 63)) as u64);
}

/// Bits needed to store values up to `max`, at least 1.
pub fn bit_width(max: u64) -> u8 {
    (64 - max.leading_zeros()).max(1) as u8
}

/// Greatest common divisor.
fn gcd(a: u64, b: u64) -> u64 {
    if b == 0 { a } else { gcd(b, a % b) }
}

/// Appends `values` packed at `width` bits each, least significant bit first,
/// the last group of 8 values zero-padded.
fn pack_bits(out: &mut Vec<u8>, values: &[u32], width: u8) {
    let width = u32::from(width);
    let (mut acc, mut bits) = (0u64, 0u32);
    for &v in values {
        acc |= u64::from(v) << bits;
        bits += width;
        while bits >= 8 {
            out.push(acc as u8);
            acc >>= 8;
            bits -= 8;
        }
    }
    let padded_bits = (values.len().div_ceil(8) * 8 - values.len()) as u32 * width + bits;
    for _ in 0..padded_bits.div_ceil(8) {
        out.push(acc as u8);
        acc >>= 8;
    }
}

/// Parquet's RLE / bit-packing hybrid encoding, without a length prefix.
#[derive(Debug)]
pub struct Hybrid {
    width: u8,
    out: Vec<u8>,
    // A pending RLE run, merged with the next run of the same value.
    run: Option<(u32, u64)>,
}

impl Hybrid {
    /// An encoder for values of `width` bits.
    pub fn new(width: u8) -> Self {
        Hybrid {
            width,
            out: Vec::new(),
            run: None,
        }
    }

    /// Appends `count` copies of `value`.
    pub fn run(&mut self, value: u32, count: u64) {
        match &mut self.run {
            Some((v, n)) if *v == value => *n += count,
            _ => {
                self.flush_run();
                self.run = Some((value, count));
            }
        }
    }

    fn flush_run(&mut self) {
        if let Some((value, count)) = self.run.take() {
            if count == 0 {
                return;
            }
            varint(&mut self.out, count << 1);
            let bytes = self.width.div_ceil(8) as usize;
            self.out.extend_from_slice(&value.to_le_bytes()[..bytes]);
        }
    }

    /// Appends `values` as one bit-packed run. Only the last run of a page may
    /// hold a number of values that is not a multiple of 8 (it is zero-padded).
    pub fn bit_packed(&mut self, values: &[u32]) {
        self.flush_run();
        let groups = values.len().div_ceil(8) as u64;
        varint(&mut self.out, (groups << 1) | 1);
        pack_bits(&mut self.out, values, self.width);
    }

    /// Appends `values` as the stock encoder does: runs of 8 or more equal
    /// values (and a shorter run that ends the values) as RLE runs, the rest
    /// bit-packed in groups of 8. Only the last call for a page may end in a
    /// bit-packed run whose length is not a multiple of 8.
    pub fn values(&mut self, values: &[u32]) {
        let n = values.len();
        let run_end = |i: usize| {
            let v = values[i];
            i + values[i..].iter().take_while(|&&x| x == v).count()
        };
        // `j` is the end of the run that starts at `i`.
        let (mut i, mut j) = (0, if n > 0 { run_end(0) } else { 0 });
        while i < n {
            if j - i >= 8 || j == n {
                self.run(values[i], (j - i) as u64);
                i = j;
                if i < n {
                    j = run_end(i);
                }
                continue;
            }
            // Bit-pack whole groups until one starts a long run (or the end).
            let start = i;
            loop {
                i = (i + 8).min(n);
                if i == n {
                    break;
                }
                j = run_end(i);
                if j - i >= 8 {
                    break;
                }
            }
            self.bit_packed(&values[start..i]);
        }
    }

    /// Appends the `count` values `0, 1, …, period − 1, 0, 1, …` as one
    /// bit-packed run: one cycle of `lcm(period, 8)` values is packed (a whole
    /// number of bytes) and repeated, then the rest is packed.
    pub fn bit_packed_cyclic(&mut self, period: u64, count: u64) {
        let cycle = period / gcd(period, 8) * 8;
        if cycle >= count {
            let values: Vec<u32> = (0..count).map(|i| (i % period) as u32).collect();
            return self.bit_packed(&values);
        }
        self.flush_run();
        varint(&mut self.out, (count.div_ceil(8) << 1) | 1);
        let values: Vec<u32> = (0..cycle).map(|i| (i % period) as u32).collect();
        let mut packed = Vec::new();
        pack_bits(&mut packed, &values, self.width);
        for _ in 0..count / cycle {
            self.out.extend_from_slice(&packed);
        }
        pack_bits(
            &mut self.out,
            &values[..(count % cycle) as usize],
            self.width,
        );
    }

    /// The encoded bytes.
    pub fn finish(mut self) -> Vec<u8> {
        self.flush_run();
        self.out
    }
}

thread_local! {
    /// The thread's zstd context for [`compress`], made once: a context
    /// allocates and clears its tables when created.
    static ZSTD: RefCell<Option<zstd::bulk::Compressor<'static>>> = const { RefCell::new(None) };
}

/// Compresses page bodies with the output's codec. (The parquet crate's own
/// codecs, `parquet::compression::create_codec`, are public only with its
/// unstable `experimental` feature.)
pub(crate) fn compress(codec: Compression, raw: &[u8]) -> Vec<u8> {
    match codec {
        Compression::Zstd => ZSTD.with(|z| {
            z.borrow_mut()
                .get_or_insert_with(|| {
                    zstd::bulk::Compressor::new(ZSTD_LEVEL).expect("zstd level is valid")
                })
                .compress(raw)
                .expect("in-memory zstd cannot fail")
        }),
        Compression::Snappy => snap::raw::Encoder::new()
            .compress_vec(raw)
            .expect("in-memory snappy cannot fail"),
        Compression::Lz4 => lz4_flex::block::compress(raw),
        Compression::None => raw.to_vec(),
    }
}

/// The Parquet codec recorded in the metadata for `codec`.
pub fn parquet_codec(codec: Compression) -> Codec {
    match codec {
        Compression::Zstd => {
            Codec::ZSTD(parquet::basic::ZstdLevel::try_new(ZSTD_LEVEL).expect("a valid zstd level"))
        }
        Compression::Snappy => Codec::SNAPPY,
        Compression::Lz4 => Codec::LZ4_RAW,
        Compression::None => Codec::UNCOMPRESSED,
    }
}

/// Writes pages into memory and assembles the chunk's metadata.
struct ChunkBuilder {
    descr: ColumnDescPtr,
    codec: Compression,
    out: TrackedWrite<Vec<u8>>,
    pages: Vec<PageWriteSpec>,
}

impl ChunkBuilder {
    fn new(descr: ColumnDescPtr, codec: Compression) -> Self {
        ChunkBuilder {
            descr,
            codec,
            out: TrackedWrite::new(Vec::new()),
            pages: Vec::new(),
        }
    }

    /// Appends the page, its header with the body's CRC-32.
    fn write(&mut self, page: impl FnOnce(Bytes) -> Page, raw: &[u8]) {
        let buf = Bytes::from(compress(self.codec, raw));
        let page = CompressedPage::new(page(buf), raw.len());
        let spec = super::checksum::write_page(&mut self.out, page);
        self.pages.push(spec);
    }

    fn dictionary(&mut self, plain: &[u8], num_values: u32) {
        self.write(
            |buf| Page::DictionaryPage {
                buf,
                num_values,
                encoding: Encoding::PLAIN,
                is_sorted: false,
            },
            plain,
        );
    }

    fn data(&mut self, raw: &[u8], num_values: u32, encoding: Encoding) {
        self.write(
            |buf| Page::DataPage {
                buf,
                num_values,
                encoding,
                def_level_encoding: Encoding::RLE,
                rep_level_encoding: Encoding::RLE,
                statistics: None,
            },
            raw,
        );
    }

    fn finish(self, rows: u64, encodings: Vec<Encoding>, statistics: Statistics) -> EncodedChunk {
        let bytes = Bytes::from(self.out.into_inner().expect("memory flush cannot fail"));
        let dictionary = self
            .pages
            .iter()
            .find(|p| p.page_type == PageType::DICTIONARY_PAGE);
        let data = self
            .pages
            .iter()
            .find(|p| p.page_type == PageType::DATA_PAGE)
            .expect("every chunk has a data page");
        let compressed: u64 = self.pages.iter().map(|p| p.bytes_written).sum();
        let uncompressed: usize = self
            .pages
            .iter()
            .map(|p| p.uncompressed_size + (p.bytes_written as usize - p.compressed_size))
            .sum();
        // The one data page's location, so that readers requiring an offset
        // index for every column (as the stock writer always writes) accept it.
        let mut offsets = OffsetIndexBuilder::new();
        offsets.append_row_count(rows as i64);
        offsets.append_offset_and_size(data.offset as i64, data.bytes_written as i32);
        let summary = ChunkSummary {
            rows,
            encodings,
            statistics,
            compressed,
            uncompressed: uncompressed as u64,
            data_page_offset: data.offset,
            dictionary_page_offset: dictionary.map(|d| d.offset),
            column_index: None,
            offset_index: offsets.build(),
        };
        EncodedChunk::new(
            self.descr,
            self.codec,
            ChunkBytes::new(vec![bytes]),
            summary,
        )
    }
}

/// Float statistics as the stock writer makes them for the file's
/// IEEE 754 total column order: exact min and max of the non-null values
/// (`min`/`max` are folded with [`total_min`]/[`total_max`], so -0.0 and +0.0
/// stay distinct), a NaN count of 0 (NaN is null here) except in an all-null
/// chunk, which has none, and the deprecated fields only where the column's
/// sort order is signed.
pub(crate) fn float_statistics(
    descr: &ColumnDescPtr,
    min: f64,
    max: f64,
    nulls: u64,
) -> Statistics {
    let (min, max, nans) = if min.total_cmp(&max).is_le() {
        (Some(min), Some(max), Some(0))
    } else {
        (None, None, None) // all null
    };
    ValueStatistics::<f64>::new(min, max, None, Some(nulls), false)
        .with_nan_count(nans)
        .with_backwards_compatible_min_max(descr.sort_order().is_signed())
        .into()
}

/// The smaller of two floats in IEEE 754 total order (-0.0 < +0.0).
fn total_min(a: f64, b: f64) -> f64 {
    if b.total_cmp(&a).is_lt() { b } else { a }
}

/// The larger of two floats in IEEE 754 total order.
fn total_max(a: f64, b: f64) -> f64 {
    if b.total_cmp(&a).is_gt() { b } else { a }
}

/// The hasher of the dictionaries of float bit patterns: a 64 × 64 → 128-bit
/// multiply folded to 64 bits, which spreads every input bit over the low
/// bits that pick the bucket (round values, whose low mantissa bits are zero,
/// included). The keys are values of the sweep, not input an attacker chooses.
#[derive(Default)]
struct BitsHasher(u64);

impl Hasher for BitsHasher {
    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.write_u64(u64::from(b));
        }
    }

    fn write_u64(&mut self, x: u64) {
        let p = u128::from(self.0 ^ x) * 0x9e37_79b9_7f4a_7c15;
        self.0 = (p as u64) ^ ((p >> 64) as u64);
    }

    fn finish(&self) -> u64 {
        self.0
    }
}

/// A float column that is constant over runs of rows: `values[i]` repeated
/// `lens[i]` times. With `nullable`, NaN values are nulls. With `dedupe`,
/// the dictionary holds each distinct value once; without, each run's value
/// (for values that seldom repeat, where looking costs more than it saves).
pub fn encode_float_runs(
    descr: ColumnDescPtr,
    codec: Compression,
    values: &[f64],
    lens: &[u64],
    nullable: bool,
    dedupe: bool,
) -> EncodedChunk {
    let rows: u64 = lens.iter().sum();
    let mut index: HashMap<u64, u32, BuildHasherDefault<BitsHasher>> = HashMap::default();
    let mut dict = Vec::new();
    let mut codes = Vec::with_capacity(values.len());
    let mut entries = 0u32;
    let (mut min, mut max, mut nulls) = (f64::INFINITY, f64::NEG_INFINITY, 0u64);
    for (&v, &n) in values.iter().zip(lens) {
        if nullable && v.is_nan() {
            nulls += n;
            codes.push(None);
            continue;
        }
        min = total_min(min, v);
        max = total_max(max, v);
        let next = entries;
        let code = if dedupe {
            *index.entry(v.to_bits()).or_insert_with(|| {
                dict.extend_from_slice(&v.to_le_bytes());
                next
            })
        } else {
            dict.extend_from_slice(&v.to_le_bytes());
            next
        };
        entries += u32::from(code == next);
        codes.push(Some(code));
    }
    let mut page = Vec::new();
    if nullable {
        let mut levels = Hybrid::new(1);
        for (c, &n) in codes.iter().zip(lens) {
            levels.run(u32::from(c.is_some()), n);
        }
        let levels = levels.finish();
        page.extend_from_slice(&(levels.len() as u32).to_le_bytes());
        page.extend_from_slice(&levels);
    }
    let width = bit_width(entries.saturating_sub(1).into());
    page.push(width);
    let mut indices = Hybrid::new(width);
    for (c, &n) in codes.iter().zip(lens) {
        if let Some(c) = c {
            indices.run(*c, n);
        }
    }
    page.extend_from_slice(&indices.finish());

    let statistics = float_statistics(&descr, min, max, nulls);
    let mut b = ChunkBuilder::new(descr, codec);
    b.dictionary(&dict, entries);
    b.data(&page, rows as u32, Encoding::RLE_DICTIONARY);
    let encodings = vec![Encoding::PLAIN, Encoding::RLE, Encoding::RLE_DICTIONARY];
    b.finish(rows, encodings, statistics)
}

/// A string column constant over runs, whose values are codes into `names`:
/// the dictionary page is `names` itself.
pub fn encode_category_runs(
    descr: ColumnDescPtr,
    codec: Compression,
    names: &[&str],
    codes: &[i8],
    lens: &[u64],
) -> EncodedChunk {
    let rows: u64 = lens.iter().sum();
    let mut dict = Vec::new();
    for n in names {
        dict.extend_from_slice(&(n.len() as u32).to_le_bytes());
        dict.extend_from_slice(n.as_bytes());
    }
    let width = bit_width(names.len().saturating_sub(1) as u64);
    let mut indices = Hybrid::new(width);
    for (&c, &n) in codes.iter().zip(lens) {
        indices.run(c as u32, n);
    }
    let mut page = vec![width];
    page.extend_from_slice(&indices.finish());
    let used = |pick: fn(&str, &str) -> bool| {
        codes
            .iter()
            .map(|&c| names[c as usize])
            .reduce(|a, b| if pick(a, b) { a } else { b })
            .map(|s| s.as_bytes().to_vec().into())
    };
    let statistics: Statistics = ValueStatistics::<parquet::data_type::ByteArray>::new(
        used(|a, b| a <= b),
        used(|a, b| a >= b),
        None,
        Some(0),
        false,
    )
    .with_backwards_compatible_min_max(true)
    .into();
    let mut b = ChunkBuilder::new(descr, codec);
    b.dictionary(&dict, names.len() as u32);
    b.data(&page, rows as u32, Encoding::RLE_DICTIONARY);
    b.finish(
        rows,
        vec![Encoding::PLAIN, Encoding::RLE, Encoding::RLE_DICTIONARY],
        statistics,
    )
}

/// The `point` column `start, start + 1, …` of `rows` rows, as
/// `DELTA_BINARY_PACKED`: blocks of 128 values, every delta 1, so each block is
/// a min-delta and four zero bit widths.
pub fn encode_points(
    descr: ColumnDescPtr,
    codec: Compression,
    start: u64,
    rows: u64,
) -> EncodedChunk {
    const BLOCK: u64 = 128;
    const MINIBLOCKS: u64 = 4;
    let mut page = Vec::new();
    varint(&mut page, BLOCK);
    varint(&mut page, MINIBLOCKS);
    varint(&mut page, rows);
    zigzag(&mut page, start as i64);
    let deltas = rows.saturating_sub(1);
    for _ in 0..deltas.div_ceil(BLOCK) {
        zigzag(&mut page, 1); // min delta
        page.extend_from_slice(&[0; MINIBLOCKS as usize]); // all residuals are 0 bits wide
    }
    let last = start + rows.saturating_sub(1);
    delta_chunk(descr, codec, &page, rows, Some((start, last)))
}

/// The column chunk of one `DELTA_BINARY_PACKED` page of `rows` uint64
/// values, with their range as its statistics.
fn delta_chunk(
    descr: ColumnDescPtr,
    codec: Compression,
    page: &[u8],
    rows: u64,
    range: Option<(u64, u64)>,
) -> EncodedChunk {
    let (min, max) = (range.map(|r| r.0 as i64), range.map(|r| r.1 as i64));
    let statistics: Statistics = ValueStatistics::<i64>::new(min, max, None, Some(0), false)
        .with_backwards_compatible_min_max(false)
        .into();
    let mut b = ChunkBuilder::new(descr, codec);
    b.data(page, rows as u32, Encoding::DELTA_BINARY_PACKED);
    b.finish(
        rows,
        vec![Encoding::DELTA_BINARY_PACKED, Encoding::RLE],
        statistics,
    )
}

/// A uint64 column constant along runs: `values[r]` for the `lens[r]` rows
/// of run `r` (the `sample` column of a design), as `DELTA_BINARY_PACKED`:
/// within a run the deltas are 0, so a miniblock of one run packs to no
/// bits at all.
pub fn encode_u64_runs(
    descr: ColumnDescPtr,
    codec: Compression,
    values: &[u64],
    lens: &[u64],
) -> EncodedChunk {
    const BLOCK: usize = 128;
    const MINIBLOCKS: usize = 4;
    const PER_MINIBLOCK: usize = BLOCK / MINIBLOCKS;
    let rows: u64 = lens.iter().sum();
    let mut rows_iter = values
        .iter()
        .zip(lens)
        .flat_map(|(&v, &n)| std::iter::repeat_n(v as i64, n as usize));
    let mut page = Vec::new();
    varint(&mut page, BLOCK as u64);
    varint(&mut page, MINIBLOCKS as u64);
    varint(&mut page, rows);
    let (mut min, mut max) = (u64::MAX, 0u64);
    for &v in values {
        (min, max) = (min.min(v), max.max(v));
    }
    if let Some(first) = rows_iter.next() {
        zigzag(&mut page, first);
        let mut prev = first;
        let mut deltas = [0i64; BLOCK];
        loop {
            let mut k = 0;
            for v in rows_iter.by_ref().take(BLOCK) {
                deltas[k] = v.wrapping_sub(prev);
                prev = v;
                k += 1;
            }
            if k == 0 {
                break;
            }
            let least = *deltas[..k].iter().min().expect("k > 0");
            zigzag(&mut page, least);
            let mut widths = [0u8; MINIBLOCKS];
            for (m, w) in widths.iter_mut().enumerate() {
                let part = &deltas[(m * PER_MINIBLOCK).min(k)..((m + 1) * PER_MINIBLOCK).min(k)];
                let top = part.iter().map(|d| d.wrapping_sub(least) as u64).max();
                *w = top.map_or(0, |t| (64 - t.leading_zeros()) as u8);
            }
            page.extend_from_slice(&widths);
            for (m, &w) in widths.iter().enumerate() {
                if m * PER_MINIBLOCK >= k {
                    break;
                }
                // LSB first, padded with zeros to a whole miniblock.
                let (mut acc, mut bits) = (0u128, 0u32);
                let part = &deltas[m * PER_MINIBLOCK..(m + 1) * PER_MINIBLOCK];
                for (i, d) in (m * PER_MINIBLOCK..).zip(part) {
                    let r = if i < k {
                        d.wrapping_sub(least) as u64
                    } else {
                        0
                    };
                    acc |= u128::from(r) << bits;
                    bits += u32::from(w);
                    while bits >= 8 {
                        page.push(acc as u8);
                        acc >>= 8;
                        bits -= 8;
                    }
                }
            }
            if k < BLOCK {
                break;
            }
        }
    }
    delta_chunk(descr, codec, &page, rows, (rows > 0).then_some((min, max)))
}

/// The fastest axis `axis` for the points `start..start + rows`: row `p` holds
/// `axis[p % axis.len()]`. The dictionary holds the axis values used, in order
/// of first use; the indices are bit-packed.
pub fn encode_cyclic(
    descr: ColumnDescPtr,
    codec: Compression,
    axis: &[f64],
    start: u64,
    rows: u64,
) -> EncodedChunk {
    let nw = axis.len() as u64;
    let j0 = start % nw;
    let used = rows.min(nw);
    // Dictionary slot s holds axis index (j0 + s) mod nw (the order of
    // first use), so row i of the chunk has slot i mod nw.
    let mut dict = Vec::with_capacity(used as usize * 8);
    let (mut min, mut max) = (f64::INFINITY, f64::NEG_INFINITY);
    for s in 0..used {
        let v = axis[((j0 + s) % nw) as usize];
        dict.extend_from_slice(&v.to_le_bytes());
        min = total_min(min, v);
        max = total_max(max, v);
    }
    let width = bit_width(used - 1);
    let mut page = vec![width];
    let mut indices = Hybrid::new(width);
    if used == 1 {
        indices.run(0, rows);
    } else {
        indices.bit_packed_cyclic(nw, rows);
    }
    page.extend_from_slice(&indices.finish());
    let statistics = float_statistics(&descr, min, max, 0);
    let mut b = ChunkBuilder::new(descr, codec);
    b.dictionary(&dict, used as u32);
    b.data(&page, rows as u32, Encoding::RLE_DICTIONARY);
    let encodings = vec![Encoding::PLAIN, Encoding::RLE, Encoding::RLE_DICTIONARY];
    b.finish(rows, encodings, statistics)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_values_spread_over_the_low_hash_bits() {
        // Integers, quarters and tenths: the low 10 bits of their hashes (a
        // table of 1024 buckets) take most of the 1024 values, as random
        // placement would (about 632 of 1024 for 1024 keys).
        let low_bits = |keys: &[f64]| {
            let mut seen = std::collections::HashSet::new();
            for k in keys {
                let mut h = BitsHasher::default();
                h.write_u64(k.to_bits());
                seen.insert(h.finish() & 1023);
            }
            seen.len()
        };
        for scale in [1.0, 0.25, 0.1, 1e6] {
            let keys: Vec<f64> = (0..1024).map(|i| i as f64 * scale).collect();
            let n = low_bits(&keys);
            assert!(n > 550, "{n} of 1024 buckets for steps of {scale}");
        }
    }

    #[test]
    fn varints_and_zigzag() {
        let mut v = Vec::new();
        varint(&mut v, 300);
        assert_eq!(v, [0xac, 0x02]);
        v.clear();
        zigzag(&mut v, -1);
        zigzag(&mut v, 1);
        assert_eq!(v, [1, 2]);
    }

    #[test]
    fn hybrid_runs_merge_and_bit_packing_pads() {
        let mut h = Hybrid::new(3);
        h.run(5, 10);
        h.run(5, 2);
        h.run(1, 1);
        // One merged run of 12 fives, then a run of 1 one.
        assert_eq!(h.finish(), [24, 5, 2, 1]);
        let mut h = Hybrid::new(3);
        h.bit_packed(&[0, 1, 2, 3, 4, 5, 6, 7]);
        // The Parquet spec's example: 1 group, values 0..7 in 3 bits.
        assert_eq!(h.finish(), [3, 0b1000_1000, 0b1100_0110, 0b1111_1010]);
        let mut h = Hybrid::new(1);
        h.bit_packed(&[1, 1, 1]);
        assert_eq!(h.finish(), [3, 0b0000_0111]);
    }

    /// Decodes `n` values of the hybrid encoding (the reader's side).
    fn decode_hybrid(bytes: &[u8], width: u8, n: usize) -> Vec<u32> {
        let mut out = Vec::new();
        let mut pos = 0;
        while out.len() < n {
            let mut header = 0u64;
            let mut shift = 0;
            loop {
                let b = bytes[pos];
                pos += 1;
                header |= u64::from(b & 0x7f) << shift;
                shift += 7;
                if b < 0x80 {
                    break;
                }
            }
            if header & 1 == 0 {
                let bytes_per = width.div_ceil(8) as usize;
                let mut v = [0u8; 4];
                v[..bytes_per].copy_from_slice(&bytes[pos..pos + bytes_per]);
                pos += bytes_per;
                out.extend(std::iter::repeat_n(
                    u32::from_le_bytes(v),
                    (header >> 1) as usize,
                ));
            } else {
                let count = (header >> 1) as usize * 8;
                let (mut acc, mut bits) = (0u64, 0u32);
                for _ in 0..count {
                    while bits < u32::from(width) {
                        acc |= u64::from(bytes[pos]) << bits;
                        pos += 1;
                        bits += 8;
                    }
                    out.push((acc & ((1 << width) - 1)) as u32);
                    acc >>= width;
                    bits -= u32::from(width);
                }
            }
        }
        assert_eq!(pos, bytes.len(), "no bytes left over");
        out.truncate(n);
        out
    }

    #[test]
    fn hybrid_values_round_trip_and_bit_pack_short_runs() {
        // Alternating levels: one bit-packed run, 1 bit per value.
        let alternating: Vec<u32> = (0..64).map(|i| i % 2).collect();
        let mut h = Hybrid::new(1);
        h.values(&alternating);
        let bytes = h.finish();
        assert_eq!(
            bytes,
            [(8 << 1) | 1, 0xaa, 0xaa, 0xaa, 0xaa, 0xaa, 0xaa, 0xaa, 0xaa]
        );
        // Seeded random sequences of runs of every length, for widths 1 and 3.
        let mut state = 0x2545_f491_4f6c_dd1du64;
        let mut next = |m: u64| {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            state % m
        };
        for case in 0..300 {
            let width = if case % 2 == 0 { 1 } else { 3 };
            let mut values = Vec::new();
            let target = 1 + next(200) as usize;
            while values.len() < target {
                let v = next(1 << width) as u32;
                let len = if next(3) == 0 {
                    8 + next(20)
                } else {
                    1 + next(4)
                };
                values.extend(std::iter::repeat_n(v, len as usize));
            }
            let mut h = Hybrid::new(width);
            h.values(&values);
            let bytes = h.finish();
            assert_eq!(
                decode_hybrid(&bytes, width, values.len()),
                values,
                "case {case}"
            );
        }
        // A short run is bit-packed up to the group boundary, where the long
        // run that follows becomes an RLE run.
        let mut h = Hybrid::new(1);
        h.values(&[[1; 3].as_slice(), &[0; 16]].concat());
        assert_eq!(h.finish(), [3, 0b0000_0111, 11 << 1, 0]);
    }

    #[test]
    fn cyclic_bit_packing_equals_packing_every_value() {
        for (period, count) in [
            (250u64, 10_000u64),
            (3, 8),
            (3, 25),
            (7, 1000),
            (8, 64),
            (1000, 999),
            (12, 97),
        ] {
            let width = bit_width(period - 1);
            let values: Vec<u32> = (0..count).map(|i| (i % period) as u32).collect();
            let mut plain = Hybrid::new(width);
            plain.bit_packed(&values);
            let mut cyclic = Hybrid::new(width);
            cyclic.bit_packed_cyclic(period, count);
            assert_eq!(
                cyclic.finish(),
                plain.finish(),
                "period {period}, {count} values"
            );
        }
    }

    #[test]
    fn bit_width_of_dictionary_indices() {
        assert_eq!(bit_width(0), 1);
        assert_eq!(bit_width(1), 1);
        assert_eq!(bit_width(2), 2);
        assert_eq!(bit_width(249), 8);
        assert_eq!(bit_width(256), 9);
    }
}
