//! Recording benchmarks: the default scene and a 1,000-step sweep, to a file (time) — the file
//! sizes are printed once.

use cannula::recording;
use cannula::scene;
use criterion::{criterion_group, criterion_main, Criterion};

fn write(sc: &scene::Scene, run: &scene::Run, path: &std::path::Path) {
    let rec = rerun::RecordingStreamBuilder::new(recording::APP_ID)
        .recording_id("bench")
        .batcher_config(recording::batcher_config())
        .save(path)
        .unwrap();
    rec.set_log_time_enabled(false);
    recording::build(&rec, sc, run).unwrap();
    rec.flush_blocking().unwrap();
}

fn bench(c: &mut Criterion) {
    let dir = std::env::temp_dir().join(format!("cannula-bench-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let default = scene::parse(scene::EMBEDDED.iter().find(|(n, _)| *n == scene::DEFAULT).unwrap().1).unwrap();
    let sweep_text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/snap-sweep.toml"))
        .unwrap()
        .replace("step = 2.0, back = true", "step = 0.36, back = false");
    let sweep = scene::parse(&sweep_text).unwrap();
    let mut g = c.benchmark_group("recording");
    g.sample_size(10);
    for (name, sc) in [("default_scene", &default), ("sweep_1000_steps", &sweep)] {
        let run = scene::run(sc, None, &|_, _| {}).unwrap();
        let path = dir.join(format!("{name}.rrd"));
        g.bench_function(format!("{name}/solve"), |b| b.iter(|| scene::run(sc, None, &|_, _| {}).unwrap()));
        g.bench_function(format!("{name}/write_rrd"), |b| b.iter(|| write(sc, &run, &path)));
        eprintln!(
            "{name}: {} steps, .rrd size {} bytes",
            run.steps.len(),
            std::fs::metadata(&path).map(|m| m.len()).unwrap_or(0)
        );
    }
    g.finish();
    let _ = std::fs::remove_dir_all(&dir);
}

criterion_group!(benches, bench);
criterion_main!(benches);
