//! What a user sees, read back from the recordings the binary writes: no drawn backbone hidden
//! inside another, every plot's range around its data with a margin, no NaN in any text, data in
//! every view the layout names, and the same views for every `--until-step` of a sweep. Every
//! shipped scene, plus a three-tube rotation sweep that snaps, a tip-moment sweep and a β sweep.

mod common;

use cannula::recording::paths;
use common::{parse_scene_file, repo, scratch};
use rerun::external::re_log_encoding::DecoderApp;
use rerun::external::re_sdk_types::blueprint::archetypes::{ScalarAxis, TimeAxis, ViewBlueprint};
use rerun::external::re_sdk_types::blueprint::components::{ViewClass, ViewOrigin};
use rerun::log::{Chunk, LogMsg};
use rerun::StoreKind;
use std::collections::BTreeMap;
use std::io::BufReader;
use std::path::{Path, PathBuf};
use std::process::Command;

/// A recording read back: the recording store's chunks and the last blueprint sent.
struct Recording {
    chunks: Vec<Chunk>,
    blueprint: Vec<Chunk>,
}

fn render(scene: &Path, out: &Path, until: Option<usize>) -> Recording {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_cannula"));
    cmd.arg("render").arg(scene).arg("-o").arg(out);
    if let Some(k) = until {
        cmd.args(["--until-step", &k.to_string()]);
    }
    let o = cmd.output().unwrap();
    assert!(o.status.success(), "{}: {}", scene.display(), String::from_utf8_lossy(&o.stderr));
    let decoder = DecoderApp::decode_eager(BufReader::new(std::fs::File::open(out).unwrap())).unwrap();
    let (mut chunks, mut blueprint, mut group) = (Vec::new(), Vec::new(), Vec::new());
    for msg in decoder {
        match msg.unwrap() {
            LogMsg::ArrowMsg(id, a) if id.kind() == StoreKind::Recording => {
                chunks.push(Chunk::from_arrow_msg(&a).unwrap())
            }
            LogMsg::ArrowMsg(_, a) => group.push(Chunk::from_arrow_msg(&a).unwrap()),
            LogMsg::BlueprintActivationCommand(_) => blueprint = std::mem::take(&mut group),
            _ => {}
        }
    }
    Recording { chunks, blueprint }
}

/// The views of the layout: (class, origin, view entity path).
fn views(r: &Recording) -> Vec<(String, String, String)> {
    let mut v = Vec::new();
    for c in &r.blueprint {
        let class: Option<ViewClass> =
            c.component_mono(ViewBlueprint::descriptor_class_identifier().component, 0).and_then(|r| r.ok());
        let origin: Option<ViewOrigin> =
            c.component_mono(ViewBlueprint::descriptor_space_origin().component, 0).and_then(|r| r.ok());
        if let (Some(class), Some(origin)) = (class, origin) {
            let o = origin.0.to_string().trim_start_matches('/').to_string();
            v.push((class.0.to_string(), o, c.entity_path().to_string()));
        }
    }
    v
}

fn under(path: &rerun::EntityPath, origin: &str) -> bool {
    let p = path.to_string();
    let p = p.trim_start_matches('/');
    p == origin || p.starts_with(&format!("{origin}/"))
}

/// Every text of the recording (documents, logs, labels, series names).
fn texts(r: &Recording) -> Vec<String> {
    let mut out = Vec::new();
    for c in &r.chunks {
        for d in c.component_descriptors() {
            let t = d.component_type.map(|t| t.to_string()).unwrap_or_default();
            if t.ends_with("components.Text") {
                for b in c.iter_component::<rerun::components::Text>(d.component) {
                    out.extend(b.iter().map(|t| t.as_str().to_string()));
                }
            } else if t.ends_with("components.Name") {
                for b in c.iter_component::<rerun::components::Name>(d.component) {
                    out.extend(b.iter().map(|t| t.as_str().to_string()));
                }
            }
        }
    }
    out
}

/// (time or None for static, value) of every scalar under `origin`.
fn scalars(r: &Recording, origin: &str, timeline: &str) -> Vec<(Option<i64>, f64)> {
    let id = rerun::Scalars::descriptor_scalars().component;
    let tl = rerun::TimelineName::try_new(timeline).unwrap();
    let mut out = Vec::new();
    for c in r.chunks.iter().filter(|c| under(c.entity_path(), origin)) {
        let times: Vec<i64> = c.iter_component_indices(tl, id).map(|(t, _)| t.as_i64()).collect();
        let values: Vec<f64> = c
            .iter_component::<rerun::components::Scalar>(id)
            .flat_map(|b| b.iter().map(|s| s.0 .0).collect::<Vec<_>>())
            .collect();
        for (k, v) in values.into_iter().enumerate() {
            out.push((times.get(k).copied(), v));
        }
    }
    out
}

