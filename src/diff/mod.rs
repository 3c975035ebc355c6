//! What changed between two runs of a scene, physics first: per model the largest tip
//! displacement over the steps, equilibria added or lost, stability labels that changed; snaps
//! that moved or appeared; marker errors that changed; the scene parameters that differ. Both
//! runs are first reduced to a [`Digest`] — from a `solve --format json` report ([`report`]) or
//! from a recording ([`recording`], streamed) — so either kind compares with either.

pub mod recording;
pub mod render;
pub mod report;

use std::collections::BTreeMap;

/// What a run says, per step, that a reviewer compares. Steps are keyed by their index.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Digest {
    /// Scene name.
    pub scene: String,
    /// What it was read from ("report", "recording").
    pub source: &'static str,
    /// Unit of the swept input as displayed (sweeps), e.g. "deg".
    pub input_unit: Option<String>,
    /// Per model name.
    pub models: BTreeMap<String, Trace>,
    /// Snaps: (step, input value at the fold \[SI\]).
    pub snaps: Vec<(i64, f64)>,
    /// The scene file's keys and values as written (absent in older recordings).
    pub parameters: Option<BTreeMap<String, String>>,
    /// What this digest could not read (said in the comparison).
    pub gaps: Vec<String>,
}

/// One model's steps.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Trace {
    /// Tip of the selected equilibrium \[m\].
    pub tips: BTreeMap<i64, [f64; 3]>,
    /// Number of equilibria found.
    pub equilibria: BTreeMap<i64, usize>,
    /// Stability label of the selected equilibrium.
    pub stable: BTreeMap<i64, bool>,
    /// Tip error against the markers \[mm\].
    pub marker_error_mm: BTreeMap<i64, f64>,
}

/// How much may change before it counts as a difference.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Thresholds {
    /// Tip displacement \[m\].
    pub tip: f64,
    /// Snap location, in the sweep's displayed unit (deg, mm, or the load scale).
    pub snap: f64,
    /// Marker tip error \[mm\].
    pub marker_mm: f64,
}

impl Default for Thresholds {
    fn default() -> Self {
        Thresholds { tip: 1e-9, snap: 1e-6, marker_mm: 1e-6 }
    }
}

/// One model's changes.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelChange {
    /// Model name.
    pub model: String,
    /// Largest tip displacement over the steps both runs have \[m\], and its step.
    pub max_tip: Option<(f64, i64)>,
    /// Steps only one run has: (only old, only new).
    pub unmatched_steps: (usize, usize),
    /// Steps whose number of equilibria changed: (step, old, new).
    pub equilibria: Vec<(i64, usize, usize)>,
    /// Steps whose selected equilibrium's stability changed: (step, old, new).
    pub labels: Vec<(i64, bool, bool)>,
    /// Largest change of the marker tip error \[mm\], and its step.
    pub marker: Option<(f64, i64)>,
}

/// A snap that moved, appeared or went away.
#[derive(Debug, Clone, PartialEq)]
pub enum SnapChange {
    /// The k-th snap moved by `by` (displayed unit).
    Moved {
        /// Position in sweep order.
        k: usize,
        /// Old and new location (displayed unit).
        at: (f64, f64),
    },
    /// A snap only the new run has (displayed unit).
    Appeared(f64),
    /// A snap only the old run has (displayed unit).
    Lost(f64),
}

/// Everything that changed in one scene.
#[derive(Debug, Clone, PartialEq)]
pub struct SceneChange {
    /// Scene name (the new run's).
    pub scene: String,
    /// Per model both runs have.
    pub models: Vec<ModelChange>,
    /// Models only one run has: (only old, only new).
    pub unmatched_models: (Vec<String>, Vec<String>),
    /// Snaps beyond the threshold.
    pub snaps: Vec<SnapChange>,
    /// Parameters that differ: (key, old, new).
    pub parameters: Vec<(String, Option<String>, Option<String>)>,
    /// What could not be compared.
    pub notes: Vec<String>,
    /// Whether anything changed beyond the thresholds.
    pub differs: bool,
}

/// A value in SI of the swept input shown in its displayed unit (the scene's unit key).
fn displayed(unit: Option<&str>, si: f64) -> f64 {
    unit.and_then(crate::units::Unit::from_key).map_or(si, |u| u.from_si(si))
}

