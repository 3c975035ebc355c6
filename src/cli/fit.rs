//! `cannula fit`: calibration on the scene's measured markers — training and test rows, the
//! report, and the calibrated scene written beside the original's text.

use super::files::Output;
use super::loaded::{read_markers, Loaded};
use super::stdout::emit;
use super::Format;
use crate::measurement::{calibrate, rows};
use crate::report;
use crate::scene;
use anyhow::{bail, Context, Result};
use std::path::{Path, PathBuf};

/// The flags of `cannula fit`.
#[derive(clap::Args)]
pub struct FitArgs {
    /// Scene file with a [markers] section.
    pub scene: String,
    /// Comma-separated parameters: nu (kept in (0, 0.5)), ratio (effective EI/GJ), kappa:<tube>, stiffness:<tube>, curved_length:<tube> (where the curve starts, at a fixed tube length), offset:<tube>, lag:<tube>, beta_lag:<tube>, play:<tube>, beta_play:<tube> (backlash, kept in [0, 45°) / [0, 5 mm)), drag:<tube> (turned by the tube inside it through friction, up to a limit kept in [0, 45°); not the innermost tube).
    #[arg(long, value_delimiter = ',', required = true)]
    pub params: Vec<String>,
    /// Fit a rigid registration inside the loop (test errors use the training registration);
    /// without it a `[markers.registration]` of the scene is held fixed.
    #[arg(long)]
    pub register: bool,
    /// Training rows (`a..b` or `i,j,k`, indices into the selected marker rows); default
    /// `markers.train_rows`, else every ~10th row (or the rows --test leaves).
    #[arg(long)]
    pub train: Option<String>,
    /// Test rows (same syntax); default `markers.test_rows`, else the row 5 after each
    /// training row (or the rows --train leaves).
    #[arg(long)]
    pub test: Option<String>,
    /// Weight of the tip orientation (tangent and roll errors) in the fit's residual [mm per
    /// degree]; 0 (default): tip positions only.
    #[arg(long, default_value_t = 0.0)]
    pub orientation_weight: f64,
    /// Calibrated scene to write.
    #[arg(short, long)]
    pub output: Option<PathBuf>,
    /// Output format of the report.
    #[arg(long, value_enum, default_value_t = Format::Table)]
    pub format: Format,
}

/// Runs `cannula fit` on a loaded scene.
pub fn exec(l: &Loaded, a: &FitArgs) -> Result<()> {
    let split = (a.train.as_deref(), a.test.as_deref());
    fit(l, &a.params, (a.register, a.orientation_weight), split, a.output.as_deref(), a.format)
}

fn fit(
    l: &Loaded,
    params: &[String],
    (register, orientation_weight): (bool, f64),
    (train, test): (Option<&str>, Option<&str>),
    output: Option<&Path>,
    format: Format,
) -> Result<()> {
    l.check_outputs(&[("--output", output)])?;
    if l.scene.loads.is_some() {
        bail!(
            "{}: fit calibrates the unloaded model, and this scene has [loads] (which `solve` applies): its errors \
             would not be the ones `solve` reports; remove [loads] to calibrate, then add them back",
            l.origin
        );
    }
    let markers = read_markers(l)?.with_context(|| format!("{}: the scene has no [markers] section", l.origin))?;
    let (Some(original), Some(source)) = (&l.text, &l.scene.markers) else {
        bail!("{}: fit needs a scene file with a [markers] section", l.origin);
    };
    // Checked before the fit runs: a bad output is not found out after minutes of work.
    let out_file = output.map(Output::new).transpose()?;
    let params =
        params.iter().map(|p| calibrate::Param::parse(p.trim(), &l.scene.robot)).collect::<Result<Vec<_>, _>>()?;
    let n = markers.len();
    let train_sel = rows::choose("train", train, source.train_rows.as_ref(), n)?;
    let test_sel = rows::choose("test", test, source.test_rows.as_ref(), n)?;
    let (train, test) =
        rows::split(markers.len(), train_sel.as_ref(), test_sel.as_ref()).with_context(|| l.origin.clone())?;
    let spec =
        calibrate::FitSpec { params, train, test, register, solver: l.scene.options.shooting(), orientation_weight };
    let out = calibrate::fit(&l.scene.robot, &source.input, &markers, &spec)
        .with_context(|| format!("{}: fit failed", l.origin))?;
    let text = report::fit::table(&out, &spec);
    match format {
        Format::Json => emit(&(serde_json::to_string_pretty(&report::fit::json(&out, &spec))? + "\n"))?,
        _ => emit(&text)?,
    }
    if let Some(file) = out_file {
        // The marker path is made absolute: the calibrated scene may live elsewhere.
        let markers_path = l.marker_path().unwrap_or_default();
        let markers_path = markers_path.canonicalize().ok().map(|p| p.display().to_string());
        // The registration the comparison needs: the fitted one after the scene's fixed one.
        let fitted = register.then_some(&out.after.registration);
        let registration = rows::calibrated_registration(fitted, source.registration.as_ref());
        let calibrated = scene::write::Calibrated {
            robot: &out.robot,
            input: &out.input,
            markers_file: markers_path.as_deref(),
            registration: registration.as_ref(),
            rows: (&spec.train, &spec.test),
        };
        let toml = scene::write::calibrated_toml(original, &calibrated, &text)?;
        let shown = file.target().display().to_string();
        file.write_all(&toml)?;
        eprintln!("wrote {shown}");
    }
    Ok(())
}