/// The time panel's timeline of the layout.
fn panel_timeline(r: &Recording) -> String {
    use rerun::external::re_sdk_types::blueprint::archetypes::TimePanelBlueprint;
    for c in &r.blueprint {
        let t: Option<rerun::external::re_sdk_types::blueprint::components::TimelineName> =
            c.component_mono(TimePanelBlueprint::descriptor_timeline().component, 0).and_then(|r| r.ok());
        if let Some(t) = t {
            return t.0.to_string();
        }
    }
    panic!("no time panel timeline in the blueprint")
}

fn blueprint_of<'a>(r: &'a Recording, view: &str, what: &str) -> Option<&'a Chunk> {
    r.blueprint.iter().find(|c| {
        c.entity_path().to_string().trim_start_matches('/') == format!("{}/{what}", view.trim_start_matches('/'))
    })
}

/// Every plot's y range holds its data with a margin, and its x range every step.
fn check_plot_ranges(name: &str, r: &Recording) {
    let timeline = panel_timeline(r);
    for (class, origin, view) in views(r) {
        if class != "TimeSeries" {
            continue;
        }
        let data = scalars(r, &origin, &timeline);
        assert!(!data.is_empty(), "{name}: plot {origin} has no data on {timeline}");
        if let Some(c) = blueprint_of(r, &view, "ScalarAxis") {
            let range: rerun::components::Range1D =
                c.component_mono(ScalarAxis::descriptor_range().component, 0).and_then(|r| r.ok()).unwrap();
            let [lo, hi] = range.0 .0;
            let margin = 0.02 * (hi - lo);
            for (_, v) in &data {
                assert!(
                    *v >= lo + margin && *v <= hi - margin,
                    "{name}: {origin}: {v} not inside [{lo}, {hi}] with a margin"
                );
            }
        }
        let c = blueprint_of(r, &view, "TimeAxis").unwrap_or_else(|| panic!("{name}: {origin} has no x range"));
        let range: rerun::external::re_sdk_types::blueprint::components::TimeRange =
            c.component_mono(TimeAxis::descriptor_view_range().component, 0).and_then(|r| r.ok()).unwrap();
        use rerun::datatypes::TimeRangeBoundary::Absolute;
        let (Absolute(a), Absolute(b)) = (range.0.start, range.0.end) else {
            panic!("{name}: {origin}: relative x range")
        };
        for (t, _) in &data {
            let t = t.unwrap_or_else(|| panic!("{name}: {origin}: data off the {timeline} timeline"));
            assert!(t > a.0 && t < b.0, "{name}: {origin}: step {t} not inside the x range [{}, {}]", a.0, b.0);
        }
    }
}

/// Every drawn chart (profiles, hysteresis) keeps its lines inside its box.
fn check_charts(name: &str, r: &Recording) {
    let id = rerun::LineStrips2D::descriptor_strips().component;
    for (class, origin, _) in views(r) {
        if class != "2D" || !(origin.starts_with("profiles/") || origin == paths::HYSTERESIS) {
            continue;
        }
        let axes =
            r.chunks.iter().find(|c| under(c.entity_path(), &origin) && c.entity_path().to_string().ends_with("/axes"));
        let axes = axes.unwrap_or_else(|| panic!("{name}: {origin} has no axes"));
        let corner = axes.iter_component::<rerun::components::LineStrip2D>(id).next().unwrap()[0].0[2];
        let (w, h) = (corner.x(), corner.y());
        for c in r.chunks.iter().filter(|c| under(c.entity_path(), &origin)) {
            let p = c.entity_path().to_string();
            if ["axes", "ticks", "titles", "legend"].iter().any(|s| p.ends_with(s)) {
                continue;
            }
            for batch in c.iter_component::<rerun::components::LineStrip2D>(id) {
                for s in batch.iter() {
                    for q in &s.0 {
                        let ok = q.x() >= -1e-3 && q.x() <= w + 1e-3 && q.y() >= -1e-3 && q.y() <= h + 1e-3;
                        assert!(ok, "{name}: {p}: point ({}, {}) outside the box {w} × {h}", q.x(), q.y());
                    }
                }
            }
        }
    }
}

/// Every view the layout names has data.
fn check_views_have_data(name: &str, r: &Recording) {
    for (class, origin, _) in views(r) {
        let has = r.chunks.iter().any(|c| {
            under(c.entity_path(), &origin)
                && c.component_descriptors().any(|d| !d.component.as_str().contains("Clear"))
        });
        assert!(has, "{name}: the {class} view of {origin} has no data");
    }
}

/// One drawn backbone at one step: its strips and radii [m].
type Drawn = Vec<(Vec<[f32; 3]>, f32)>;

