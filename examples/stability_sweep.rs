//! The measured stability limit of the paper's scene against the Courant
//! number, with and without the crack.
//!
//! `cargo run --release --example stability_sweep`
//!
//! For each Courant number the engine computes the scene's stability limit
//! (power iteration on the linearised operator, contact springs engaged at
//! k = k' m / dt^2 of that time step) and accepts or refuses the step.

use mpscrack::engine::{Scene, Simulation};

fn main() {
    println!("| l0 [mm] | crack | courant | dt / limit | limit as a Courant number |");
    println!("|---|---|---|---|---|");
    for l0 in [0.5e-3, 0.25e-3] {
        for crack in [true, false] {
            for c in [0.3, 0.6, 1.0, 1.5, 1.9, 2.0] {
                let mut s = Scene::paper().at_courant_0_3();
                s.mesh.spacing = l0;
                s.crack.enabled = crack;
                s.solver.courant = c;
                s.solver.threads = 1;
                match Simulation::new(&s, 0.0) {
                    Ok(sim) => println!(
                        "| {} | {crack} | {c} | {:.4} | {:.3} |",
                        l0 * 1e3,
                        sim.dt() / sim.stability_limit(),
                        c * sim.stability_limit() / sim.dt()
                    ),
                    Err(e) => println!("| {} | {crack} | {c} | refused: {e} | |", l0 * 1e3),
                }
            }
        }
    }
}
