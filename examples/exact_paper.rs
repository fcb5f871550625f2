//! The paper's scene with formulation 1 (eq. 6), formulation 2 (the
//! exact orthotropic equations) and formulation 3 (the exact equations of
//! high order), with and without the crack: harmonic levels at both
//! probes.
//!
//! cargo run --release --example exact_paper -- [SPACING_M] [FORMULATIONS]
//!
//! SPACING_M defaults to 0.25e-3; FORMULATIONS lists them ("12", the
//! default, "3", "123", ...). Probe A (bottom face) is read over the whole record, probe 2
//! gated before the bottom echo, as in `fmu paper`.

use mpscrack::engine::analysis::Gate;
use mpscrack::engine::run::run;
use mpscrack::engine::scene::Formulation;
use mpscrack::engine::Scene;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let l0: f64 = args.get(1).map_or(0.25e-3, |a| a.parse().expect("spacing"));
    let which = args.get(2).cloned().unwrap_or_else(|| "12".into());
    println!("| formulation | crack | probe | H2 [dB] | H3 [dB] | band 2 max | band 3 max | peak u3 [nm] | wall [s] |");
    println!("|---|---|---|---|---|---|---|---|---|");
    for (f, form) in [
        ('1', Formulation::Paper),
        ('2', Formulation::Exact),
        ('3', Formulation::HighOrder),
    ] {
        if !which.contains(f) {
            continue;
        }
        for crack in [true, false] {
            let mut s = Scene::paper().at_courant_0_3();
            s.mesh.spacing = l0;
            s.solver.formulation = form;
            s.crack.enabled = crack;
            let rec = run(&s, 55e-6, 2e-8, |_| {}).expect("run");
            let f0 = s.drive.frequency;
            let c3 = (s.material.C33 / s.material.density).sqrt();
            for (probe, x3) in [(0usize, s.probe.x3), (1, s.probe2.x3)] {
                let gate =
                    Gate::before_bottom_echo(s.geometry.height, x3, c3, f0).unwrap_or(Gate::ALL);
                let h = rec.harmonics(probe, f0, gate);
                let peak = rec
                    .probe_u3(probe)
                    .iter()
                    .fold(0.0f64, |m, v| m.max(v.abs()));
                println!(
                    "| {f} | {crack} | {} | {:.1} | {:.1} | {:.1} | {:.1} | {:.3} | {:.1} |",
                    if probe == 0 { "A" } else { "2 (gated)" },
                    h.h2_db,
                    h.h3_db,
                    h.band2_max_db,
                    h.band3_max_db,
                    peak * 1e9,
                    rec.wall_seconds
                );
            }
        }
    }
}
