//! The report of a calibration (`cannula fit`): a table and a JSON record.

use crate::measurement::calibrate::{FitOutcome, FitSpec};

/// Rows as the scene syntax writes them, shortened past 60 characters (the JSON has them all).
fn rows_text(rows: &[usize]) -> String {
    let t = crate::measurement::markers::RowSelection::text_of(rows);
    if t.len() <= 60 {
        return t;
    }
    let head: Vec<String> = rows.iter().take(5).map(|r| r.to_string()).collect();
    format!("{}, …, {}", head.join(","), rows.last().copied().unwrap_or(0))
}

/// The human-readable report of a calibration.
pub fn table(out: &FitOutcome, spec: &FitSpec) -> String {
    let mut s = format!(
        "cannula fit: {} training rows ({}), {} test rows ({}), registration inside the loop: {}\n",
        spec.train.len(),
        rows_text(&spec.train),
        spec.test.len(),
        rows_text(&spec.test),
        spec.register
    );
    for k in 0..out.names.len() {
        s.push_str(&format!(
            "  {:28} {:>14.6e} → {:>14.6e} ± {:.2e}\n",
            out.names[k], out.nominal[k], out.fitted[k], out.std_error[k]
        ));
    }
    for (label, e) in [("before", &out.before), ("after", &out.after)] {
        s.push_str(&format!(
            "{label}: train raw {:.2} mm, registered {:.2} mm | test raw {:.2}/{:.2}/{:.2} mm, test with training registration {:.2}/{:.2}/{:.2} mm ({:.2} % L mean)\n",
            e.train_raw.tip_mm.mean,
            e.train_registered.tip_mm.mean,
            e.test_raw.tip_mm.mean,
            e.test_raw.tip_mm.median,
            e.test_raw.tip_mm.max,
            e.test_registered.tip_mm.mean,
            e.test_registered.tip_mm.median,
            e.test_registered.tip_mm.max,
            e.test_registered.tip_percent_length.mean
        ));
        let o = &e.test_registered;
        if let (Some(t), Some(r), Some(f)) = (&o.tangent_deg, &o.roll_deg, &o.orientation_deg) {
            s.push_str(&format!(
                "       test orientation: tangent {:.2}°, roll {:.2}° (the training rows' mount {:.1}°), tip frame {:.2}° mean\n",
                t.mean,
                r.mean,
                o.roll_mount_deg.unwrap_or(f64::NAN),
                f.mean
            ));
        }
    }
    if spec.orientation_weight > 0.0 {
        s.push_str(&format!("orientation in the residual: {} mm per degree\n", spec.orientation_weight));
    }
    for w in &out.warnings {
        s.push_str(&format!("warning: {w}\n"));
    }
    s.push_str(&format!("Levenberg–Marquardt: {}; {} residual evaluations\n", out.termination, out.evaluations));
    s
}

/// The JSON record of a calibration.
pub fn json(out: &FitOutcome, spec: &FitSpec) -> serde_json::Value {
    serde_json::json!({
        "parameters": out.names, "nominal": out.nominal, "fitted": out.fitted, "std_error": out.std_error,
        "train_rows": spec.train.len(), "test_rows": spec.test.len(), "register": spec.register,
        "train_row_indices": spec.train, "test_row_indices": spec.test, "warnings": out.warnings,
        "orientation_weight_mm_per_deg": spec.orientation_weight,
        "before": out.before, "after": out.after, "termination": out.termination, "evaluations": out.evaluations,
        "input_model": out.input,
    })
}
