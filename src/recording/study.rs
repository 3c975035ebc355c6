//! The recording of a study: the reachable tip cloud coloured by stability margin (or, when the
//! study counted them, by the number of equilibria) and, for design studies, the design plane
//! coloured by whether a full turn of the innermost tube snaps. Metres, Z up; one frame
//! (the `study` timeline at 0): a study has no time.

use super::blueprint::{self, Writer};
use super::chart::Chart;
use super::RecResult;
use crate::study::Block;
use rerun::external::re_sdk_types::blueprint::components as bpc;
use rerun::RecordingStream;

/// Entity of the tip cloud.
pub const TIPS: &str = "study/tips";
/// Entity of the plate (origin) marker.
pub const PLATE: &str = "study/plate";
/// Entity of the design plane.
pub const DESIGN: &str = "design/points";
/// Entity of the legend.
pub const LEGEND: &str = "study/legend";

/// Most rows a study recording draws (about 60 MB of points: more than the viewer shows usefully).
pub const MAX_TIPS: u64 = 2_000_000;

/// What the recording keeps of each row (a few bytes: a shard of 10⁶ rows fits in memory).
#[derive(Debug, Clone, Default)]
pub struct Cloud {
    /// Tip positions \[m\].
    pub tips: Vec<[f32; 3]>,
    /// Stability margin (smallest det ∂α/∂ψ_tip; ≤ 0: unstable).
    pub margin: Vec<f32>,
    /// Number of equilibria, when counted.
    pub equilibria: Vec<Option<u32>>,
    /// First two design values \[SI\], when the study has design axes.
    pub design: Vec<[f32; 2]>,
    /// Snap-free flag: the design test for two tubes, else the per-row turn, when checked.
    pub snap_free: Vec<Option<bool>>,
    /// The flags come from the two-tube design test.
    pub design_test: bool,
}

impl Cloud {
    /// Adds a block of rows.
    pub fn extend(&mut self, block: &Block) {
        for e in block {
            let p = e.row.solution.tip.position;
            self.tips.push([p.x as f32, p.y as f32, p.z as f32]);
            let s = e.row.solution.stability;
            self.margin.push(if s.stable { s.min_measure as f32 } else { s.min_measure.min(0.0) as f32 });
            self.equilibria.push(e.equilibria);
            if !e.input.design.is_empty() {
                let d = &e.input.design;
                self.design.push([d[0] as f32, d.get(1).copied().unwrap_or(0.0) as f32]);
            }
            self.design_test = e.design_snap_free.is_some();
            self.snap_free.push(e.design_snap_free.or(e.snap_free));
        }
    }
}

/// Colour of a stability margin: red at or below 0 (unstable), through yellow, to blue at 1
/// (torsionally rigid behaviour).
pub fn margin_colour(m: f32) -> [u8; 4] {
    if m <= 0.0 {
        return [220, 30, 30, 255];
    }
    let t = m.clamp(0.0, 1.0);
    let lerp = |a: f32, b: f32, u: f32| (a + (b - a) * u) as u8;
    if t < 0.5 {
        let u = t / 0.5;
        [lerp(230.0, 240.0, u), lerp(80.0, 200.0, u), lerp(30.0, 40.0, u), 255]
    } else {
        let u = (t - 0.5) / 0.5;
        [lerp(240.0, 40.0, u), lerp(200.0, 110.0, u), lerp(40.0, 220.0, u), 255]
    }
}

/// Colour of an equilibrium count: 1 blue, 2 orange, 3 or more red.
pub fn count_colour(n: u32) -> [u8; 4] {
    match n {
        0 | 1 => [40, 110, 220, 255],
        2 => [240, 150, 30, 255],
        _ => [220, 30, 30, 255],
    }
}

/// Entity of the current design's tips (design studies: on the `design` timeline).
pub const DESIGN_TIPS: &str = "study/design_tips";
/// Entity of the design-plane cursor on the current design.
pub const DESIGN_CURSOR: &str = "design/current";
/// Entity of the colour scale.
pub const SCALE: &str = "scale";

/// The designs of a cloud in order of first appearance, and each row's design index.
fn designs(cloud: &Cloud) -> (Vec<[f32; 2]>, Vec<usize>) {
    let mut list: Vec<[f32; 2]> = Vec::new();
    let mut index = Vec::with_capacity(cloud.design.len());
    let mut seen = std::collections::HashMap::new();
    for d in &cloud.design {
        let key = (d[0].to_bits(), d[1].to_bits());
        let k = *seen.entry(key).or_insert_with(|| {
            list.push(*d);
            list.len() - 1
        });
        index.push(k);
    }
    (list, index)
}

