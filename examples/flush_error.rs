//! The error of the flush of tiny values (`set_flush_subnormals`: below
//! 1.0e-289 stored as +0, src/engine/leap.rs) on
//! the paper's scene: the probe signals of the whole default run (55 us)
//! with and without it, and their largest difference relative to the
//! signal's peak; also whether the rows skipped at rest change anything.
//!
//! `cargo run --release --example flush_error [-- 0.25e-3]`

use mpscrack::engine::{Scene, Simulation};

fn main() {
    let l0: f64 = std::env::args()
        .nth(1)
        .map_or(0.25e-3, |s| s.parse().expect("spacing [m]"));
    let run = |ftz: bool, skip: bool| {
        let mut s = Scene::paper().at_courant_0_3();
        s.mesh.spacing = l0;
        let mut sim = Simulation::new(&s, 0.0).expect("paper scene");
        sim.set_flush_subnormals(ftz);
        sim.set_skip_at_rest(skip);
        let steps = (model_description::DEFAULT_STOP_TIME / sim.dt()).ceil() as usize;
        let t = std::time::Instant::now();
        let mut out = Vec::with_capacity(steps);
        for _ in 0..steps {
            sim.step();
            let o = sim.outputs();
            out.push([o.probe[0], o.probe[1], o.probe2[0], o.probe2[1], o.opening]);
        }
        (out, t.elapsed().as_secs_f64(), steps, sim.particles())
    };
    let (exact, t0, steps, n) = run(false, true);
    let (full, t2, _, _) = run(false, false);
    let (flushed, t1, _, _) = run(true, true);
    let names = ["probe u1", "probe u3", "probe2 u1", "probe2 u3", "opening"];
    println!("l0 = {} mm, {n} particles, {steps} steps", l0 * 1e3);
    println!("skip at rest == full update bitwise: {}", exact == full);
    for k in 0..5 {
        let peak = exact.iter().fold(0.0f64, |a, o| a.max(o[k].abs()));
        let diff = exact
            .iter()
            .zip(&flushed)
            .fold(0.0f64, |a, (x, y)| a.max((x[k] - y[k]).abs()));
        println!(
            "{}: peak {peak:.3e}, flush-to-zero differs by {diff:.3e} ({:.1e} of the peak)",
            names[k],
            diff / peak.max(f64::MIN_POSITIVE)
        );
    }
    let rate = |t: f64| n as f64 * steps as f64 / t / 1e6;
    println!(
        "whole run: {t2:.2} s full update ({:.0} M/s), {t0:.2} s skipping rows at rest ({:.0} M/s), {t1:.2} s also flushing subnormals ({:.0} M/s)",
        rate(t2),
        rate(t0),
        rate(t1)
    );
}
