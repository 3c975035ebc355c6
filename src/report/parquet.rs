//! A study's rows as Apache Parquet (one file per shard; the shards' files together are the
//! dataset, readable as they are by DuckDB, Polars, Spark or pyarrow). Columns, SI units in the
//! names: `row`, `alpha_rad_<tube>`, `beta_m_<tube>`, the design columns, `tip_x_m`, `tip_y_m`,
//! `tip_z_m`, the tip frame as a unit quaternion `tip_qw`, `tip_qx`, `tip_qy`, `tip_qz` (Bishop
//! frame at the tip, plate frame), `energy_j`, `stable`, `stability_margin` (smallest det
//! ∂α/∂ψ_tip along the backbone, 1 for torsionally rigid tubes, 0 at a fold), `converged`,
//! `residual_rad`, `iterations`, `follow` (started / continued / restarted / lost),
//! `equilibria` and `snap_free` (null unless the study computes them), `design_snap_free` (two
//! tubes: the closed form's design test at the row's β; null otherwise). A study under loads
//! adds what the plate exerts on the robot: `base_force_x_n`, `_y_n`, `_z_n` and
//! `base_moment_x_nm`, `_y_nm`, `_z_nm` (about the plate's origin, world frame). The file's
//! key-value metadata records the scene, the study and the shard.

use crate::study::{follow_label, Block, Study};
use arrow_array::{ArrayRef, BooleanArray, Float64Array, RecordBatch, StringArray, UInt32Array, UInt64Array};
use arrow_schema::{DataType, Field, Schema};
use cannula_core::Robot;
use nalgebra::{Rotation3, UnitQuaternion};
use parquet::arrow::ArrowWriter;
use parquet::basic::Compression;
use parquet::file::metadata::KeyValue;
use parquet::file::properties::WriterProperties;
use std::io::Write;
use std::sync::Arc;

/// The base wrench's columns of a study under loads: force \[N\], then moment [N·m].
const WRENCH_COLUMNS: [&str; 6] =
    ["base_force_x_n", "base_force_y_n", "base_force_z_n", "base_moment_x_nm", "base_moment_y_nm", "base_moment_z_nm"];

/// Writes blocks of study rows to one Parquet file.
pub struct StudyWriter<W: Write + Send> {
    writer: ArrowWriter<W>,
    schema: Arc<Schema>,
    tubes: Vec<String>,
    loaded: bool,
}

/// Errors of the Parquet writer.
pub type ParquetResult<T> = Result<T, parquet::errors::ParquetError>;

fn schema(robot: &Robot, study: &Study) -> Schema {
    let mut f = vec![Field::new("row", DataType::UInt64, false)];
    for t in robot.tubes() {
        f.push(Field::new(format!("alpha_rad_{}", t.name), DataType::Float64, false));
    }
    for t in robot.tubes() {
        f.push(Field::new(format!("beta_m_{}", t.name), DataType::Float64, false));
    }
    for a in &study.design {
        f.push(Field::new(a.column.clone(), DataType::Float64, false));
    }
    for c in ["tip_x_m", "tip_y_m", "tip_z_m", "tip_qw", "tip_qx", "tip_qy", "tip_qz", "energy_j"] {
        f.push(Field::new(c, DataType::Float64, false));
    }
    f.push(Field::new("stable", DataType::Boolean, false));
    f.push(Field::new("stability_margin", DataType::Float64, false));
    f.push(Field::new("converged", DataType::Boolean, false));
    f.push(Field::new("residual_rad", DataType::Float64, false));
    f.push(Field::new("iterations", DataType::UInt32, false));
    f.push(Field::new("follow", DataType::Utf8, false));
    f.push(Field::new("equilibria", DataType::UInt32, true));
    f.push(Field::new("snap_free", DataType::Boolean, true));
    f.push(Field::new("design_snap_free", DataType::Boolean, true));
    if study.loads.is_some() {
        for c in WRENCH_COLUMNS {
            f.push(Field::new(c, DataType::Float64, false));
        }
    }
    Schema::new(f)
}

