//! The time-step benchmark: particle updates per second for the paper's
//! scene, each geometric form, 1 and 2 threads.
//!
//! `cargo bench --bench step [-- --steps N --spacings 0.25e-3,0.125e-3 --forms linearised,current --threads 1,2]`
//!
//! Each configuration builds the scene (timed apart: the setup column,
//! mostly the stability limit's power iteration), takes 20 warm-up steps,
//! then times N steps of the whole step (both MPS passes, contact, drive,
//! probes). The step's cost does not depend on where the wave is, so N
//! steps stand for the run; the table also gives the time of the full
//! default run (stop time 55 us).

use mpscrack::engine::scene::GeometricForm;
use mpscrack::engine::{Scene, Simulation};
use std::time::Instant;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let get = |flag: &str| {
        args.iter()
            .position(|a| a == flag)
            .and_then(|k| args.get(k + 1).cloned())
    };
    let steps: u64 = get("--steps").map_or(300, |s| s.parse().expect("--steps N"));
    let spacings: Vec<f64> = get("--spacings")
        .map(|s| {
            s.split(',')
                .map(|x| x.parse().expect("--spacings a,b"))
                .collect()
        })
        .unwrap_or_else(|| vec![0.25e-3, 0.125e-3]);
    let forms: Vec<GeometricForm> = get("--forms")
        .map(|s| {
            s.split(',')
                .map(|f| match f {
                    "linearised" => GeometricForm::Linearised,
                    "current" => GeometricForm::Current,
                    other => panic!("--forms linearised,current: unknown {other}"),
                })
                .collect()
        })
        .unwrap_or_else(|| vec![GeometricForm::Linearised, GeometricForm::Current]);
    let threads: Vec<u32> = get("--threads")
        .map(|s| {
            s.split(',')
                .map(|x| x.parse().expect("--threads 1,2"))
                .collect()
        })
        .unwrap_or_else(|| vec![1, 2]);
    let stop = model_description::DEFAULT_STOP_TIME;
    println!(
        "| l0 [mm] | form | threads | particles | setup [s] | dt [ns] | steps timed | wall [s] | M updates/s | full run (55 us) [s] |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|");
    for &l0 in &spacings {
        for &form in &forms {
            for &threads in &threads {
                let mut s = Scene::paper();
                s.mesh.spacing = l0;
                s.solver.geometry = form;
                s.solver.threads = threads;
                let setup = Instant::now();
                let mut sim = Simulation::new(&s, 0.0).expect("paper scene");
                let setup = setup.elapsed().as_secs_f64();
                for _ in 0..20 {
                    sim.step();
                }
                let t = Instant::now();
                for _ in 0..steps {
                    sim.step();
                }
                let wall = t.elapsed().as_secs_f64();
                let rate = sim.particles() as f64 * steps as f64 / wall;
                let full_steps = (stop / sim.dt()).ceil();
                println!(
                    "| {} | {:?} | {} | {} | {setup:.2} | {:.3} | {} | {:.3} | {:.1} | {:.1} |",
                    l0 * 1e3,
                    form,
                    threads,
                    sim.particles(),
                    sim.dt() * 1e9,
                    steps,
                    wall,
                    rate / 1e6,
                    full_steps * sim.particles() as f64 / rate
                );
            }
        }
    }
}
