//! The time-step benchmark: particle updates per second for the paper's
//! scene, each geometric form, 1 and 2 threads.
//!
//! `cargo bench --bench step [-- --steps N|full --spacings 0.25e-3,0.125e-3 --forms linearised,current --threads 1,2 --ftz off,on --skip on,off --simd avx512]`
//!
//! `--simd baseline|avx2|avx512` caps the runtime dispatch level (default:
//! the best the processor has).
//!
//! Each configuration builds the scene (timed apart: the setup column,
//! mostly the stability limit's power iteration), takes 20 warm-up steps,
//! then times N steps of the whole step (both MPS passes, contact, drive,
//! probes); `--steps full` times the whole default run (stop time 55 us)
//! instead. The cost of a step depends on where the wave is: rows still
//! exactly at rest are skipped (`--skip off` computes them), and far
//! ahead of the front the numerical precursor passes through the
//! subnormal range, which is slow on x86 unless flushed (`--ftz on`). So
//! N steps from the start are not the average of the run: the full-run
//! column extrapolates them, `--steps full` measures it.
//!
//! CPU/wall is the CPU time of the benchmark's threads over the wall
//! time: below the thread count, other processes took the cores.

use mpscrack::engine::scene::GeometricForm;
use mpscrack::engine::{Scene, Simulation};
use std::time::Instant;

/// CPU time [s] of all this process's threads (Linux schedstat).
fn cpu_time() -> f64 {
    let Ok(dir) = std::fs::read_dir("/proc/self/task") else {
        return f64::NAN;
    };
    dir.filter_map(|e| e.ok())
        .filter_map(|e| std::fs::read_to_string(e.path().join("schedstat")).ok())
        .filter_map(|s| s.split_whitespace().next()?.parse::<f64>().ok())
        .sum::<f64>()
        * 1e-9
}

fn list<T>(args: &[String], flag: &str, parse: impl Fn(&str) -> T, default: Vec<T>) -> Vec<T> {
    args.iter()
        .position(|a| a == flag)
        .and_then(|k| args.get(k + 1))
        .map(|s| s.split(',').map(&parse).collect())
        .unwrap_or(default)
}

fn on_off(flag: &'static str) -> impl Fn(&str) -> bool {
    move |s| match s {
        "on" => true,
        "off" => false,
        other => panic!("{flag} on,off: unknown {other}"),
    }
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let steps: Option<u64> = list(
        &args,
        "--steps",
        |s| (s != "full").then(|| s.parse().expect("--steps N|full")),
        vec![Some(300)],
    )[0];
    let spacings = list(
        &args,
        "--spacings",
        |x| x.parse::<f64>().expect("--spacings a,b"),
        vec![0.25e-3, 0.125e-3],
    );
    let forms = list(
        &args,
        "--forms",
        |f| match f {
            "linearised" => GeometricForm::Linearised,
            "current" => GeometricForm::Current,
            other => panic!("--forms linearised,current: unknown {other}"),
        },
        vec![GeometricForm::Linearised, GeometricForm::Current],
    );
    let threads = list(
        &args,
        "--threads",
        |x| x.parse::<u32>().expect("--threads 1,2"),
        vec![1, 2],
    );
    let ftz = list(&args, "--ftz", on_off("--ftz"), vec![false]);
    let skip = list(&args, "--skip", on_off("--skip"), vec![true]);
    if let Some(level) = list(
        &args,
        "--simd",
        |l| match l {
            "baseline" => Some(mpscrack::simd::Level::Baseline),
            "avx2" => Some(mpscrack::simd::Level::Avx2),
            "avx512" => Some(mpscrack::simd::Level::Avx512),
            other => panic!("--simd baseline|avx2|avx512: unknown {other}"),
        },
        vec![None],
    )[0]
    {
        mpscrack::simd::set_max_level(level);
    }
    let stop = model_description::DEFAULT_STOP_TIME;
    println!("SIMD level: {:?}", mpscrack::simd::level());
    println!(
        "| l0 [mm] | form | threads | ftz | skip | particles | setup [s] | dt [ns] | steps timed | wall [s] | CPU/wall | M updates/s | full run (55 us) [s] |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|---|");
    for &l0 in &spacings {
        for &form in &forms {
            for &threads in &threads {
                for &ftz in &ftz {
                    for &skip in &skip {
                        let mut s = Scene::paper();
                        s.mesh.spacing = l0;
                        s.solver.geometry = form;
                        s.solver.threads = threads;
                        let setup = Instant::now();
                        let mut sim = Simulation::new(&s, 0.0).expect("paper scene");
                        let setup = setup.elapsed().as_secs_f64();
                        sim.set_flush_subnormals(ftz);
                        sim.set_skip_at_rest(skip);
                        let full_steps = (stop / sim.dt()).ceil() as u64;
                        let n = match steps {
                            Some(n) => {
                                for _ in 0..20 {
                                    sim.step();
                                }
                                n
                            }
                            None => full_steps,
                        };
                        let (t, c) = (Instant::now(), cpu_time());
                        for _ in 0..n {
                            sim.step();
                        }
                        let wall = t.elapsed().as_secs_f64();
                        let cpu = cpu_time() - c;
                        let rate = sim.particles() as f64 * n as f64 / wall;
                        let on = |b: bool| if b { "on" } else { "off" };
                        println!(
                            "| {} | {:?} | {} | {} | {} | {} | {setup:.2} | {:.3} | {} | {:.3} | {:.2} | {:.1} | {:.1} |",
                            l0 * 1e3,
                            form,
                            threads,
                            on(ftz),
                            on(skip),
                            sim.particles(),
                            sim.dt() * 1e9,
                            n,
                            wall,
                            cpu / wall,
                            rate / 1e6,
                            full_steps as f64 * sim.particles() as f64 / rate
                        );
                    }
                }
            }
        }
    }
}