impl<W: Write + Send> StudyWriter<W> {
    /// A writer for `study` of `robot`; `metadata` (key, value) pairs go into the file footer.
    pub fn new(out: W, robot: &Robot, study: &Study, metadata: Vec<(String, String)>) -> ParquetResult<Self> {
        let schema = Arc::new(schema(robot, study));
        let kv = metadata.into_iter().map(|(k, v)| KeyValue::new(k, v)).collect();
        let props = WriterProperties::builder()
            .set_compression(Compression::SNAPPY)
            .set_key_value_metadata(Some(kv))
            .set_created_by(format!("cannula {}", env!("CARGO_PKG_VERSION")))
            .build();
        let writer = ArrowWriter::try_new(out, schema.clone(), Some(props))?;
        let tubes = robot.tubes().iter().map(|t| t.name.clone()).collect();
        Ok(StudyWriter { writer, schema, tubes, loaded: study.loads.is_some() })
    }

    /// Appends a block of rows (a row group per call if large enough).
    pub fn write(&mut self, block: &Block) -> ParquetResult<()> {
        let n = self.tubes.len();
        let f64col = |g: &dyn Fn(&crate::study::Evaluated) -> f64| -> ArrayRef {
            Arc::new(Float64Array::from_iter_values(block.iter().map(g)))
        };
        let mut cols: Vec<ArrayRef> =
            vec![Arc::new(UInt64Array::from_iter_values(block.iter().map(|e| e.input.index)))];
        for i in 0..n {
            cols.push(f64col(&|e| e.input.cfg.alpha[i]));
        }
        for i in 0..n {
            cols.push(f64col(&|e| e.input.cfg.beta[i]));
        }
        let designs = block.first().map(|e| e.input.design.len()).unwrap_or(0);
        for d in 0..designs {
            cols.push(f64col(&|e| e.input.design[d]));
        }
        let quats: Vec<UnitQuaternion<f64>> = block
            .iter()
            .map(|e| UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix(&e.row.solution.tip.frame)))
            .collect();
        for k in 0..3 {
            cols.push(f64col(&|e| e.row.solution.tip.position[k]));
        }
        cols.push(Arc::new(Float64Array::from_iter_values(quats.iter().map(|q| q.w))));
        cols.push(Arc::new(Float64Array::from_iter_values(quats.iter().map(|q| q.i))));
        cols.push(Arc::new(Float64Array::from_iter_values(quats.iter().map(|q| q.j))));
        cols.push(Arc::new(Float64Array::from_iter_values(quats.iter().map(|q| q.k))));
        cols.push(f64col(&|e| e.row.solution.energy));
        cols.push(Arc::new(BooleanArray::from_iter(block.iter().map(|e| Some(e.row.solution.stability.stable)))));
        cols.push(f64col(&|e| e.row.solution.stability.min_measure));
        cols.push(Arc::new(BooleanArray::from_iter(block.iter().map(|e| Some(e.row.solution.convergence.converged)))));
        cols.push(f64col(&|e| e.row.solution.convergence.residual));
        cols.push(Arc::new(UInt32Array::from_iter_values(
            block.iter().map(|e| e.row.solution.convergence.iterations as u32),
        )));
        cols.push(Arc::new(StringArray::from_iter_values(block.iter().map(|e| follow_label(e.row.continuity)))));
        cols.push(Arc::new(UInt32Array::from_iter(block.iter().map(|e| e.equilibria))));
        cols.push(Arc::new(BooleanArray::from_iter(block.iter().map(|e| e.snap_free))));
        cols.push(Arc::new(BooleanArray::from_iter(block.iter().map(|e| e.design_snap_free))));
        if self.loaded {
            let wrench = |e: &crate::study::Evaluated| e.base_wrench.unwrap_or_else(|| unreachable!("a loaded row"));
            for k in 0..6 {
                cols.push(f64col(&|e| if k < 3 { wrench(e).0[k] } else { wrench(e).1[k - 3] }));
            }
        }
        let batch = RecordBatch::try_new(self.schema.clone(), cols)?;
        self.writer.write(&batch)
    }

    /// Writes the footer and returns the sink.
    pub fn finish(self) -> ParquetResult<W> {
        self.writer.into_inner()
    }
}
