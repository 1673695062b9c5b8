//! Per-row float columns as `BYTE_STREAM_SPLIT` (or, with `float_encoding =
//! "plain"`, `PLAIN`) data pages, encoded where the chunk was computed.
//!
//! Every per-row metric of a chunk becomes one data page: the values split
//! into their eight byte streams (so that zstd finds the shared sign and
//! exponent bytes), compressed, behind its page header. The worker that
//! computed the chunk encodes its pages while the values are still in cache;
//! the sink only collects the pages of a row group and writes the column
//! chunk's metadata, statistics and page index ([`FloatColumn::finish`]).
//!
//! Statistics are those of the stock writer for the file's IEEE 754 total
//! column order (exact min and max of the non-null values, -0.0 < +0.0, NaN
//! is null in nullable columns and never occurs in the others).

use std::cell::RefCell;

use bytes::Bytes;
use parquet::basic::{BoundaryOrder, Encoding, Type};
use parquet::column::page::{CompressedPage, Page, PageWriter};
use parquet::file::metadata::{ColumnIndexBuilder, OffsetIndexBuilder};
use parquet::file::writer::{SerializedPageWriter, TrackedWrite};
use parquet::schema::types::ColumnDescPtr;

use crate::output::parquet::encode::{self, ChunkBytes, ChunkSummary, EncodedChunk, Hybrid};
use crate::table::{Compression, FloatEncoding};

/// One encoded data page of a per-row float column.
#[derive(Clone, Debug)]
pub struct FloatPage {
    /// Page header.
    header: Bytes,
    /// Compressed body.
    body: Bytes,
    /// Page header and uncompressed body, in bytes.
    uncompressed: usize,
    /// Rows (levels) in the page.
    rows: u64,
    /// Null rows in the page.
    nulls: u64,
    /// Total-order keys ([`key`]) of the smallest and largest non-null value;
    /// `min > max` when every row is null.
    min: i64,
    max: i64,
    /// The page's encoding.
    encoding: Encoding,
}

/// The integer whose signed order is the IEEE 754 total order of `x`
/// (`f64::total_cmp`), so that min and max vectorize as integer operations.
fn key(x: f64) -> i64 {
    let b = x.to_bits() as i64;
    b ^ ((((b >> 63) as u64) >> 1) as i64)
}

/// The inverse of [`key`].
fn unkey(k: i64) -> f64 {
    f64::from_bits((k ^ ((((k >> 63) as u64) >> 1) as i64)) as u64)
}

/// Writes `values` as eight byte streams into `out` (`out.len() == 8 *
/// values.len()`: byte `j` of value `i` at `j * n + i`) and returns the
/// [`key`]s of the smallest and largest value (`i64::MAX, i64::MIN` when
/// there are none).
fn split_streams(values: &[f64], out: &mut [u8]) -> (i64, i64) {
    assert_eq!(out.len(), 8 * values.len());
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx512f")
        && std::arch::is_x86_feature_detected!("avx512bw")
        && std::arch::is_x86_feature_detected!("avx512vbmi")
    {
        // SAFETY: the CPU has the features the function is compiled for (just
        // detected), and `out` holds 8 bytes per value (asserted above, and
        // again inside).
        return unsafe { split_streams_avx512(values, out) };
    }
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the CPU has AVX2 (just detected), and `out` holds 8 bytes
        // per value (asserted above, and again inside).
        return unsafe { split_streams_avx2(values, out) };
    }
    split_streams_from(values, out, 0)
}

/// [`split_streams`] for the values from index `from` on, portably: one pass
/// per stream, a shift and a narrowing store, which the compiler vectorizes.
#[multiversion::multiversion(targets("x86_64+avx512f+avx512bw+avx512vl", "x86_64+avx2"))]
fn split_streams_from(values: &[f64], out: &mut [u8], from: usize) -> (i64, i64) {
    let n = values.len();
    let (mut lo, mut hi) = (i64::MAX, i64::MIN);
    for &v in &values[from..] {
        let k = key(v);
        lo = lo.min(k);
        hi = hi.max(k);
    }
    if n == 0 {
        return (lo, hi);
    }
    for (j, stream) in out.chunks_exact_mut(n).enumerate() {
        for (byte, v) in stream[from..].iter_mut().zip(&values[from..]) {
            *byte = (v.to_bits() >> (8 * j)) as u8;
        }
    }
    (lo, hi)
}

