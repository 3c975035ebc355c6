//! CSV rendering of a report, one row per (step, model, equilibrium), written step by step. The
//! rows carry the inputs in the scene's units: the swept input, then α \[deg\] and β \[mm\] of
//! every tube.

use super::schema::StepReport;
use crate::units::{to_deg, to_mm, Unit};

/// The columns of a scene's rows.
#[derive(Debug, Clone)]
pub struct Columns {
    header: Vec<String>,
    swept: Option<Unit>,
}

impl Columns {
    /// Columns for tubes `tubes` (outermost first) and, for sweeps, the swept input's timeline
    /// name and unit.
    pub fn new(tubes: &[String], swept: Option<(&str, Unit)>) -> Columns {
        let mut header = vec!["step".to_string()];
        if let Some((name, unit)) = swept {
            header.push(format!("{name}_{}", unit.key()));
        }
        header.extend(tubes.iter().map(|t| format!("alpha_deg_{t}")));
        header.extend(tubes.iter().map(|t| format!("beta_mm_{t}")));
        header.extend(
            [
                "model",
                "eq",
                "selected",
                "tip_x_m",
                "tip_y_m",
                "tip_z_m",
                "theta0_rad",
                "energy_j",
                "stable",
                "converged",
                "residual",
                "iterations",
                "tip_error_mm",
            ]
            .map(String::from),
        );
        Columns { header, swept: swept.map(|s| s.1) }
    }

    /// The columns of a scene's run.
    pub fn of(scene: &crate::scene::Scene, plan: &crate::scene::Plan) -> Columns {
        let tubes: Vec<String> = scene.robot.tubes().iter().map(|t| t.name.clone()).collect();
        let unit = plan.input_unit;
        Columns::new(&tubes, unit.map(|u| (plan.timeline.as_str(), u)))
    }

    /// The unit of the swept input, for sweeps.
    pub fn swept(&self) -> Option<Unit> {
        self.swept
    }

    /// The header.
    pub fn header(&self) -> &[String] {
        &self.header
    }

    /// The rows of one step.
    pub fn rows(&self, st: &StepReport) -> Vec<Vec<String>> {
        let mut inputs = vec![st.index.to_string()];
        if let Some(unit) = self.swept {
            inputs.push(st.input_value.map(|v| format!("{:.6}", unit.from_si(v))).unwrap_or_default());
        }
        inputs.extend(st.alpha_rad.iter().map(|&a| format!("{:.4}", to_deg(a))));
        inputs.extend(st.beta_m.iter().map(|&b| format!("{:.4}", to_mm(b))));
        let mut out = Vec::new();
        for m in &st.models {
            for (k, e) in m.equilibria.iter().enumerate() {
                let mut row = inputs.clone();
                row.extend([
                    m.model.name().to_string(),
                    k.to_string(),
                    (k == m.selected).to_string(),
                    format!("{:.9}", e.tip_m[0]),
                    format!("{:.9}", e.tip_m[1]),
                    format!("{:.9}", e.tip_m[2]),
                    e.theta0_rad.map(|t| format!("{t:.9}")).unwrap_or_default(),
                    format!("{:.6e}", e.energy_j),
                    e.stable.to_string(),
                    e.converged.to_string(),
                    format!("{:.2e}", e.residual),
                    e.iterations.to_string(),
                    if k == m.selected {
                        m.tip_error_mm.map(|x| format!("{x:.4}")).unwrap_or_default()
                    } else {
                        String::new()
                    },
                ]);
                out.push(row);
            }
        }
        out
    }
}

/// The CSV header line.
pub fn header(cols: &Columns) -> String {
    cols.header().join(",") + "\n"
}

/// The CSV lines of one step.
pub fn step(cols: &Columns, st: &StepReport) -> String {
    cols.rows(st).iter().map(|r| r.join(",") + "\n").collect()
}