fn max_change<V>(a: &BTreeMap<i64, V>, b: &BTreeMap<i64, V>, d: impl Fn(&V, &V) -> f64) -> Option<(f64, i64)> {
    a.iter().filter_map(|(k, x)| b.get(k).map(|y| (d(x, y), *k))).fold(None, |best, (v, k)| match best {
        Some((bv, _)) if bv >= v => best,
        _ => Some((v, k)),
    })
}

/// Compares two digests of the same scene.
pub fn compare(old: &Digest, new: &Digest, th: &Thresholds) -> SceneChange {
    let mut notes: Vec<String> = old.gaps.iter().map(|g| format!("old: {g}")).collect();
    notes.extend(new.gaps.iter().map(|g| format!("new: {g}")));
    if old.scene != new.scene {
        notes.push(format!("the scenes are named differently: {:?} and {:?}", old.scene, new.scene));
    }
    let mut models = Vec::new();
    for (name, a) in &old.models {
        let Some(b) = new.models.get(name) else { continue };
        let only =
            |x: &BTreeMap<i64, [f64; 3]>, y: &BTreeMap<i64, [f64; 3]>| x.keys().filter(|k| !y.contains_key(k)).count();
        let pairs = |x: &BTreeMap<i64, usize>, y: &BTreeMap<i64, usize>| {
            x.iter().filter_map(|(k, v)| y.get(k).filter(|w| *w != v).map(|w| (*k, *v, *w))).collect::<Vec<_>>()
        };
        let labels =
            a.stable.iter().filter_map(|(k, v)| b.stable.get(k).filter(|w| *w != v).map(|w| (*k, *v, *w))).collect();
        models.push(ModelChange {
            model: name.clone(),
            max_tip: max_change(&a.tips, &b.tips, |x, y| {
                ((x[0] - y[0]).powi(2) + (x[1] - y[1]).powi(2) + (x[2] - y[2]).powi(2)).sqrt()
            }),
            unmatched_steps: (only(&a.tips, &b.tips), only(&b.tips, &a.tips)),
            equilibria: pairs(&a.equilibria, &b.equilibria),
            labels,
            marker: max_change(&a.marker_error_mm, &b.marker_error_mm, |x, y| (x - y).abs()),
        });
    }
    let unmatched_models = (
        old.models.keys().filter(|m| !new.models.contains_key(*m)).cloned().collect::<Vec<_>>(),
        new.models.keys().filter(|m| !old.models.contains_key(*m)).cloned().collect::<Vec<_>>(),
    );
    let unit = new.input_unit.as_deref().or(old.input_unit.as_deref());
    let mut snaps = Vec::new();
    for k in 0..old.snaps.len().max(new.snaps.len()) {
        match (old.snaps.get(k), new.snaps.get(k)) {
            (Some(a), Some(b)) => {
                let at = (displayed(unit, a.1), displayed(unit, b.1));
                if (at.0 - at.1).abs() > th.snap {
                    snaps.push(SnapChange::Moved { k, at });
                }
            }
            (None, Some(b)) => snaps.push(SnapChange::Appeared(displayed(unit, b.1))),
            (Some(a), None) => snaps.push(SnapChange::Lost(displayed(unit, a.1))),
            (None, None) => {}
        }
    }
    let parameters = match (&old.parameters, &new.parameters) {
        (Some(a), Some(b)) => {
            let keys: std::collections::BTreeSet<&String> = a.keys().chain(b.keys()).collect();
            keys.into_iter()
                .filter(|k| a.get(*k) != b.get(*k))
                .map(|k| ((*k).clone(), a.get(k).cloned(), b.get(k).cloned()))
                .collect()
        }
        _ => {
            notes.push("scene parameters: not recorded in both runs (older recordings lack them)".into());
            Vec::new()
        }
    };
    let model_differs = models.iter().any(|m| {
        m.max_tip.is_some_and(|(d, _)| d > th.tip)
            || m.unmatched_steps != (0, 0)
            || !m.equilibria.is_empty()
            || !m.labels.is_empty()
            || m.marker.is_some_and(|(d, _)| d > th.marker_mm)
    });
    let differs = model_differs
        || !unmatched_models.0.is_empty()
        || !unmatched_models.1.is_empty()
        || !snaps.is_empty()
        || !parameters.is_empty();
    SceneChange { scene: new.scene.clone(), models, unmatched_models, snaps, parameters, notes, differs }
}