/// [`split_streams`] 64 values at a time with AVX-512: each register of 8
/// values has its bytes regrouped (`vpermb`) so that qword `j` holds byte `j`
/// of the 8 values; an 8 × 8 qword transpose of the 8 registers then gives
/// each stream 64 contiguous bytes. The input is read once.
///
/// # Safety
///
/// The CPU must have AVX-512 F, BW and VBMI (`is_x86_feature_detected!`).
/// The raw loads and stores rely on `out.len() == 8 * values.len()`, which
/// the function asserts (a panic, never an access out of bounds).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,avx512bw,avx512vbmi")]
unsafe fn split_streams_avx512(values: &[f64], out: &mut [u8]) -> (i64, i64) {
    use std::arch::x86_64::*;
    let n = values.len();
    assert_eq!(out.len(), 8 * n, "8 output bytes per value");
    let blocks = n / 64;
    // Output byte 8j + i takes input byte 8i + j.
    let regroup = _mm512_set_epi8(
        63, 55, 47, 39, 31, 23, 15, 7, 62, 54, 46, 38, 30, 22, 14, 6, 61, 53, 45, 37, 29, 21, 13,
        5, 60, 52, 44, 36, 28, 20, 12, 4, 59, 51, 43, 35, 27, 19, 11, 3, 58, 50, 42, 34, 26, 18,
        10, 2, 57, 49, 41, 33, 25, 17, 9, 1, 56, 48, 40, 32, 24, 16, 8, 0,
    );
    let pairs_lo = _mm512_set_epi64(13, 12, 5, 4, 9, 8, 1, 0);
    let pairs_hi = _mm512_set_epi64(15, 14, 7, 6, 11, 10, 3, 2);
    let halves_lo = _mm512_set_epi64(11, 10, 9, 8, 3, 2, 1, 0);
    let halves_hi = _mm512_set_epi64(15, 14, 13, 12, 7, 6, 5, 4);
    let (mut lo, mut hi) = (_mm512_set1_epi64(i64::MAX), _mm512_set1_epi64(i64::MIN));
    let src = values.as_ptr() as *const __m512i;
    let dst = out.as_mut_ptr();
    for b in 0..blocks {
        let mut m = [_mm512_setzero_si512(); 8];
        for (r, reg) in m.iter_mut().enumerate() {
            // SAFETY: an unaligned 64-byte load of values 64b + 8r ..= 64b +
            // 8r + 7, all below 64 * blocks <= n, so inside `values`.
            let x = unsafe { _mm512_loadu_si512(src.add(8 * b + r)) };
            let k = _mm512_xor_si512(x, _mm512_srli_epi64::<1>(_mm512_srai_epi64::<63>(x)));
            lo = _mm512_min_epi64(lo, k);
            hi = _mm512_max_epi64(hi, k);
            *reg = _mm512_permutexvar_epi8(regroup, x);
        }
        // m[r] qword c = byte c of values 64b + 8r .. +8. Transpose.
        let a: [__m512i; 8] = std::array::from_fn(|r| {
            let (even, odd) = (m[r & !1], m[r | 1]);
            if r % 2 == 0 {
                _mm512_unpacklo_epi64(even, odd)
            } else {
                _mm512_unpackhi_epi64(even, odd)
            }
        });
        let bq: [__m512i; 8] = std::array::from_fn(|r| {
            let (x, y) = (a[r & !2], a[r | 2]);
            let idx = if r & 2 == 0 { pairs_lo } else { pairs_hi };
            _mm512_permutex2var_epi64(x, idx, y)
        });
        for c in 0..8 {
            let (x, y) = (bq[c & 3], bq[(c & 3) | 4]);
            let idx = if c < 4 { halves_lo } else { halves_hi };
            let stream = _mm512_permutex2var_epi64(x, idx, y);
            // SAFETY: an unaligned 64-byte store to out[c n + 64b ..= c n +
            // 64b + 63]: stream c spans out[c n .. (c + 1) n] (c < 8 and
            // `out.len() == 8 n`, asserted) and 64b + 63 < 64 * blocks <= n.
            unsafe { _mm512_storeu_si512(dst.add(c * n + 64 * b) as *mut __m512i, stream) };
        }
    }
    let (tail_lo, tail_hi) = split_streams_from(values, out, 64 * blocks);
    (
        _mm512_reduce_min_epi64(lo).min(tail_lo),
        _mm512_reduce_max_epi64(hi).max(tail_hi),
    )
}

