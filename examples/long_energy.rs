//! Energy over a long run of the paper's scene with the crack: ten times the
//! default stop time, free surfaces everywhere but the held top face, so the
//! energy must stay bounded after the burst.
//!
//! `cargo run --release --example long_energy [-- l0 stop]` (defaults 0.5e-3 m, 450e-6 s)

use mpscrack::engine::{Scene, Simulation};

fn main() {
    let args: Vec<f64> = std::env::args()
        .skip(1)
        .map(|a| a.parse().expect("number"))
        .collect();
    let l0 = args.first().copied().unwrap_or(0.5e-3);
    let stop = args.get(1).copied().unwrap_or(450e-6);
    let mut s = Scene::paper().at_courant_0_3();
    s.mesh.spacing = l0;
    let mut sim = Simulation::new(&s, 0.0).expect("paper scene");
    let every = 25e-6;
    sim.advance_to(6e-6, |_| {}).expect("stable");
    let e0 = sim.energy().total();
    println!("l0 = {l0} m, energy after the burst (6 us): {e0:.6e} J/m");
    println!("| t [us] | E / E(6 us) - 1 |");
    println!("|---|---|");
    let (mut lo, mut hi) = (0.0f64, 0.0f64);
    let mut t = every;
    while t <= stop + 1e-12 {
        sim.advance_to(t, |_| {}).expect("stable");
        let d = sim.energy().total() / e0 - 1.0;
        lo = lo.min(d);
        hi = hi.max(d);
        println!("| {:.0} | {d:+.3e} |", t * 1e6);
        t += every;
    }
    println!("range of E / E(6 us) - 1 over the run: [{lo:+.3e}, {hi:+.3e}]");
}
