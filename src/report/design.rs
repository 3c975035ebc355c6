//! The two-tube snap-free design test of `model.md`, as reported.

use super::schema::DesignCheck;
use cannula_core::models::bending_torsion::ClosedForm;
use cannula_core::{Configuration, Robot};

/// The snap-free test for a two-tube scene at `cfg` (None for other tube counts).
pub fn design_check(robot: &Robot, cfg: &Configuration) -> Option<DesignCheck> {
    let tt = ClosedForm::new(robot, cfg).ok()?;
    Some(DesignCheck { lambda: tt.lambda(), b: tt.b(), margin: tt.snap_free_margin(), snap_free: tt.is_snap_free() })
}
