//! External loads in 3D: the tip force and moment as arrows labelled in N and N·m, the weights
//! along the backbone, the tip's compliance ellipsoid, and the unloaded shape at the same inputs
//! dashed beside the loaded one (it coincides with it at zero load). Each arrow's label sits just
//! past its head, so it never covers it. Arrow lengths follow one scale per recording (the scene's
//! full loads get a fixed fraction of the robot's length), so a load sweep shows the arrow grow.

use super::paths;
use super::style::{LOAD_FORCE, LOAD_MOMENT, LOAD_WEIGHT, UNLOADED};
use super::{f32v, RecResult};
use crate::scene::loaded::LoadedStep;
use crate::scene::Scene;
use nalgebra::{UnitQuaternion, Vector3};
use rerun::RecordingStream;

/// The scene's full tip force is drawn this long, as a fraction of the longest tube in front of
/// the plate.
const FORCE_ARROW: f64 = 0.3;
/// The largest weight per length is drawn this long (same fraction).
const WEIGHT_ARROW: f64 = 0.06;
/// The compliance ellipsoid's largest half axis is drawn about this long (fraction of the longest
/// tube in front of the plate), at a round probe force fixed per recording.
const ELLIPSOID: f64 = 0.12;

/// Arrow scales [m per N, m per N·m, m per N/m] for a scene.
#[derive(Debug, Clone, Copy)]
pub struct Scales {
    force: f64,
    moment: f64,
    weight: f64,
    /// Half the robot's reach \[m\].
    reach: f64,
}

impl Scales {
    /// From the scene's loads at full scale.
    pub fn of(scene: &Scene) -> Option<Scales> {
        let loads = scene.loads.as_ref()?;
        let reach = scene.robot.tubes().iter().map(|t| t.length()).fold(0.0, f64::max) * 0.5;
        let per = |mag: f64, frac: f64| if mag > 0.0 { frac * reach / mag } else { 0.0 };
        let weight = loads.distributed.iter().map(|w| w.norm()).fold(0.0, f64::max);
        let force = loads.tip_force.norm();
        Some(Scales {
            force: per(force, FORCE_ARROW),
            moment: per(loads.tip_moment.norm(), FORCE_ARROW),
            weight: per(weight, WEIGHT_ARROW),
            reach,
        })
    }

    /// The probe force \[N\] of the compliance ellipsoid for a largest tip compliance `c_max`
    /// [m/N]: a 1, 2 or 5 × 10^k N force that moves the tip about `ELLIPSOID` (12 %) of the reach.
    pub fn probe(&self, c_max: f64) -> f64 {
        let raw = ELLIPSOID * self.reach / c_max.max(1e-12);
        let mag = 10f64.powf(raw.log10().floor());
        [5.0, 2.0, 1.0].iter().map(|f| f * mag).find(|p| *p <= raw).unwrap_or(mag)
    }
}

/// An arrow at `path`, its label on a point just past the head (`path/label`).
fn arrow(
    rec: &RecordingStream,
    path: &str,
    (origin, v): (&Vector3<f64>, Vector3<f64>),
    color: [u8; 3],
    label: String,
) -> RecResult<()> {
    rec.log(
        path,
        &rerun::Arrows3D::from_vectors([f32v(&v)])
            .with_origins([f32v(origin)])
            .with_colors([color])
            .with_radii([rerun::Radius::new_ui_points(2.5)]),
    )?;
    let at = origin + v * 1.12;
    rec.log(
        format!("{path}/label"),
        &rerun::Points3D::new([f32v(&at)])
            .with_colors([color])
            .with_radii([rerun::Radius::new_ui_points(0.5)])
            .with_labels([label])
            .with_show_labels(true),
    )
}

/// The points the camera must see besides the backbones: the arrow heads.
pub fn extent(scales: &Scales, l: &LoadedStep) -> Vec<Vector3<f64>> {
    let tip = l.equilibrium.equilibrium.shape.tip_position();
    vec![tip + l.loads.tip_force * scales.force, tip + l.loads.tip_moment * scales.moment]
}

