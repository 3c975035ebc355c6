//! `cannula`: command-line front end. Parses flags and dispatches to one function per command
//! (`src/cli/`), and maps errors to exit codes: 0 success, 1 bad input or failed solve or write,
//! 2 usage error (clap), 130 interrupted; `diff`: 0 same, 1 differs, 2 cannot compare.

use cannula::cli;
use clap::{Parser, Subcommand};
use cli::files::DEFAULT_MAX_FILE_MIB;
use cli::loaded::load;
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "cannula",
    version,
    about = "Shapes of concentric-tube robots (Rucker & Webster 2008 mechanics) as Rerun recordings"
)]
#[command(after_help = "Examples:
  cannula render                                # embedded default scene → full-overlap.rrd
  cannula render snap-sweep --spawn             # stream to a new viewer
  cannula render scenes/long-cannula.toml -o long.rrd
  cannula solve scenes/snap-sweep.toml --format json > sweep.json
  cannula scenes                                # list the embedded scenes
  cannula fit scenes/dupont-em.toml --params ratio,stiffness:tube3,kappa:tube3,lag:tube2,lag:tube3 --register -o calibrated.toml
  cannula fit scenes/dupont-em.toml --params lag:tube2 --train 0..435   # test on the rest
  cannula sample three-tube --count 1000000 --beta-span-mm 10 --shard 0/4 -o part-0.parquet
  cannula sample snap-sweep --grid 8 --design kappa_per_m:outer=2..12 --design kappa_per_m:inner=2..12 --recording study.rrd
  cannula reach three-tube --target-mm 10,-20,95 --stroke-mm inner=-160..-140 --margin 0.1
  cannula diff old-artifacts/ new-artifacts/ --format markdown   # what changed between two CI runs
  rerun full-overlap.rrd                        # replay (pip install rerun-sdk==0.36.3)

Exit status: 0 success; 1 bad input, failed solve or failed write; 2 usage error; 130 interrupted.
diff: 0 same within the thresholds, 1 differs, 2 cannot compare.")]
struct Cli {
    /// Largest scene or marker file read [MiB].
    #[arg(long, global = true, default_value_t = DEFAULT_MAX_FILE_MIB)]
    max_file_mib: u64,
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Solve a scene and write a Rerun recording (.rrd), or stream it to a viewer.
    Render(cli::render::RenderArgs),
    /// Solve a scene and print tips, equilibria, stability, convergence and snaps.
    Solve(cli::solve::SolveArgs),
    /// Calibrate robot and input parameters on the scene's measured markers (Levenberg–Marquardt):
    /// fit on a training subset, report a disjoint test subset, write the calibrated scene.
    Fit(cli::fit::FitArgs),
    /// A study: the scene's robot over many configurations (random or grid over α, β and
    /// design parameters), one deterministic shard per process, written as Parquet.
    Sample(cli::sample::SampleArgs),
    /// Inverse kinematics: the α and β that put the tip at targets on a stable equilibrium with
    /// a stability margin, within the actuator strokes, under the scene's loads.
    Reach(cli::reach::ReachArgs),
    /// What changed between two runs: recordings (.rrd), `solve --format json` reports, or
    /// directories of them. Exit 0 same within the thresholds, 1 differs, 2 cannot compare.
    Diff(cli::diff::DiffArgs),
    /// List the embedded scenes.
    Scenes,
}

fn main() -> ExitCode {
    cli::files::install_interrupt_cleanup();
    let cli = Cli::parse();
    let max = cli.max_file_mib;
    let r = match cli.command {
        Command::Render(a) => load(a.scene.as_deref(), max).and_then(|l| cli::render::exec(&l, a)),
        Command::Solve(a) => load(Some(&a.scene), max).and_then(|l| cli::solve::exec(&l, &a)),
        Command::Fit(a) => load(Some(&a.scene), max).and_then(|l| cli::fit::exec(&l, &a)),
        Command::Sample(a) => load(Some(&a.scene), max).and_then(|l| cli::sample::run(&l, &a)),
        Command::Reach(a) => load(Some(&a.scene), max).and_then(|l| cli::reach::exec(&l, &a, max)),
        Command::Diff(a) => {
            return match cli::diff::run(&a, max) {
                Ok(differs) => ExitCode::from(u8::from(differs)),
                Err(e) => {
                    eprintln!("error: {e:#}");
                    ExitCode::from(2)
                }
            }
        }
        Command::Scenes => cli::scenes::exec(),
    };
    match r {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}