/// [`split_streams`] 32 values at a time with AVX2, reading each value once
/// and writing each stream in 32-byte stores.
///
/// The 8 registers of a block hold 4 values each, two per 128-bit lane. A
/// shuffle within each lane (`vpshufb`) pairs the lane's two values byte by
/// byte, so that 16-bit word j of a lane is byte j of both. Lane exchanges
/// (`vperm2i128`) then give register i the pairs of values 2i, 2i + 1 in its
/// low lane and of 16 + 2i, 16 + 2i + 1 in its high lane, and an 8 × 8
/// transpose of 16-bit words within the lanes (`vpunpck*`: words, dwords,
/// qwords) leaves register j holding byte j of the 32 values, in order. The
/// keys' min and max are folded into the same pass with 64-bit compares.
///
/// # Safety
///
/// The CPU must have AVX2 (`is_x86_feature_detected!`). The raw loads and
/// stores rely on `out.len() == 8 * values.len()`, which the function
/// asserts (a panic, never an access out of bounds).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn split_streams_avx2(values: &[f64], out: &mut [u8]) -> (i64, i64) {
    use std::arch::x86_64::*;
    let n = values.len();
    assert_eq!(out.len(), 8 * n, "8 output bytes per value");
    let blocks = n / 32;
    // In each lane of values a (bytes 0..8) and b (bytes 8..16): a0 b0 a1 b1 …
    let pair = _mm256_setr_epi8(
        0, 8, 1, 9, 2, 10, 3, 11, 4, 12, 5, 13, 6, 14, 7, 15, 0, 8, 1, 9, 2, 10, 3, 11, 4, 12, 5,
        13, 6, 14, 7, 15,
    );
    let zero = _mm256_setzero_si256();
    let (mut lo, mut hi) = (_mm256_set1_epi64x(i64::MAX), _mm256_set1_epi64x(i64::MIN));
    let src = values.as_ptr() as *const __m256i;
    let dst = out.as_mut_ptr();
    for b in 0..blocks {
        let mut r = [zero; 8];
        for (q, reg) in r.iter_mut().enumerate() {
            // SAFETY: an unaligned 32-byte load of values 32b + 4q ..= 32b +
            // 4q + 3, all below 32 * blocks <= n, so inside `values`.
            let x = unsafe { _mm256_loadu_si256(src.add(8 * b + q)) };
            // The key: the magnitude bits flipped for negative values.
            let k = _mm256_xor_si256(x, _mm256_srli_epi64::<1>(_mm256_cmpgt_epi64(zero, x)));
            lo = _mm256_blendv_epi8(lo, k, _mm256_cmpgt_epi64(lo, k));
            hi = _mm256_blendv_epi8(hi, k, _mm256_cmpgt_epi64(k, hi));
            *reg = _mm256_shuffle_epi8(x, pair);
        }
        // t[i]: the pairs of values 2i, 2i + 1 (low lane), 16 + 2i, 17 + 2i
        // (high lane). Register q holds values 4q .. 4q + 3, two per lane.
        let t: [__m256i; 8] = std::array::from_fn(|i| {
            let (low, high) = (r[i / 2], r[4 + i / 2]);
            if i % 2 == 0 {
                _mm256_permute2x128_si256::<0x20>(low, high)
            } else {
                _mm256_permute2x128_si256::<0x31>(low, high)
            }
        });
        // The 8 × 8 transpose of words within each lane.
        let a: [__m256i; 8] = std::array::from_fn(|i| {
            let (x, y) = (t[i & !1], t[i | 1]);
            if i % 2 == 0 {
                _mm256_unpacklo_epi16(x, y)
            } else {
                _mm256_unpackhi_epi16(x, y)
            }
        });
        // a[2p]: words 0..4 of t[2p], t[2p + 1] interleaved; a[2p + 1]: 4..8.
        let d: [__m256i; 8] = std::array::from_fn(|i| {
            let half = i / 4;
            let (x, y) = (
                a[2 * half * 2 + (i / 2) % 2],
                a[2 * half * 2 + 2 + (i / 2) % 2],
            );
            if i % 2 == 0 {
                _mm256_unpacklo_epi32(x, y)
            } else {
                _mm256_unpackhi_epi32(x, y)
            }
        });
        for (j, stream) in (0..8).map(|j| {
            let (x, y) = (d[j / 2], d[4 + j / 2]);
            if j % 2 == 0 {
                (j, _mm256_unpacklo_epi64(x, y))
            } else {
                (j, _mm256_unpackhi_epi64(x, y))
            }
        }) {
            // SAFETY: an unaligned 32-byte store to out[j n + 32b ..= j n +
            // 32b + 31]: stream j spans out[j n .. (j + 1) n] (j < 8 and
            // `out.len() == 8 n`, asserted) and 32b + 31 < 32 * blocks <= n.
            unsafe { _mm256_storeu_si256(dst.add(j * n + 32 * b) as *mut __m256i, stream) };
        }
    }
    let (tail_lo, tail_hi) = split_streams_from(values, out, 32 * blocks);
    let (mut l, mut h) = ([0i64; 4], [0i64; 4]);
    // SAFETY: unaligned 32-byte stores into local arrays of 32 bytes.
    unsafe {
        _mm256_storeu_si256(l.as_mut_ptr() as *mut __m256i, lo);
        _mm256_storeu_si256(h.as_mut_ptr() as *mut __m256i, hi);
    }
    (
        l.into_iter().fold(tail_lo, i64::min),
        h.into_iter().fold(tail_hi, i64::max),
    )
}