/// Logs the loads of one step; `probe` is the recording's compliance probe force \[N\], chosen at
/// the first loaded step ([`Scales::probe`]).
pub fn step(
    rec: &RecordingStream,
    scene: &Scene,
    scales: &Scales,
    probe: &mut Option<f64>,
    l: &LoadedStep,
) -> RecResult<()> {
    let eq = &l.equilibrium.equilibrium;
    let sh = &eq.shape;
    let tip = sh.tip_position();
    let f = l.loads.tip_force;
    if f.norm() > 0.0 {
        let label = format!("tip force {:.3} N ({:.3}, {:.3}, {:.3})", f.norm(), f.x, f.y, f.z);
        arrow(rec, paths::LOAD_FORCE, (&tip, f * scales.force), LOAD_FORCE, label)?;
    } else {
        rec.log(paths::LOAD_FORCE, &rerun::Clear::recursive())?;
    }
    let m = l.loads.tip_moment;
    if m.norm() > 0.0 {
        let label = format!("tip moment {:.4} N·m ({:.4}, {:.4}, {:.4})", m.norm(), m.x, m.y, m.z);
        arrow(rec, paths::LOAD_MOMENT, (&tip, m * scales.moment), LOAD_MOMENT, label)?;
    } else {
        rec.log(paths::LOAD_MOMENT, &rerun::Clear::recursive())?;
    }
    weights(rec, scene, scales, l)?;
    // Compliance: the tip displacements C_p f for |f| ≤ probe, an ellipsoid with the singular
    // values of C_p (times the probe force) along its left singular vectors.
    let svd = l.equilibrium.sensitivity.position_compliance().map(|c| c.svd(true, false));
    if let Some((mut u, sv)) = svd.and_then(|d| d.u.map(|u| (u, d.singular_values))) {
        let probe = *probe.get_or_insert_with(|| scales.probe(sv.max()));
        if u.determinant() < 0.0 {
            u.column_mut(2).neg_mut();
        }
        let q = UnitQuaternion::from_matrix(&u);
        let half = sv * probe;
        let c = q.coords;
        rec.log(
            paths::COMPLIANCE,
            &rerun::Ellipsoids3D::from_centers_and_half_sizes([f32v(&tip)], [f32v(&half)])
                .with_quaternions([rerun::Quaternion::from_xyzw([c.x as f32, c.y as f32, c.z as f32, c.w as f32])])
                .with_colors([rerun::Color::from_unmultiplied_rgba(255, 255, 255, 140)])
                .with_line_radii([rerun::Radius::new_ui_points(0.5)])
                .with_labels([format!(
                    "compliance: {} N moves the tip {:.2} / {:.2} / {:.2} mm",
                    crate::units::number(probe),
                    half[0] * 1e3,
                    half[1] * 1e3,
                    half[2] * 1e3
                )])
                .with_show_labels(true),
        )?;
    } else {
        rec.log(paths::COMPLIANCE, &rerun::Clear::recursive())?;
    }
    match &l.unloaded {
        Some(u) => {
            // The last comparison slot of the dash pattern.
            let slots = super::robot::dash_slots(scene);
            rec.log(
                paths::UNLOADED,
                &super::robot::dashed(scene, &u.shape, UNLOADED, (slots - 2, slots))
                    .with_labels(["bending + torsion without load (same inputs)"])
                    .with_show_labels(false),
            )?;
        }
        None => rec.log(paths::UNLOADED, &rerun::Clear::flat())?,
    }
    Ok(())
}

/// The weight per length along the backbone, every `frame_spacing`, one label.
fn weights(rec: &RecordingStream, scene: &Scene, scales: &Scales, l: &LoadedStep) -> RecResult<()> {
    let sh = &l.equilibrium.equilibrium.shape;
    let (mut origins, mut vectors) = (Vec::new(), Vec::new());
    let mut next = 0.0;
    let mut largest: f64 = 0.0;
    for k in 0..sh.s.len() {
        if sh.s[k] + 1e-12 < next {
            continue;
        }
        next = sh.s[k] + scene.frame_spacing;
        let w = l.loads.line_force(&sh.tube_tips, sh.s[k]);
        if w.norm() > 0.0 {
            largest = largest.max(w.norm());
            origins.push(f32v(&sh.position[k]));
            vectors.push(f32v(&(w * scales.weight)));
        }
    }
    if origins.is_empty() {
        return rec.log(paths::LOAD_WEIGHT, &rerun::Clear::flat());
    }
    let labels: Vec<String> = (0..origins.len())
        .map(|i| if i == 0 { format!("weight per length, at most {:.4} N/m", largest) } else { String::new() })
        .collect();
    rec.log(
        paths::LOAD_WEIGHT,
        &rerun::Arrows3D::from_vectors(vectors)
            .with_origins(origins)
            .with_colors([LOAD_WEIGHT])
            .with_radii([rerun::Radius::new_ui_points(1.0)])
            .with_labels(labels),
    )
}