/// The drawn backbones (3D line strips under `world/`) at each step of the step timeline.
fn backbones(r: &Recording) -> BTreeMap<i64, BTreeMap<String, Drawn>> {
    let tl = rerun::TimelineName::try_new(step_timeline(r)).unwrap();
    let sid = rerun::LineStrips3D::descriptor_strips().component;
    let rid = rerun::LineStrips3D::descriptor_radii().component;
    let mut out: BTreeMap<i64, BTreeMap<String, Drawn>> = BTreeMap::new();
    for c in &r.chunks {
        let p = c.entity_path().to_string();
        let p = p.trim_start_matches('/');
        let drawn =
            p.ends_with("/backbone") || p.contains("/others/") || p == paths::UNLOADED || p == paths::SNAP_SHAPE;
        if !drawn {
            continue;
        }
        let times: Vec<i64> = c.iter_component_indices(tl, sid).map(|(t, _)| t.as_i64()).collect();
        let radii: Vec<Vec<f32>> =
            c.iter_component::<rerun::components::Radius>(rid).map(|b| b.iter().map(|r| r.0 .0).collect()).collect();
        for (k, batch) in c.iter_component::<rerun::components::LineStrip3D>(sid).enumerate() {
            let rs = radii.get(k).cloned().unwrap_or_default();
            let strips: Drawn = batch
                .iter()
                .enumerate()
                .map(|(i, s)| {
                    (s.0.iter().map(|q| [q.x(), q.y(), q.z()]).collect(), *rs.get(i).or(rs.last()).unwrap_or(&0.0))
                })
                .collect();
            out.entry(times[k]).or_default().insert(p.to_string(), strips);
        }
    }
    out
}

fn step_timeline(r: &Recording) -> String {
    for t in ["step", "config"] {
        let tl = rerun::TimelineName::try_new(t).unwrap();
        if r.chunks.iter().any(|c| c.timelines().contains_key(&tl)) {
            return t.to_string();
        }
    }
    panic!("no step timeline")
}

fn seg_dist(p: [f32; 3], a: [f32; 3], b: [f32; 3]) -> f32 {
    let ab = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
    let ap = [p[0] - a[0], p[1] - a[1], p[2] - a[2]];
    let l2 = ab.iter().map(|v| v * v).sum::<f32>();
    let t = if l2 > 0.0 { (ab.iter().zip(&ap).map(|(x, y)| x * y).sum::<f32>() / l2).clamp(0.0, 1.0) } else { 0.0 };
    (0..3).map(|i| (ap[i] - t * ab[i]).powi(2)).sum::<f32>().sqrt()
}

/// No drawn backbone is hidden inside the others: at every step, at least 15 % of each one's
/// vertices lie outside every other drawn tube it would sit inside (a vertex of A is hidden by
/// B where its distance to B plus A's radius is at most B's radius), unless the two are the
/// same shape (every vertex within 1 µm). Radii are in metres (no screen-size radii).
fn check_not_hidden(name: &str, r: &Recording) {
    for (t, drawn) in backbones(r) {
        for (a, sa) in &drawn {
            let pts: Vec<([f32; 3], f32)> = sa.iter().flat_map(|(s, r)| s.iter().map(move |p| (*p, *r))).collect();
            assert!(sa.iter().all(|(_, r)| *r > 0.0), "{name}: {a} at step {t}: radii must be in metres");
            if pts.is_empty() {
                continue;
            }
            let stride = (pts.len() / 120).max(1);
            let sample: Vec<_> = pts.iter().step_by(stride).collect();
            let mut hidden = 0;
            for (p, ra) in &sample {
                let covered = drawn
                    .iter()
                    .filter(|(b, _)| *b != a)
                    .any(|(_, sb)| sb.iter().any(|(s, rb)| s.windows(2).any(|w| seg_dist(*p, w[0], w[1]) + ra <= *rb)));
                hidden += usize::from(covered);
            }
            let same = |sb: &Drawn| {
                let q: Vec<[f32; 3]> = sb.iter().flat_map(|(s, _)| s.iter().copied()).collect();
                q.len() == pts.len() && q.iter().zip(&pts).all(|(x, (y, _))| (0..3).all(|i| (x[i] - y[i]).abs() < 1e-6))
            };
            let twin = drawn.iter().any(|(b, sb)| b != a && same(sb));
            let visible = 1.0 - hidden as f64 / sample.len() as f64;
            assert!(twin || visible >= 0.15, "{name}: {a} at step {t}: only {:.0} % visible", 100.0 * visible);
        }
    }
}

