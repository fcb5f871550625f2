//! Energy after the burst at large drive in the current configuration:
//! formulation 1 (the paper's current form, eq. 1-3 from r = r0 + u) and
//! formulation 2 (Green-Lagrange energy, src/engine/hyper.rs), against
//! formulation 2 linearised; with and without the crack.
//!
//! `cargo run --release --example large_drive_energy [-- SCENE STOP_US
//! FORMS]`, SCENE `box` (tests/hard_cases/ `box_quarter_mm`, default) or
//! `paper` (the paper's scene at 0.25 mm), STOP_US the stop time (default
//! 30 for the box, 55 for the paper's scene), FORMS a comma list of `2c`
//! (formulation 2, current), `1c`, `2l` (default all). Energy sampled every
//! 0.25 us from one drive period after the burst; prints the drift range
//! E / E(first sample) - 1 of `Simulation::energy` (the leapfrog energy
//! E_k = 1/2 m v_{k-1/2} . v_{k+1/2} + W(u_k)), the same for
//! E_k + dt^2 / 12 (v . W''(u) v + |grad W|^2_{M^-1}) (v the synchronous
//! velocity; the O(dt^2) term of the Stormer-Verlet modified energy, see
//! docs/method.md; W'' v by a central difference of the force), the crack's
//! opening range and the largest contact ratio after the faces first
//! opened wider than A.

use mpscrack::engine::scene::{Formulation, GeometricForm};
use mpscrack::engine::{Scene, Simulation};
use std::time::Instant;

fn box_quarter_mm() -> Scene {
    let mut s = Scene::small_box().at_courant_0_3();
    s.solver.threads = 1;
    s
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let paper = args.first().is_some_and(|a| a == "paper");
    let stop = args
        .get(1)
        .and_then(|a| a.parse::<f64>().ok())
        .unwrap_or(if paper { 55.0 } else { 30.0 })
        * 1e-6;
    let base = if paper {
        let mut s = Scene::paper().at_courant_0_3();
        s.mesh.spacing = 0.25e-3;
        s.solver.threads = 1;
        s
    } else {
        box_quarter_mm()
    };
    let forms = args.get(2).map_or("2c,1c,2l", |a| a.as_str());
    println!("| formulation | geometry | crack | A [um] | E_k drift | E_k + dt^2 term drift | opening [A] | contact after opening | run [s] |");
    println!("|---|---|---|---|---|---|---|---|---|");
    for (name, f, g) in [
        ("2c", Formulation::Exact, GeometricForm::Current),
        ("1c", Formulation::Paper, GeometricForm::Current),
        ("2l", Formulation::Exact, GeometricForm::Linearised),
    ] {
        if !forms.split(',').any(|x| x == name) {
            continue;
        }
        for crack in [true, false] {
            for amp in [1e-6, 10e-6] {
                let mut s = base.clone();
                s.solver.formulation = f;
                s.solver.geometry = g;
                s.crack.enabled = crack;
                s.drive.amplitude = amp;
                let clock = Instant::now();
                let mut sim = Simulation::new(&s, 0.0).unwrap();
                let quiet = (s.drive.cycles + 1.0) / s.drive.frequency;
                let (mut e0, mut lo, mut hi) = (f64::NAN, 0.0f64, 0.0f64);
                let (mut c0, mut clo, mut chi) = (f64::NAN, 0.0f64, 0.0f64);
                let (mut omin, mut omax, mut after) = (0.0f64, 0.0f64, 0.0f64);
                let mut opened = false;
                let n = (stop / 0.25e-6).round() as usize;
                for k in 1..=n {
                    let t = k as f64 * 0.25e-6;
                    if let Err(e) = sim.advance_to(t, |_| {}) {
                        println!("blow-up: {e}");
                        break;
                    }
                    let o = sim.outputs();
                    omin = omin.min(o.opening);
                    omax = omax.max(o.opening);
                    if opened {
                        after = after.max(o.contact_ratio);
                    }
                    opened |= o.opening > amp;
                    if t >= quiet {
                        let e = sim.energy().total();
                        let c = e + mpscrack::engine::verify::modified_energy_term(&sim);
                        if e0.is_nan() {
                            (e0, c0) = (e, c);
                        } else {
                            lo = lo.min(e / e0 - 1.0);
                            hi = hi.max(e / e0 - 1.0);
                            clo = clo.min(c / c0 - 1.0);
                            chi = chi.max(c / c0 - 1.0);
                        }
                    }
                }
                println!(
                    "| {} | {} | {crack} | {} | [{lo:+.2e}, {hi:+.2e}] | [{clo:+.2e}, {chi:+.2e}] | [{:.2}, {:.2}] | {after:.2} | {:.1} |",
                    if f == Formulation::Exact { 2 } else { 1 },
                    if g == GeometricForm::Current { "current" } else { "linearised" },
                    amp * 1e6,
                    omin / amp,
                    omax / amp,
                    clock.elapsed().as_secs_f64()
                );
            }
        }
    }
}
