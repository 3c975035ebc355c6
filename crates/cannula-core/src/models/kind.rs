//! Names of the models and of the methods that solve them.

/// Which of the paper's three models produced a result.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize), serde(rename_all = "snake_case"))]
pub enum ModelKind {
    /// Infinite torsional rigidity: ψ_i = α_i everywhere.
    BendingOnly,
    /// Torsion only in straight parts (the paper's ref. \[6\]).
    TransmissionTorsion,
    /// Bending and torsion everywhere (the paper's model).
    BendingTorsion,
}

impl ModelKind {
    /// All models, in the order the paper compares them.
    pub const ALL: [ModelKind; 3] = [ModelKind::BendingOnly, ModelKind::TransmissionTorsion, ModelKind::BendingTorsion];

    /// Stable snake_case name used in scenes, JSON and entity paths.
    pub fn name(self) -> &'static str {
        match self {
            ModelKind::BendingOnly => "bending_only",
            ModelKind::TransmissionTorsion => "transmission_torsion",
            ModelKind::BendingTorsion => "bending_torsion",
        }
    }
}

/// How an equilibrium was computed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize), serde(rename_all = "snake_case"))]
pub enum Method {
    /// Explicit formula, no iteration (bending-only).
    Explicit,
    /// Newton on the angles of the transmission model.
    Minimization,
    /// Numerical boundary-value solver (integration from the tips + Newton).
    Shooting,
    /// The paper's two-tube closed form (Jacobi elliptic functions).
    ClosedForm,
    /// The loaded model's boundary-value solver (tip frame and tip angles + Newton).
    LoadedShooting,
}