/// Per-thread buffers reused from page to page.
#[derive(Default)]
struct PageScratch {
    raw: Vec<u8>,
    kept: Vec<f64>,
    /// Definition levels of a nullable page (1 = present).
    level_buf: Vec<u32>,
    zstd: Option<zstd::bulk::Compressor<'static>>,
}

thread_local! {
    static SCRATCH: RefCell<PageScratch> = RefCell::new(PageScratch::default());
}

/// Encodes `values` as one data page (format v1) in `float_encoding` with the
/// output's codec. With `nullable`, NaN values are nulls: the page starts with
/// their definition levels (RLE / bit-packed hybrid) and holds only the other
/// values.
pub fn encode_float_page(
    codec: Compression,
    float_encoding: FloatEncoding,
    values: &[f64],
    nullable: bool,
) -> FloatPage {
    debug_assert!(
        nullable || !values.iter().any(|v| v.is_nan()),
        "NaN in a non-nullable column"
    );
    SCRATCH.with(|s| {
        let PageScratch {
            raw,
            kept,
            level_buf,
            zstd,
        } = &mut *s.borrow_mut();
        let mut present = values;
        let mut levels = Vec::new();
        if nullable {
            kept.clear();
            level_buf.clear();
            for &v in values {
                let valid = !v.is_nan();
                if valid {
                    kept.push(v);
                }
                level_buf.push(u32::from(valid));
            }
            let mut hybrid = Hybrid::new(1);
            hybrid.values(level_buf);
            levels = hybrid.finish();
            present = kept;
        }
        // The body: [levels' length and levels,] the byte streams. `raw` only
        // grows (zeroing its new bytes), as every byte used is overwritten.
        let at = if nullable { 4 + levels.len() } else { 0 };
        let len = at + 8 * present.len();
        if raw.len() < len {
            raw.resize(len, 0);
        }
        let raw = &mut raw[..len];
        if nullable {
            raw[..4].copy_from_slice(&(levels.len() as u32).to_le_bytes());
            raw[4..at].copy_from_slice(&levels);
        }
        let (min, max) = match float_encoding {
            FloatEncoding::ByteStreamSplit => split_streams(present, &mut raw[at..]),
            FloatEncoding::Plain => plain_bytes(present, &mut raw[at..]),
        };
        let body = Bytes::from(match codec {
            Compression::Zstd => zstd
                .get_or_insert_with(float_page_compressor)
                .compress(raw)
                .expect("in-memory zstd cannot fail"),
            other => encode::compress(other, raw),
        });
        let encoding = float_encoding.encoding();
        let (header, uncompressed) = page_header(&body, values.len() as u32, raw.len(), encoding);
        FloatPage {
            header,
            body,
            uncompressed,
            rows: values.len() as u64,
            nulls: (values.len() - present.len()) as u64,
            min,
            max,
            encoding,
        }
    })
}

