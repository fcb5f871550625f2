//! The absorbing faces measured (docs/method.md, "Absorbing faces"):
//! reflection, stability and the cost of a truncated scene.
//!
//! `cargo run --release --example absorb -- [reflection|stability|cost|all] [NAME=VALUE]...`
//! with NAME one of `spacing` (l0 [m], default 1.25e-4, the paper's),
//! `formulation` (1, 2 or 3, default 1), `strength` (boundary.strength,
//! default the table's), `layers` (comma-separated thicknesses in
//! particles, default 10,20,40), `faces` (comma-separated of left, right,
//! bottom), `waves` (of P, S), `angles` (degrees, default 0,45), `cerjan`
//! (1: damp the displacement too), `costlayer` (the truncated scene's
//! layer in particles, default 20), `full` (0: skip the full plate in
//! the cost run), `stop` (the stability
//! run's length [s], default 100 times the paper's 55 us), `single` (1:
//! single precision in the stability run).
//!
//! Reflection: `engine::boundary::reflection` (a 1 MHz Gaussian packet
//! against the same scene with the face far away), for each face, wave,
//! angle and layer; the free face for comparison. Stability: the small box
//! with all three faces absorbing, its energy after the burst. Cost: the
//! paper's scene against a domain half as wide with absorbing sides.

use mpscrack::engine::analysis::Gate;
use mpscrack::engine::boundary::reflection::{reflection, Mode, Side};
use mpscrack::engine::scene::{Face, Formulation};
use mpscrack::engine::{Scene, Simulation};
use std::time::Instant;

struct Options {
    spacing: f64,
    formulation: i32,
    strength: Option<f64>,
    layers: Vec<usize>,
    faces: Vec<Side>,
    cerjan: bool,
    modes: Vec<Mode>,
    cost_layer: usize,
    angles: Vec<f64>,
    stop: f64,
    single: bool,
    full: bool,
}

fn base(o: &Options) -> Scene {
    let mut s = Scene::paper();
    s.mesh.spacing = o.spacing;
    s.crack.enabled = false;
    s.drive.width = 0.0;
    s.solver.threads = 1;
    s.solver.formulation = match o.formulation {
        1 => Formulation::Paper,
        2 => Formulation::Exact,
        _ => Formulation::HighOrder,
    };
    if let Some(k) = o.strength {
        s.boundary.strength = k;
    }
    s
}

fn reflection_table(o: &Options) {
    println!(
        "Reflection [dB] at 1 MHz, l0 = {} m, formulation {}, boundary.strength = {}{}",
        o.spacing,
        o.formulation,
        base(o).boundary.strength,
        if o.cerjan {
            ", displacement damped too"
        } else {
            ""
        }
    );
    let mut head = String::from("| face | wave | angle | free |");
    let mut rule = String::from("|---|---|---|---|");
    for l in &o.layers {
        head += &format!(" {l} l0 |");
        rule += "---|";
    }
    println!("{head}\n{rule}");
    for &side in &o.faces {
        for &mode in &o.modes {
            for &angle in &o.angles {
                let mut row = format!("| {side:?} | {mode:?} | {angle:.0} |");
                for layer in std::iter::once(0).chain(o.layers.iter().copied()) {
                    let r = reflection(&base(o), side, mode, angle, layer, o.cerjan)
                        .expect("measurement");
                    row += &format!(" {r:.1} |");
                }
                println!("{row}");
            }
        }
    }
}

/// A long run with waves in the layers of all three faces: the energy
/// after the burst at every 1000 steps, its largest rise.
fn stability(o: &Options) {
    let mut s = Scene::small_box();
    s.solver.threads = 1;
    s.solver.formulation = base(o).solver.formulation;
    s.solver.single_precision = o.single;
    if let Some(k) = o.strength {
        s.boundary.strength = k;
    }
    s.boundary.left = Face::Absorbing;
    s.boundary.right = Face::Absorbing;
    s.boundary.bottom = Face::Absorbing;
    s.boundary.layer = 10.0 * s.mesh.spacing;
    let mut sim = Simulation::new(&s, 0.0).expect("scene");
    sim.set_absorb_displacement(o.cerjan);
    let burst = s.drive.cycles / s.drive.frequency;
    sim.advance_to(burst, |_| {}).expect("stable");
    let e0 = sim.energy().total();
    let (mut prev, mut rise, mut samples) = (e0, 0.0f64, 0);
    let started = Instant::now();
    let every = 1000;
    let mut log = Vec::new();
    let dt = sim.dt();
    while sim.time() < o.stop {
        sim.advance_to(sim.time() + every as f64 * dt, |_| {})
            .expect("stable");
        let e = sim.energy().total();
        rise = rise.max((e - prev) / e0);
        prev = e;
        samples += 1;
        if samples % 20 == 1 {
            log.push((sim.time(), e / e0));
        }
        assert!(e.is_finite(), "energy {e} at t = {}", sim.time());
    }
    println!(
        "Stability: formulation {}{}, 12 mm box, layers of 10 l0 on left, right and bottom, {} steps to t = {:.3e} s ({:.0} times the paper's 55 us) in {:.1} s",
        o.formulation,
        if o.single { " (single precision)" } else { "" },
        sim.steps(),
        sim.time(),
        sim.time() / 55e-6,
        started.elapsed().as_secs_f64()
    );
    println!("| t [s] | E / E(end of burst) |\n|---|---|");
    for (t, r) in log.iter().take(12) {
        println!("| {t:.3e} | {r:.3e} |");
    }
    println!(
        "largest rise between samples of 1000 steps: {rise:.3e} E(end of burst); final E / E(end of burst) = {:.3e}",
        prev / e0
    );
}

