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
    /// Tip positions [m].
    pub tips: Vec<[f32; 3]>,
    /// Stability margin (smallest det ∂α/∂ψ_tip; ≤ 0: unstable).
    pub margin: Vec<f32>,
    /// Number of equilibria, when counted.
    pub equilibria: Vec<Option<u32>>,
    /// First two design values [SI], when the study has design axes.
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

/// Logs the study and its layout. `axes`: the design columns (for the 2D view's title).
pub fn log(rec: &RecordingStream, title: &str, cloud: &Cloud, axes: &[String]) -> RecResult<()> {
    rec.set_time_sequence("study", 0);
    let counted = cloud.equilibria.iter().all(|e| e.is_some()) && !cloud.equilibria.is_empty();
    let colours: Vec<[u8; 4]> = if counted {
        cloud.equilibria.iter().map(|e| count_colour(e.unwrap_or(0))).collect()
    } else {
        cloud.margin.iter().map(|&m| margin_colour(m)).collect()
    };
    let (lo, hi) = bounds(&cloud.tips);
    let size = (0..3).map(|i| hi[i] - lo[i]).fold(0.0, f64::max).max(0.01);
    let radius = (size * 2e-3) as f32;
    rec.log(TIPS, &rerun::Points3D::new(cloud.tips.iter().copied()).with_colors(colours).with_radii([radius]))?;
    rec.log(
        PLATE,
        &rerun::Arrows3D::from_vectors([[0.0, 0.0, (0.1 * size) as f32]])
            .with_colors([[90, 90, 90, 255]])
            .with_labels(["plate, tangent +z"]),
    )?;
    let colouring = if counted {
        "**Colour: number of equilibria** — blue 1, orange 2, red 3 or more."
    } else {
        "**Colour: stability margin** (smallest det ∂α/∂ψ_tip along the backbone; 1 = torsionally \
         rigid, 0 = at a fold): red ≤ 0 (unstable), yellow 0.25, blue ≥ 1."
    };
    let mut legend = format!("# {title}\n\n{} tips (metres, plate frame, Z up). {colouring}\n", cloud.tips.len());
    let design = !cloud.design.is_empty();
    if design {
        let colours: Vec<[u8; 4]> = cloud
            .snap_free
            .iter()
            .map(|f| match f {
                Some(true) => [40, 170, 60, 255],
                Some(false) => [220, 30, 30, 255],
                None => [150, 150, 150, 255],
            })
            .collect();
        let chart = design_chart(cloud);
        let pts: Vec<[f32; 2]> = cloud.design.iter().map(|d| chart.map(d[0] as f64, d[1] as f64)).collect();
        rec.log(DESIGN, &rerun::Points2D::new(pts).with_colors(colours).with_radii([0.9]))?;
        let x_title = axes.first().map(String::as_str).unwrap_or("");
        let y_title = axes.get(1).map(String::as_str).unwrap_or("(one design axis)");
        chart.axes(rec, "design", x_title, y_title)?;
        let test = if cloud.design_test {
            "green = the design passes the closed form's snap-free test at that β (no α snaps), red = it can snap"
        } else {
            "green = a full turn of the innermost tube from that row meets no fold, red = it snaps, grey = not \
             checked (run with `--snap-check`)"
        };
        legend.push_str(&format!("\n**Design plane** ({}): {test}.\n", axes.join(" vs ")));
    }
    rec.log(LEGEND, &rerun::TextDocument::from_markdown(legend))?;
    let camera = blueprint::camera(lo, hi);
    blueprint::store(rec, "study", |w: &mut Writer| {
        let v3d = w.view_with_id(
            format!("view/{}", blueprint::id(blueprint::VIEW_3D)),
            "3D",
            "reachable tips (m, Z up)",
            "study",
        )?;
        blueprint::eye(w, &v3d, camera)?;
        let text = w.view("TextDocument", "legend", LEGEND)?;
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
        let right = w.container(bpc::ContainerKind::Vertical, &[text], &[])?;
        items.push(right);
        shares.push(0.8);
        w.container_with(blueprint::ROOT, bpc::ContainerKind::Horizontal, &items, &shares)?;
        Ok(blueprint::ROOT)
    })
}

fn bounds(p: &[[f32; 3]]) -> ([f64; 3], [f64; 3]) {
    let mut lo = [0.0f64; 3];
    let mut hi = [0.0f64; 3];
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