/// Writes `values`' little-endian bytes into `out` (the `PLAIN` encoding)
/// and returns the [`key`]s of the smallest and largest value, as
/// [`split_streams`] does.
#[multiversion::multiversion(targets("x86_64+avx512f+avx512bw+avx512vl", "x86_64+avx2"))]
fn plain_bytes(values: &[f64], out: &mut [u8]) -> (i64, i64) {
    assert_eq!(out.len(), 8 * values.len());
    let (mut lo, mut hi) = (i64::MAX, i64::MIN);
    for (dst, &v) in out.chunks_exact_mut(8).zip(values) {
        let k = key(v);
        lo = lo.min(k);
        hi = hi.max(k);
        dst.copy_from_slice(&v.to_le_bytes());
    }
    (lo, hi)
}

/// The zstd context of a thread's float pages: the output's level, without
/// Huffman coding of literals. Byte-split mantissas are noise: it gains
/// nothing (the bench16m file is byte-identical without it) and its attempt
/// cost a third of the compression time.
fn float_page_compressor() -> zstd::bulk::Compressor<'static> {
    let mut z = zstd::bulk::Compressor::new(encode::ZSTD_LEVEL).expect("zstd level is valid");
    z.set_parameter(zstd::zstd_safe::CParameter::LiteralCompressionMode(
        zstd::zstd_safe::ParamSwitch::Disable,
    ))
    .expect("a valid zstd parameter");
    z
}

/// The header of a data page in `encoding` of `num_values` rows whose
/// compressed body is `body` (`raw_len` bytes before compression), with the
/// body's CRC-32, and the page's uncompressed size with that header.
///
/// The parquet crate serializes a header only inside
/// `SerializedPageWriter::write_page` (`CompressedPage::to_thrift_header` is
/// `pub(crate)`, the thrift `PageHeader` crate-private), so the whole page is
/// written into [`HeaderOnly`], which keeps the header; with those public,
/// this and `HeaderOnly` reduce to serializing the header.
fn page_header(
    body: &Bytes,
    num_values: u32,
    raw_len: usize,
    encoding: Encoding,
) -> (Bytes, usize) {
    let page = Page::DataPage {
        buf: body.clone(),
        num_values,
        encoding,
        def_level_encoding: Encoding::RLE,
        rep_level_encoding: Encoding::RLE,
        statistics: None,
    };
    let mut out = TrackedWrite::new(HeaderOnly {
        header: Vec::with_capacity(64),
        body,
        body_seen: false,
    });
    let spec = SerializedPageWriter::new(&mut out)
        .write_page(CompressedPage::new(page, raw_len))
        .expect("writing to memory cannot fail");
    let mut out = out.into_inner().expect("memory flush cannot fail");
    // A small body reaches the writer buffered together with the header.
    let header_len = spec.bytes_written as usize - body.len();
    let copied = if out.body_seen { 0 } else { body.len() };
    assert_eq!(out.header.len(), header_len + copied, "header, then body");
    out.header.truncate(header_len);
    let before = out.header.len();
    super::checksum::add_crc(&mut out.header, body);
    let added = out.header.len() - before;
    (Bytes::from(out.header), spec.uncompressed_size + added)
}

/// Where a page is written to keep only its header: the page writer writes
/// the header, then the body; a body large enough to bypass the writer's
/// buffer arrives in one call, recognised by its address and not copied (the
/// page keeps the body buffer itself). A small one arrives copied after the
/// header and is cut off.
struct HeaderOnly<'a> {
    header: Vec<u8>,
    body: &'a [u8],
    body_seen: bool,
}

impl std::io::Write for HeaderOnly<'_> {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        if !self.body_seen && buf.as_ptr() == self.body.as_ptr() && buf.len() == self.body.len() {
            self.body_seen = true;
        } else {
            self.header.extend_from_slice(buf);
        }
        Ok(buf.len())
    }

    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}

/// The pages of one per-row float column in the open row group.
#[derive(Debug, Default)]
pub struct FloatColumn {
    pages: Vec<FloatPage>,
}

