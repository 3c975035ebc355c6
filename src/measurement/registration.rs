//! Rigid registration of model predictions onto measurements (Kabsch).

use crate::units::to_deg;
use nalgebra::{Matrix3, Vector3};

/// A rigid transform p ↦ R p + t (model frame → measurement frame).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rigid {
    /// Rotation.
    pub rotation: Matrix3<f64>,
    /// Translation \[m\].
    pub translation: Vector3<f64>,
}

impl Rigid {
    /// The identity.
    pub fn identity() -> Rigid {
        Rigid { rotation: Matrix3::identity(), translation: Vector3::zeros() }
    }

    /// Applies the transform to a point.
    pub fn apply(&self, p: &Vector3<f64>) -> Vector3<f64> {
        self.rotation * p + self.translation
    }

    /// The inverse transform (measurement frame → model frame).
    pub fn inverse(&self) -> Rigid {
        let rt = self.rotation.transpose();
        Rigid { rotation: rt, translation: -(rt * self.translation) }
    }

    /// `outer` after `self`: p ↦ outer(self(p)).
    pub fn then(&self, outer: &Rigid) -> Rigid {
        Rigid {
            rotation: outer.rotation * self.rotation,
            translation: outer.rotation * self.translation + outer.translation,
        }
    }

    /// From a rotation vector (axis × angle) \[deg\] and a translation \[m\].
    pub fn from_rotation_vector_deg(v: Vector3<f64>, translation: Vector3<f64>) -> Rigid {
        let r = nalgebra::Rotation3::new(v * std::f64::consts::PI / 180.0);
        Rigid { rotation: r.into_inner(), translation }
    }

    /// The rotation as a rotation vector (axis × angle) \[deg\].
    pub fn rotation_vector_deg(&self) -> Vector3<f64> {
        nalgebra::Rotation3::from_matrix(&self.rotation).scaled_axis().map(to_deg)
    }

    /// Rotation angle \[deg\].
    pub fn angle_deg(&self) -> f64 {
        to_deg(((self.rotation.trace() - 1.0) / 2.0).clamp(-1.0, 1.0).acos())
    }
}

/// Least-squares rigid transform mapping `model` points onto `measured` (Kabsch, with the
/// reflection guard). Needs at least three non-collinear pairs; returns the identity otherwise.
pub fn kabsch(model: &[Vector3<f64>], measured: &[Vector3<f64>]) -> Rigid {
    let n = model.len().min(measured.len());
    if n < 3 {
        return Rigid::identity();
    }
    let cm = model[..n].iter().sum::<Vector3<f64>>() / n as f64;
    let cd = measured[..n].iter().sum::<Vector3<f64>>() / n as f64;
    let mut h = Matrix3::zeros();
    for k in 0..n {
        h += (model[k] - cm) * (measured[k] - cd).transpose();
    }
    let svd = h.svd(true, true);
    let (u, vt) = (svd.u.unwrap(), svd.v_t.unwrap());
    let mut d = Matrix3::identity();
    if (vt.transpose() * u.transpose()).determinant() < 0.0 {
        d[(2, 2)] = -1.0;
    }
    let r = vt.transpose() * d * u.transpose();
    Rigid { rotation: r, translation: cd - r * cm }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rotation_vector_round_trip_inverse_and_composition() {
        let a = Rigid::from_rotation_vector_deg(Vector3::new(10.0, -20.0, 5.0), Vector3::new(0.01, 0.02, -0.03));
        let b = Rigid::from_rotation_vector_deg(Vector3::new(-3.0, 7.0, 30.0), Vector3::new(-0.02, 0.0, 0.04));
        assert!((a.rotation_vector_deg() - Vector3::new(10.0, -20.0, 5.0)).amax() < 1e-12);
        let p = Vector3::new(0.1, -0.2, 0.3);
        assert!((a.inverse().apply(&a.apply(&p)) - p).amax() < 1e-15);
        assert!((a.then(&b).apply(&p) - b.apply(&a.apply(&p))).amax() < 1e-15);
    }
}