/// The colour scale: labelled swatches (margin from red ≤ 0 to blue ≥ 1, or the equilibrium
/// counts), in a small 2D view.
fn scale(rec: &RecordingStream, counted: bool) -> RecResult<usize> {
    let entries: Vec<([u8; 4], String)> = if counted {
        vec![
            (count_colour(1), "1 equilibrium".into()),
            (count_colour(2), "2".into()),
            (count_colour(3), "3 or more".into()),
        ]
    } else {
        [
            (-0.1_f32, "≤ 0 (unstable)"),
            (0.125, "0.125"),
            (0.25, "0.25"),
            (0.5, "0.5"),
            (0.75, "0.75"),
            (1.0, "≥ 1 (rigid)"),
        ]
        .into_iter()
        .map(|(m, l)| (margin_colour(m), format!("margin {l}")))
        .collect()
    };
    let pos: Vec<[f32; 2]> = (0..entries.len()).map(|k| [0.0, 2.0 * k as f32]).collect();
    rec.log_static(
        SCALE,
        &rerun::Points2D::new(pos)
            .with_colors(entries.iter().map(|e| rerun::Color::from_unmultiplied_rgba(e.0[0], e.0[1], e.0[2], e.0[3])))
            .with_radii([0.6])
            .with_labels(entries.iter().map(|e| e.1.clone()))
            .with_show_labels(true),
    )?;
    Ok(entries.len())
}