/// The paper's scene against a domain half as wide with absorbing sides:
/// run time and probe 2's harmonic levels within the paper's gate.
fn cost(o: &Options) {
    let mut full = Scene::paper();
    full.mesh.spacing = o.spacing;
    full.solver.threads = 1;
    full.solver.formulation = base(o).solver.formulation;
    let mut half = full.clone();
    let w = full.geometry.width / 2.0;
    let shift = (full.geometry.width - w) / 2.0;
    half.geometry.width = w;
    for x in [
        &mut half.crack.x1,
        &mut half.drive.x1,
        &mut half.probe.x1,
        &mut half.probe2.x1,
    ] {
        *x -= shift;
    }
    half.drive.width = full.drive.width.min(w);
    half.boundary.left = Face::Absorbing;
    half.boundary.right = Face::Absorbing;
    half.boundary.layer = o.cost_layer as f64 * o.spacing;
    if let Some(k) = o.strength {
        half.boundary.strength = k;
    }
    let stop = 55e-6;
    let c3 = (full.material.C33 / full.material.density).sqrt();
    let f0 = full.drive.frequency;
    println!(
        "Cost: the paper's scene (l0 = {} m, formulation {}, 1 thread) to {stop:.1e} s, probe 2 harmonics before the bottom echo",
        o.spacing, o.formulation
    );
    println!(
        "| scene | particles | run time [s] | probe 2 h2 [dB] | h3 [dB] |\n|---|---|---|---|---|"
    );
    for (name, sc) in [
        ("full plate 50 mm", &full),
        (
            &*format!("half width 25 mm, absorbing sides {} l0", o.cost_layer),
            &half,
        ),
    ] {
        if !o.full && std::ptr::eq(sc, &full) {
            continue;
        }
        let dt = sc.time_step();
        let rec = mpscrack::engine::run::run(sc, stop, dt, |_| {}).expect("run");
        let gate = Gate::before_bottom_echo(sc.geometry.height, sc.probe2.x3, c3, f0)
            .expect("probe 2 above the bottom");
        let h = rec.harmonics(1, f0, gate);
        println!(
            "| {name} | {} | {:.1} | {:.2} | {:.2} |",
            rec.particles, rec.wall_seconds, h.h2_db, h.h3_db
        );
    }
}

fn main() {
    let mut args = std::env::args().skip(1);
    let what = args.next().unwrap_or_else(|| "all".into());
    let mut o = Options {
        spacing: 1.25e-4,
        formulation: 1,
        strength: None,
        layers: vec![10, 20, 40],
        faces: vec![Side::Left, Side::Right, Side::Bottom],
        cerjan: false,
        modes: vec![Mode::P, Mode::S],
        cost_layer: 20,
        angles: vec![0.0, 45.0],
        stop: 100.0 * 55e-6,
        single: false,
        full: true,
    };
    for a in args {
        let (k, v) = a.split_once('=').expect("NAME=VALUE");
        match k {
            "spacing" => o.spacing = v.parse().expect("spacing"),
            "formulation" => o.formulation = v.parse().expect("formulation"),
            "strength" => o.strength = Some(v.parse().expect("strength")),
            "layers" => o.layers = v.split(',').map(|x| x.parse().expect("layer")).collect(),
            "faces" => {
                o.faces = v
                    .split(',')
                    .map(|x| match x {
                        "left" => Side::Left,
                        "right" => Side::Right,
                        "bottom" => Side::Bottom,
                        _ => panic!("face {x}"),
                    })
                    .collect()
            }
            "cerjan" => o.cerjan = v == "1",
            "costlayer" => o.cost_layer = v.parse().expect("costlayer"),
            "waves" => {
                o.modes = v
                    .split(',')
                    .map(|x| if x == "P" { Mode::P } else { Mode::S })
                    .collect()
            }
            "angles" => o.angles = v.split(',').map(|x| x.parse().expect("angle")).collect(),
            "stop" => o.stop = v.parse().expect("stop"),
            "single" => o.single = v == "1",
            "full" => o.full = v != "0",
            _ => panic!("unknown option {k}"),
        }
    }
    if what == "reflection" || what == "all" {
        reflection_table(&o);
    }
    if what == "stability" || what == "all" {
        stability(&o);
    }
    if what == "cost" || what == "all" {
        cost(&o);
    }
}
