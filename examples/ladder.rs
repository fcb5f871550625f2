//! The paper's scene (crack on, the FMU's defaults: Courant 0.6,
//! crack.penalty 0.4) on a ladder of spacings for the formulations asked:
//! the 2nd and 3rd harmonic at probe 2 (gated before the bottom echo, as
//! `fmu paper`), the probe 2 u3 waveform's relative L2 difference from the
//! finest rung, wall time, and a Richardson extrapolation of each level
//! from the three finest rungs with its observed order.
//!
//! cargo run --release --example ladder -- [FORMULATIONS] [SPACINGS_MM] [COURANT]
//!
//! FORMULATIONS e.g. "3" or "23" (default "3"); SPACINGS_MM a comma list
//! from coarse to fine, each half the one before (default
//! "0.5,0.25,0.125,0.0625"); COURANT the Courant number (default 0.6),
//! with crack.penalty scaled by (C / 0.6)^2 to hold the contact stiffness
//! k = k' m / dt^2 of the defaults.

use mpscrack::engine::analysis::Gate;
use mpscrack::engine::run::run;
use mpscrack::engine::scene::Formulation;
use mpscrack::engine::Scene;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let which = args.get(1).cloned().unwrap_or_else(|| "3".into());
    let spacings: Vec<f64> = args
        .get(2)
        .map_or("0.5,0.25,0.125,0.0625", |s| s.as_str())
        .split(',')
        .map(|v| v.parse::<f64>().expect("spacing in mm") * 1e-3)
        .collect();
    let courant: f64 = args.get(3).map_or(0.6, |a| a.parse().expect("courant"));
    for (f, form) in [
        ('1', Formulation::Paper),
        ('2', Formulation::Exact),
        ('3', Formulation::HighOrder),
    ] {
        if !which.contains(f) {
            continue;
        }
        println!("\nformulation {f}, Courant {courant}");
        println!(
            "| l0 [mm] | particles | steps | limit / dt | H2 [dB] | H3 [dB] | waveform vs finest | wall [s] |"
        );
        println!("|---|---|---|---|---|---|---|---|");
        let mut rows = Vec::new();
        for &l0 in &spacings {
            let mut s = Scene::paper();
            s.mesh.spacing = l0;
            s.solver.formulation = form;
            s.crack.penalty *= (courant / s.solver.courant).powi(2);
            s.solver.courant = courant;
            let rec = run(&s, 55e-6, 2e-8, |_| {}).expect("run");
            let f0 = s.drive.frequency;
            let c3 = (s.material.C33 / s.material.density).sqrt();
            let gate = Gate::before_bottom_echo(s.geometry.height, s.probe2.x3, c3, f0)
                .unwrap_or(Gate::ALL);
            let h = rec.harmonics(1, f0, gate);
            rows.push((
                l0,
                rec.particles,
                rec.steps,
                h.h2_db,
                h.h3_db,
                rec.probe_u3(1),
                rec.wall_seconds,
                rec.stability_limit / rec.dt,
            ));
        }
        let finest = rows.last().expect("a rung").5.clone();
        let norm = finest.iter().map(|v| v * v).sum::<f64>().sqrt();
        for (l0, n, steps, h2, h3, w, wall, limit) in &rows {
            let d = w
                .iter()
                .zip(&finest)
                .map(|(a, b)| (a - b) * (a - b))
                .sum::<f64>()
                .sqrt()
                / norm;
            println!(
                "| {} | {n} | {steps} | {limit:.3} | {h2:.2} | {h3:.2} | {:.1} % | {wall:.1} |",
                l0 * 1e3,
                d * 100.0
            );
        }
        if rows.len() >= 3 {
            let k = rows.len();
            for (name, pick) in [("H2", 3usize), ("H3", 4usize)] {
                let v: Vec<f64> = rows[k - 3..]
                    .iter()
                    .map(|r| if pick == 3 { r.3 } else { r.4 })
                    .collect();
                let (d1, d2) = (v[1] - v[0], v[2] - v[1]);
                if d1 * d2 > 0.0 && d2.abs() < d1.abs() {
                    let p = (d1 / d2).log2();
                    let limit = v[2] + d2 / (2f64.powf(p) - 1.0);
                    println!(
                        "{name}: Richardson limit {limit:.2} dB, observed order {p:.2}; rungs off it by {}",
                        rows.iter()
                            .map(|r| format!(
                                "{:+.2}",
                                (if pick == 3 { r.3 } else { r.4 }) - limit
                            ))
                            .collect::<Vec<_>>()
                            .join(", ")
                    );
                } else {
                    println!(
                        "{name}: the three finest rungs {v:?} do not converge monotonically: no extrapolation"
                    );
                }
            }
        }
    }
}