/// Logs the study and its layout. `axes`: the design columns (for the 2D view's title). A
/// design study puts each design on the `design` timeline: its tips drawn large in the margin
/// colours over every design's tips in faint grey, and a cursor on it in the design plane.
pub fn log(rec: &RecordingStream, title: &str, cloud: &Cloud, axes: &[String]) -> RecResult<()> {
    let counted = cloud.equilibria.iter().all(|e| e.is_some()) && !cloud.equilibria.is_empty();
    let colours: Vec<[u8; 4]> = if counted {
        cloud.equilibria.iter().map(|e| count_colour(e.unwrap_or(0))).collect()
    } else {
        cloud.margin.iter().map(|&m| margin_colour(m)).collect()
    };
    let (lo, hi) = bounds(&cloud.tips);
    let size = (0..3).map(|i| hi[i] - lo[i]).fold(0.0, f64::max).max(0.01);
    let radius = (size * 2e-3) as f32;
    let design = !cloud.design.is_empty();
    let timeline = if design { "design" } else { "study" };
    rec.set_time_sequence(timeline, 0);
    if design {
        let faint = rerun::Color::from_unmultiplied_rgba(150, 150, 150, 70);
        rec.log_static(
            TIPS,
            &rerun::Points3D::new(cloud.tips.iter().copied()).with_colors([faint]).with_radii([0.5 * radius]),
        )?;
    } else {
        rec.log(
            TIPS,
            &rerun::Points3D::new(cloud.tips.iter().copied()).with_colors(colours.clone()).with_radii([radius]),
        )?;
    }
    rec.log_static(
        PLATE,
        &rerun::Arrows3D::from_vectors([[0.0, 0.0, (0.1 * size) as f32]])
            .with_colors([[90, 90, 90, 255]])
            .with_labels(["plate, tangent +z"]),
    )?;
    let scale_entries = scale(rec, counted)?;
    let colouring = if counted {
        "**Colour: number of equilibria** — blue 1, orange 2, red 3 or more."
    } else {
        "**Colour: stability margin** (smallest det ∂α/∂ψ_tip along the backbone; 1 = torsionally \
         rigid, 0 = at a fold): red ≤ 0 (unstable), yellow 0.25, blue ≥ 1."
    };
    let mut legend = format!("# {title}\n\n{} tips (metres, plate frame, Z up). {colouring}\n", cloud.tips.len());
    if design {
        let (list, index) = designs(cloud);
        let chart = design_chart(cloud);
        // Each design's tips at its step of the design timeline.
        for (k, d) in list.iter().enumerate() {
            rec.set_time_sequence(timeline, k as i64);
            let rows: Vec<usize> = (0..index.len()).filter(|&r| index[r] == k).collect();
            rec.log(
                DESIGN_TIPS,
                &rerun::Points3D::new(rows.iter().map(|&r| cloud.tips[r]))
                    .with_colors(rows.iter().map(|&r| {
                        rerun::Color::from_unmultiplied_rgba(colours[r][0], colours[r][1], colours[r][2], 255)
                    }))
                    .with_radii([1.4 * radius]),
            )?;
            rec.log(
                DESIGN_CURSOR,
                &rerun::Points2D::new([chart.map(d[0] as f64, d[1] as f64)])
                    .with_colors([rerun::Color::from_rgb(250, 250, 250)])
                    .with_radii([2.0])
                    .with_labels([format!(
                        "design {k}: {} = {}, {} = {}",
                        axes[0],
                        d[0],
                        axes.get(1).map(String::as_str).unwrap_or("–"),
                        d[1]
                    )])
                    .with_show_labels(false),
            )?;
        }
        rec.set_time_sequence(timeline, 0);
        let flags: Vec<[u8; 4]> = cloud
            .snap_free
            .iter()
            .map(|f| match f {
                Some(true) => [40, 170, 60, 255],
                Some(false) => [220, 30, 30, 255],
                None => [150, 150, 150, 255],
            })
            .collect();
        let pts: Vec<[f32; 2]> = cloud.design.iter().map(|d| chart.map(d[0] as f64, d[1] as f64)).collect();
        rec.log_static(DESIGN, &rerun::Points2D::new(pts).with_colors(flags).with_radii([0.9]))?;
        let x_title = axes.first().map(String::as_str).unwrap_or("");
        let y_title = axes.get(1).map(String::as_str).unwrap_or("(one design axis)");
        chart.axes(rec, "design", x_title, y_title)?;
        let test = if cloud.design_test {
            "green = the design passes the closed form's snap-free test at that β (no α snaps), red = it can snap"
        } else {
            "green = a full turn of the innermost tube from that row meets no fold, red = it snaps, grey = not \
             checked (run with `--snap-check`)"
        };
        legend.push_str(&format!(
            "\n**Design plane** ({}): {test}. The white dot is the design on the time cursor (the \
             `design` timeline, {} designs): its tips are drawn large in the 3D view, every other \
             design's faint grey.\n",
            axes.join(" vs "),
            list.len()
        ));
    }
    rec.log_static(LEGEND, &rerun::TextDocument::from_markdown(legend))?;
    let camera = blueprint::camera(lo, hi);
    blueprint::store(rec, timeline, |w: &mut Writer| {
        let v3d = w.view_with_id(
            format!("view/{}", blueprint::id(blueprint::VIEW_3D)),
            "3D",
            "reachable tips (m, Z up)",
            "study",
        )?;
        blueprint::eye(w, &v3d, camera)?;
        let text = w.view("TextDocument", "legend", LEGEND)?;
        let key = w.view("2D", "colour", SCALE)?;
        w.bounds(&key, [-10.0, 10.0, -1.0, 2.0 * scale_entries as f64])?;
        let mut items = vec![v3d];
        let mut shares = vec![2.0];
        if design {
            let v = w.view(
                "2D",
                &format!("design plane: {} (x) vs {} (y)", axes[0], axes.get(1).map(String::as_str).unwrap_or("–")),
                "design",
            )?;
            w.bounds(&v, design_chart(cloud).bounds())?;
            items.push(v);
            shares.push(1.4);
        }
        let right = w.container(bpc::ContainerKind::Vertical, &[key, text], &[1.0, 2.0])?;
        items.push(right);
        shares.push(0.8);
        w.container_with(blueprint::ROOT, bpc::ContainerKind::Horizontal, &items, &shares)?;
        Ok(blueprint::ROOT)
    })
}

/// The box around the tips \[m\] (the camera frames the cloud, not the plate).
fn bounds(p: &[[f32; 3]]) -> ([f64; 3], [f64; 3]) {
    if p.is_empty() {
        return ([0.0; 3], [0.0; 3]);
    }
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for q in p {
        for i in 0..3 {
            lo[i] = lo[i].min(q[i] as f64);
            hi[i] = hi[i].max(q[i] as f64);
        }
    }
    (lo, hi)
}

/// The design plane's chart: numbered axes over the design values (SI units, as the columns).
fn design_chart(cloud: &Cloud) -> Chart {
    let (lo, hi) = bounds2(&cloud.design);
    let span = |a: f32, b: f32| if b > a { (a as f64, b as f64) } else { (a as f64 - 1.0, a as f64 + 1.0) };
    Chart::new(span(lo[0], hi[0]), span(lo[1], hi[1]), None)
}

fn bounds2(p: &[[f32; 2]]) -> ([f32; 2], [f32; 2]) {
    let mut lo = [f32::INFINITY; 2];
    let mut hi = [f32::NEG_INFINITY; 2];
    for q in p {
        for i in 0..2 {
            lo[i] = lo[i].min(q[i]);
            hi[i] = hi[i].max(q[i]);
        }
    }
    (lo, hi)
}
