//! Calibration speed: `cargo bench --bench fit`. The README's fit of the measured three-tube
//! robot (`scenes/dupont-em.toml`, 87 training rows, registration inside the loop), three runs
//! with one rayon thread and three with all of them; prints the median wall time, the residual
//! evaluations and the test rows' error. Skips with a message when `../shared/data` is absent.

use cannula::measurement::{calibrate, markers, rows};
use cannula::scene;
use std::time::Instant;

/// The README's fit, and the previous one (direction-dependent lags instead of memory).
const FITS: [&str; 2] = [
    "ratio,stiffness:tube3,kappa:tube1,kappa:tube2,kappa:tube3,play:tube2,play:tube3,beta_play:tube3,drag:tube1",
    "ratio,stiffness:tube3,kappa:tube1,kappa:tube2,kappa:tube3,lag:tube2,lag:tube3,beta_lag:tube3",
];

fn main() {
    let root = env!("CARGO_MANIFEST_DIR");
    let data = format!("{root}/../shared/data/dupont-ctr-em/measured.csv");
    let Ok(text) = std::fs::read_to_string(&data) else {
        println!("SKIPPED: {data} is absent (the measured data set is not shipped with the repository)");
        return;
    };
    let sc = scene::parse(&std::fs::read_to_string(format!("{root}/scenes/dupont-em.toml")).unwrap()).unwrap();
    let m = sc.markers.as_ref().unwrap();
    let rows = markers::parse(&text, "measured.csv", &m.columns, &sc.robot, m.rows.as_deref(), 100_000).unwrap();
    let (train, test) = rows::default_split(rows.len());
    for names in FITS {
        let split = (train.clone(), test.clone());
        let spec = calibrate::FitSpec::registered(names, &sc.robot, split, sc.options.shooting()).unwrap();
        println!("{names}");
        for threads in [1, rayon::current_num_threads()] {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
            let mut secs = Vec::new();
            let mut last = None;
            for _ in 0..3 {
                let t = Instant::now();
                last = Some(pool.install(|| calibrate::fit(&sc.robot, &m.input, &rows, &spec)).unwrap());
                secs.push(t.elapsed().as_secs_f64());
            }
            secs.sort_by(f64::total_cmp);
            let out = last.unwrap();
            let e = &out.after.test_registered;
            println!(
                "  {threads} thread(s): median {:.2} s (runs {:.2?}), {} evaluations; test {:.3} mm ({:.3} % L)",
                secs[1], secs, out.evaluations, e.tip_mm.mean, e.tip_percent_length.mean
            );
        }
    }
}
