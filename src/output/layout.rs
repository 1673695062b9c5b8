//! The Parquet writer properties of a [`Layout`]: how each column of the
//! table is encoded, derived from its source and the table's settings.

use parquet::file::metadata::KeyValue;
use parquet::file::properties::{WriterProperties, WriterVersion};
use parquet::schema::types::ColumnPath;

use super::parquet::encode;
use crate::table::{Column, Layout, Source};

impl Layout {
    /// Writer properties: the codec (zstd level 1 by default), the key-value
    /// metadata, and for unique per-row floats no dictionary and
    /// `BYTE_STREAM_SPLIT`, which lets zstd find the shared exponent bytes
    /// (or `PLAIN`, with [`FloatEncoding::Plain`](crate::table::FloatEncoding::Plain)).
    /// Repeating columns get dictionaries; `point` is delta-encoded.
    pub fn writer_properties(&self) -> WriterProperties {
        let metadata = self
            .metadata
            .iter()
            .map(|(k, v)| KeyValue::new(k.clone(), v.clone()))
            .collect();
        let mut b = WriterProperties::builder()
            .set_writer_version(WriterVersion::PARQUET_1_0)
            .set_compression(encode::parquet_codec(self.compression))
            .set_max_row_group_row_count(Some(self.row_group_rows))
            .set_key_value_metadata(Some(metadata));
        for c in &self.columns {
            let path = ColumnPath::from(c.name);
            if matches!(c.source, Source::Point | Source::Sample(_)) {
                b = b.set_column_dictionary_enabled(path, false);
            } else if c.unique_floats() {
                b = b
                    .set_column_dictionary_enabled(path.clone(), false)
                    .set_column_encoding(path, self.float_encoding.encoding());
            }
        }
        b.build()
    }
}

impl Column {
    /// Whether the column holds unique per-row floats, written without a
    /// dictionary as `BYTE_STREAM_SPLIT`.
    fn unique_floats(&self) -> bool {
        matches!(self.source, Source::RowMetric(_) | Source::RowValues)
    }
}