impl FloatColumn {
    /// Appends the next page (pages come in row order).
    pub fn push(&mut self, page: FloatPage) {
        self.pages.push(page);
    }

    /// The column chunk of the pages pushed so far, with its metadata,
    /// statistics, column index and offset index; the column is left empty.
    pub fn finish(&mut self, descr: ColumnDescPtr, codec: Compression) -> EncodedChunk {
        let pages = std::mem::take(&mut self.pages);
        let nullable = descr.max_def_level() > 0;
        let mut offsets = OffsetIndexBuilder::new();
        let mut index = ColumnIndexBuilder::new(Type::DOUBLE);
        let (mut ascending, mut descending) = (true, true);
        let mut last: Option<(i64, i64)> = None;
        let (mut min, mut max) = (i64::MAX, i64::MIN);
        let (mut rows, mut nulls, mut offset, mut uncompressed) = (0u64, 0u64, 0u64, 0usize);
        for p in &pages {
            offsets.append_row_count(p.rows as i64);
            let size = p.header.len() + p.body.len();
            offsets.append_offset_and_size(offset as i64, size as i32);
            if p.min > p.max {
                index.append(true, vec![], vec![], p.nulls as i64, Some(0));
            } else {
                if let Some((lo, hi)) = last {
                    ascending &= lo <= p.min && hi <= p.max;
                    descending &= lo >= p.min && hi >= p.max;
                }
                last = Some((p.min, p.max));
                min = min.min(p.min);
                max = max.max(p.max);
                let bytes = |k: i64| unkey(k).to_le_bytes().to_vec();
                index.append(false, bytes(p.min), bytes(p.max), p.nulls as i64, Some(0));
            }
            rows += p.rows;
            nulls += p.nulls;
            offset += size as u64;
            uncompressed += p.uncompressed;
        }
        index.set_boundary_order(match (ascending, descending) {
            (true, _) => BoundaryOrder::ASCENDING,
            (false, true) => BoundaryOrder::DESCENDING,
            (false, false) => BoundaryOrder::UNORDERED,
        });
        let mut encodings = vec![
            pages
                .first()
                .map_or(Encoding::BYTE_STREAM_SPLIT, |p| p.encoding),
        ];
        if nullable {
            encodings.push(Encoding::RLE);
        }
        let statistics = encode::float_statistics(&descr, unkey(min), unkey(max), nulls);
        let summary = ChunkSummary {
            rows,
            encodings,
            statistics,
            compressed: offset,
            uncompressed: uncompressed as u64,
            data_page_offset: 0,
            dictionary_page_offset: None,
            column_index: Some(index.build().expect("valid column index")),
            offset_index: offsets.build(),
        };
        let bytes = ChunkBytes::new(pages.into_iter().flat_map(|p| [p.header, p.body]).collect());
        EncodedChunk::new(descr, codec, bytes, summary)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keys_follow_the_total_order_and_invert() {
        let xs = [
            f64::NEG_INFINITY,
            -1e300,
            -1.0,
            -f64::MIN_POSITIVE,
            -0.0,
            0.0,
            5e-324,
            1.0,
            1e300,
            f64::INFINITY,
        ];
        for w in xs.windows(2) {
            assert!(key(w[0]) < key(w[1]), "{} < {}", w[0], w[1]);
        }
        for x in xs {
            assert_eq!(unkey(key(x)).to_bits(), x.to_bits());
        }
    }

    /// Seeded values of every kind the keys order: both zeros, subnormals,
    /// infinities, NaN bit patterns of both signs, and random bits.
    fn seeded_values(n: usize, seed: u64) -> Vec<f64> {
        let mut state = seed | 1;
        let special = [
            0.0,
            -0.0,
            5e-324,
            -5e-324,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
            -f64::NAN,
            f64::MAX,
            f64::MIN,
        ];
        (0..n)
            .map(|_| {
                state ^= state << 13;
                state ^= state >> 7;
                state ^= state << 17;
                match state % 16 {
                    0 => special[(state >> 8) as usize % special.len()],
                    1..=4 => f64::from_bits(state),
                    _ => ((state >> 11) as f64 / (1u64 << 53) as f64 - 0.3) * 1e3,
                }
            })
            .collect()
    }

    /// Every vector path the CPU has, with the portable one's result.
    fn check_every_path(values: &[f64]) {
        let n = values.len();
        let mut portable = vec![0u8; 8 * n];
        let expected = split_streams_from(values, &mut portable, 0);
        let mut out = vec![0u8; 8 * n];
        assert_eq!(split_streams(values, &mut out), expected, "n = {n}");
        assert_eq!(out, portable, "dispatched, n = {n}");
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            out.fill(0);
            // SAFETY: the CPU has AVX2, `out` has 8 bytes per value.
            assert_eq!(unsafe { split_streams_avx2(values, &mut out) }, expected);
            assert_eq!(out, portable, "AVX2, n = {n}");
        }
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx512f")
            && std::arch::is_x86_feature_detected!("avx512bw")
            && std::arch::is_x86_feature_detected!("avx512vbmi")
        {
            out.fill(0);
            // SAFETY: the CPU has the features, `out` has 8 bytes per value.
            assert_eq!(unsafe { split_streams_avx512(values, &mut out) }, expected);
            assert_eq!(out, portable, "AVX-512, n = {n}");
        }
    }

