//! A fingerprint of the engine's results, for checking that a change keeps
//! them bit for bit: an FNV-style hash (offset 1469598103934665603, prime 0x100000001b3) of every displacement and velocity
//! after 800 steps of `Scene::small_box` (crack in contact, free faces)
//! for formulations 1, 2 and 3, both precisions where built, and three
//! outputs. Run it on two commits and compare the lines (docs/method.md,
//! "Absorbing faces": the free plate's results before and after them).
//!
//! `cargo run --release --example state_bits`

use mpscrack::engine::scene::Formulation;
use mpscrack::engine::{Scene, Simulation};

fn main() {
    for (f, single) in [
        (Formulation::Paper, false),
        (Formulation::Paper, true),
        (Formulation::Exact, false),
        (Formulation::HighOrder, false),
        (Formulation::HighOrder, true),
    ] {
        let mut s = Scene::small_box();
        s.solver.formulation = f;
        s.solver.single_precision = single;
        s.solver.threads = 1;
        let mut sim = Simulation::new(&s, 0.0).expect("the small box");
        for _ in 0..800 {
            sim.step();
        }
        let (u1, u3) = sim.displacements();
        let (v1, v3) = sim.velocities();
        let mut h: u64 = 1469598103934665603;
        for x in u1.iter().chain(u3.iter()).chain(v1.iter()).chain(v3.iter()) {
            h = (h ^ x.to_bits()).wrapping_mul(0x100000001b3);
        }
        let o = sim.outputs();
        println!(
            "{f:?} single={single}: {h:016x} probe {:e} {:e} opening {:e}",
            o.probe[1], o.probe2[1], o.opening
        );
    }
}