fn check_texts(name: &str, r: &Recording) {
    let all = texts(r);
    assert!(!all.is_empty());
    for t in &all {
        assert!(!t.contains("NaN") && !t.contains("nan J") && !t.contains("inf J"), "{name}: a text with NaN: {t}");
    }
}

fn check(name: &str, r: &Recording) {
    check_texts(name, r);
    check_views_have_data(name, r);
    check_plot_ranges(name, r);
    check_charts(name, r);
    check_not_hidden(name, r);
}

/// Scenes beyond the shipped ones: a three-tube rotation sweep that snaps, a tip-moment sweep,
/// and a β sweep of the snapping pair.
fn extra_scenes(dir: &Path) -> Vec<PathBuf> {
    let three = std::fs::read_to_string(repo("scenes/three-tube.toml")).unwrap();
    let start = three.find("configurations = [").unwrap();
    let three = format!(
        "{}sweep = {{ input = \"alpha\", tube = \"inner\", unit = \"deg\", from = 0.0, to = 360.0, step = 10.0, back = true }}\n",
        &three[..start]
    )
    .replace("curvature_per_mm = 0.0167", "curvature_per_mm = 0.03")
    .replace("curved_length_mm = 70.0", "curved_length_mm = 120.0");
    let load = std::fs::read_to_string(repo("scenes/tip-load.toml")).unwrap();
    let moment = load.replace("tip_force_n = [0.3, 0.0, 0.0]", "tip_moment_nm = [0.05, 0.0, 0.0]");
    let snap = std::fs::read_to_string(repo("scenes/snap-sweep.toml")).unwrap();
    let sweep = snap.lines().find(|l| l.starts_with("sweep =")).unwrap();
    let beta = snap.replace(
        sweep,
        "sweep = { input = \"beta\", tube = \"inner\", unit = \"mm\", from = -208.5, to = -170.0, step = 2.0, back = true }",
    );
    [("three-snap", three), ("tip-moment", moment), ("beta-sweep", beta)]
        .into_iter()
        .map(|(n, t)| {
            let p = dir.join(format!("{n}.toml"));
            std::fs::write(&p, t).unwrap();
            p
        })
        .collect()
}

#[test]
fn what_the_viewer_shows_is_what_the_recording_means() {
    let dir = scratch("all");
    let mut scenes: Vec<PathBuf> = std::fs::read_dir(repo("scenes"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    scenes.sort();
    scenes.extend(extra_scenes(&dir));
    let mut snapped = false;
    for path in scenes {
        let scene = parse_scene_file(&path);
        if scene.markers.is_some() && !repo("../shared/data").exists() {
            eprintln!("skipping {}: it needs ../shared/data, which is absent", path.display());
            continue;
        }
        let r = render(&path, &dir.join(format!("{}.rrd", scene.name)), None);
        check(&scene.name, &r);
        snapped |= r.chunks.iter().any(|c| c.entity_path().to_string().trim_start_matches('/') == paths::SNAP_SHAPE);
    }
    assert!(snapped, "some scene snaps (the snap markers are checked)");
}

/// `--until-step` recordings of one sweep have the same views, so their pictures compare.
#[test]
fn until_step_keeps_the_layout() {
    let dir = scratch("until");
    let scene = repo("scenes/snap-sweep.toml");
    let layout = |r: &Recording| -> Vec<(String, String)> {
        let mut v: Vec<(String, String)> = views(r).into_iter().map(|(c, o, _)| (c, o)).collect();
        v.sort();
        v
    };
    let full = layout(&render(&scene, &dir.join("full.rrd"), None));
    for k in [0, 100, 140] {
        let r = render(&scene, &dir.join(format!("{k}.rrd")), Some(k));
        assert_eq!(layout(&r), full, "--until-step {k}");
        check(&format!("snap-sweep --until-step {k}"), &r);
    }
}

/// An input plot of a list starts where the run starts: the three-tube list turns the middle
/// tube from its second entry and the inner tube from its third, and both lines hold every
/// entry's α as the scene file writes it, from the first.
#[test]
fn list_input_plots_start_at_the_first_entry() {
    let dir = scratch("inputs");
    let r = render(&repo("scenes/three-tube.toml"), &dir.join("three-tube.rrd"), None);
    let got = |tube: &str| {
        let mut v = scalars(&r, &paths::input_plot("alpha_deg", tube), "config");
        v.sort_by_key(|(t, _)| *t);
        v
    };
    assert_eq!(got("middle"), vec![(Some(0), 0.0), (Some(1), 90.0), (Some(2), 90.0), (Some(3), 180.0)]);
    assert_eq!(got("inner"), vec![(Some(0), 0.0), (Some(1), 0.0), (Some(2), 180.0), (Some(3), 90.0)]);
    assert!(got("outer").is_empty(), "the outer tube is never turned: no plot");
}
