//! The highest frequency the eq. (6) stencil carries for a longitudinal wave
//! along x3 (the direction of the paper's transmitted wave), against the
//! particle spacing: above it a lattice transmits nothing, so its spectrum
//! decays smoothly whatever the physics.
//!
//! `cargo run --release --example cutoff`
//!
//! For a mode exp(i k x3) the gradient and divergence of eq. (1)-(2) are
//! i g(k), g = d/n0 sum w z sin(k z) / r^2, and the Laplacian of eq. (3) is
//! -L(k), L = 2d/n0 sum w (1 - cos(k z)) / r^2, so
//! rho omega^2 = (C33 - 2 C55) g^2 + 2 C55 L; the cut-off is its maximum
//! over 0 < k l0 <= pi.

use mpscrack::engine::kernel::{lattice_offsets, weight};
use mpscrack::engine::Scene;

fn main() {
    let s = Scene::paper();
    let (m, re) = (&s.material, s.mesh.radius);
    let offs = lattice_offsets(re);
    let w = |dx: i32, dz: i32| weight(((dx * dx + dz * dz) as f64).sqrt(), re);
    let n0: f64 = offs.iter().map(|&(dx, dz)| w(dx, dz)).sum();
    // omega^2 l0^2 for k l0 = q.
    let omega2 = |q: f64| {
        let (mut g, mut lap) = (0.0, 0.0);
        for &(dx, dz) in &offs {
            let r2 = (dx * dx + dz * dz) as f64;
            g += w(dx, dz) * dz as f64 * (q * dz as f64).sin() / r2;
            lap += w(dx, dz) * (1.0 - (q * dz as f64).cos()) / r2;
        }
        let (g, lap) = (2.0 / n0 * g, 4.0 / n0 * lap);
        ((m.C33 - 2.0 * m.C55) * g * g + 2.0 * m.C55 * lap) / m.density
    };
    let (q, o2) = (1..=10_000)
        .map(|i| {
            let q = std::f64::consts::PI * i as f64 / 10_000.0;
            (q, omega2(q))
        })
        .fold((0.0, 0.0), |a, b| if b.1 > a.1 { b } else { a });
    println!("| l0 [mm] | cut-off of the P wave along x3 [MHz] |");
    println!("|---|---|");
    for l0 in [0.5e-3, 0.25e-3, 0.125e-3, 0.0625e-3] {
        println!(
            "| {} | {:.2} |",
            l0 * 1e3,
            o2.sqrt() / l0 / (2.0 * std::f64::consts::PI) / 1e6
        );
    }
    println!("(maximum at k l0 = {q:.4})");
}
