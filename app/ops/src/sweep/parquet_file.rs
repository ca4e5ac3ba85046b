//! `runs.parquet`: the rows as one Arrow record batch, written uncompressed.

#[allow(unused_imports)]
use super::*;

pub(super) fn write_parquet(path: &Path, rows: &[RunRow]) -> Result<()> {
    use arrow_array::{
        ArrayRef, BooleanArray, Float64Array, RecordBatch, StringArray, UInt64Array,
    };
    use arrow_schema::{DataType, Field, Schema};
    use std::sync::Arc;
    let u = |f: &dyn Fn(&RunRow) -> u64| -> ArrayRef {
        Arc::new(UInt64Array::from(rows.iter().map(f).collect::<Vec<_>>()))
    };
    let x = |f: &dyn Fn(&RunRow) -> f64| -> ArrayRef {
        Arc::new(Float64Array::from(rows.iter().map(f).collect::<Vec<_>>()))
    };
    let columns: Vec<ArrayRef> = vec![
        u(&|r| r.index),
        u(&|r| r.cell as u64),
        x(&|r| r.refresh_s),
        x(&|r| r.platform_speed_kn),
        x(&|r| r.radius_m),
        u(&|r| u64::from(r.run)),
        u(&|r| r.seed),
        x(&|r| r.start[0]),
        x(&|r| r.start[1]),
        x(&|r| r.start[2]),
        x(&|r| r.start[3]),
        Arc::new(BooleanArray::from(
            rows.iter().map(|r| r.success).collect::<Vec<_>>(),
        )),
        x(&|r| r.errors[0]),
        x(&|r| r.errors[1]),
        x(&|r| r.errors[2]),
        x(&|r| r.errors[3]),
        x(&|r| r.errors[4]),
        x(&|r| r.arrival_time_s),
        Arc::new(StringArray::from(
            rows.iter().map(|r| r.failure.as_str()).collect::<Vec<_>>(),
        )),
        x(&|r| r.failure_at[0]),
        x(&|r| r.failure_at[1]),
        x(&|r| r.failure_at[2]),
        x(&|r| r.failure_at[3]),
        u(&|r| r.steps),
    ];
    let fields: Vec<Field> = RUN_COLUMNS
        .iter()
        .zip(&columns)
        .map(|(name, c)| Field::new(*name, c.data_type().clone(), false))
        .collect();
    debug_assert!(fields.iter().any(|f| f.data_type() == &DataType::Boolean));
    let batch = RecordBatch::try_new(Arc::new(Schema::new(fields)), columns)?;
    let file = std::fs::File::create(path)?;
    let mut w = parquet::arrow::ArrowWriter::try_new(file, batch.schema(), None)?;
    w.write(&batch)?;
    w.close()?;
    Ok(())
}
