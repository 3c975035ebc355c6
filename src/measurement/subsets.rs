//! Errors of one set of predictions on a training and a test subset, raw and after the rigid
//! registration fitted on the training rows: the one computation shared by a calibration's
//! before/after report and the run report's registration summary.

use super::errors::{errors, ErrorStats, Prediction};
use super::markers::Marker;
use super::registration::{kabsch, Rigid};
use crate::units::to_mm;

/// Errors of a parameter set on both subsets.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct SubsetErrors {
    /// Training rows, no registration.
    pub train_raw: ErrorStats,
    /// Training rows after the registration fitted on them.
    pub train_registered: ErrorStats,
    /// Test rows, no registration.
    pub test_raw: ErrorStats,
    /// Test rows after the *training* registration.
    pub test_registered: ErrorStats,
    /// Rotation angle of the training registration \[deg\].
    pub registration_angle_deg: f64,
    /// Translation of the training registration \[mm\].
    pub registration_translation_mm: [f64; 3],
    /// The training registration (model frame → the markers' frame).
    #[serde(skip)]
    pub registration: Rigid,
}

/// The errors of predictions `train` and `test` against their markers: the registration is fitted
/// on the training rows (Kabsch on the tips), and the test rows are judged with the training
/// rows' registration and mounting roll (not ones of their own).
pub fn subset_errors(train: (&[Prediction], &[&Marker]), test: (&[Prediction], &[&Marker])) -> SubsetErrors {
    let ((ptr, mtr), (pte, mte)) = (train, test);
    let reg = kabsch(&ptr.iter().map(|p| p.tip).collect::<Vec<_>>(), &mtr.iter().map(|m| m.tip).collect::<Vec<_>>());
    let id = Rigid::identity();
    let (train_raw, train_registered) = (errors(ptr, mtr, &id, None), errors(ptr, mtr, &reg, None));
    SubsetErrors {
        test_raw: errors(pte, mte, &id, train_raw.roll_mount_deg),
        test_registered: errors(pte, mte, &reg, train_registered.roll_mount_deg),
        train_raw,
        train_registered,
        registration_angle_deg: reg.angle_deg(),
        registration_translation_mm: reg.translation.map(to_mm).into(),
        registration: reg,
    }
}