    /// The rows of a full data page (`output::row_groups::PAGE_ROWS`, a
    /// layer above this one).
    const PAGE_ROWS: usize = 1 << 15;

    #[test]
    fn every_vector_path_equals_the_portable_one_at_every_length() {
        for n in 0..=300 {
            check_every_path(&seeded_values(n, 0x9e37_79b9 + n as u64));
        }
        // Around the rows of a page, and from unaligned starts.
        let long = seeded_values(PAGE_ROWS + 70, 7);
        for n in [PAGE_ROWS - 33, PAGE_ROWS - 1, PAGE_ROWS, PAGE_ROWS + 1] {
            for start in [0, 1, 3, 31, 33] {
                check_every_path(&long[start..start + n]);
            }
        }
    }

    #[test]
    fn the_vector_paths_read_nothing_past_the_values() {
        // The values end where an inaccessible page begins: a read past them
        // faults.
        let page = 4096;
        // SAFETY: an anonymous private mapping of two pages, checked for
        // failure; the second is made inaccessible, and both are unmapped
        // before returning. Only the first is read, as f64s it holds.
        unsafe {
            let base = libc::mmap(
                std::ptr::null_mut(),
                2 * page,
                libc::PROT_READ | libc::PROT_WRITE,
                libc::MAP_PRIVATE | libc::MAP_ANONYMOUS,
                -1,
                0,
            );
            assert_ne!(base, libc::MAP_FAILED);
            assert_eq!(
                libc::mprotect(base.cast::<u8>().add(page).cast(), page, libc::PROT_NONE),
                0
            );
            let all = std::slice::from_raw_parts_mut(base.cast::<f64>(), page / 8);
            all.copy_from_slice(&seeded_values(page / 8, 11));
            for n in [0, 1, 31, 32, 33, 63, 64, 65, 100, page / 8] {
                check_every_path(&all[page / 8 - n..]);
            }
            assert_eq!(libc::munmap(base, 2 * page), 0);
        }
    }

    #[test]
    fn streams_hold_byte_j_of_value_i() {
        for n in [0usize, 1, 7, 8, 9, 23, 64, 65, 127, 128, 200, 1000] {
            let values: Vec<f64> = (0..n)
                .map(|i| (i as f64 - 5.5) * 1.37e-3 * (1.0 + (i as f64 * 0.77).sin()))
                .collect();
            // The dispatching version (AVX-512 where the CPU has it) and the
            // portable one give the same streams.
            let mut out = vec![0u8; 8 * n];
            let (lo, hi) = split_streams(&values, &mut out);
            let mut portable = vec![0u8; 8 * n];
            assert_eq!(split_streams_from(&values, &mut portable, 0), (lo, hi));
            assert_eq!(out, portable);
            for (i, v) in values.iter().enumerate() {
                for (j, byte) in v.to_le_bytes().iter().enumerate() {
                    assert_eq!(out[j * n + i], *byte);
                }
            }
            if n > 0 {
                let min = values.iter().copied().reduce(f64::min).unwrap();
                let max = values.iter().copied().reduce(f64::max).unwrap();
                assert_eq!(unkey(lo), min);
                assert_eq!(unkey(hi), max);
            } else {
                assert!(lo > hi);
            }
        }
    }
}
