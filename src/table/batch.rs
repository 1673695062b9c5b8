//! Rows of a table handed over whole, column by column: the trajectory
//! table's batches, which the engine computes and the writer streams.

use std::sync::Arc;

use arrow_array::{ArrayRef, Float64Array, RecordBatch, UInt64Array};
use arrow_buffer::ScalarBuffer;
use arrow_schema::SchemaRef;

/// Rows of a table handed over whole: `point`, then every other column of
/// the layout, in order, one value per row.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TableBatch {
    /// The `point` column.
    pub point: Vec<u64>,
    /// The float columns after `point`, in layout order.
    pub floats: Vec<Vec<f64>>,
}

impl TableBatch {
    /// The record batch of `schema` holding these rows (zero-copy).
    pub fn into_record_batch(self, schema: &SchemaRef) -> RecordBatch {
        let mut arrays: Vec<ArrayRef> = Vec::with_capacity(1 + self.floats.len());
        arrays.push(Arc::new(UInt64Array::new(
            ScalarBuffer::from(self.point),
            None,
        )));
        for f in self.floats {
            arrays.push(Arc::new(Float64Array::new(ScalarBuffer::from(f), None)));
        }
        RecordBatch::try_new(schema.clone(), arrays).expect("columns match the schema")
    }
}
