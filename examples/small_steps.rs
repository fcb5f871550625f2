//! The fixed cost of a time step: small scenes, where what does not scale
//! with the particles dominates (issue #21, "Small scenes and small
//! communication steps").
//!
//! `cargo run --profile tool --example small_steps [-- --threads 1,2 --formulations 1,3 --rounds 3 --steps N --scenes 0,1,2]`
//!
//! Scenes: `Scene::small_box()` (2,401 particles) and the paper's scene at
//! l0 = 1 mm (5,151) and 0.5 mm (20,301) (`--scenes 0,1,2`; 3 adds
//! 0.25 mm, 80,601; 4 and 5 the box at 0.5 mm, 625, and 0.125 mm,
//! 9,409), each over the whole default run
//! (55 us) or its first `--steps N` steps. Three ways of stepping: `step`
//! (one `Simulation::step` per call), `call/step` (one
//! `Simulation::advance_to` per internal step, as an importer with a
//! communication step of one internal step calls fmi2DoStep) and `run` (one
//! `advance_to` for the whole run). Each figure is the best of `--rounds`
//! runs of a freshly built simulation [us per step]. Then, per way, the
//! least-squares line time = fixed + particles x marginal over the
//! sizes of the paper's scene: the fixed cost per step [us] and the marginal
//! rate [M updates/s]; with the box at three spacings (`--scenes 4,0,5`)
//! also time = fixed + sqrt(particles) x edge + particles x marginal, the
//! cost of the particles near the faces and the crack (their number grows
//! as the square root of the particles) apart from the fixed cost.

use mpscrack::engine::scene::Formulation;
use mpscrack::engine::{Scene, Simulation};
use std::time::Instant;

fn arg<T>(name: &str, default: &str, parse: impl Fn(&str) -> T) -> Vec<T> {
    let args: Vec<String> = std::env::args().collect();
    let v = args
        .iter()
        .position(|a| a == name)
        .map(|i| args[i + 1].clone())
        .unwrap_or_else(|| default.to_string());
    v.split(',').map(|x| parse(x.trim())).collect()
}

fn scenes() -> Vec<(&'static str, Scene)> {
    let mut mm1 = Scene::paper();
    mm1.mesh.spacing = 1e-3;
    let mut mm05 = Scene::paper();
    mm05.mesh.spacing = 0.5e-3;
    let mut fine = Scene::small_box();
    fine.mesh.spacing = 0.125e-3;
    let mut tiny = Scene::small_box();
    tiny.mesh.spacing = 0.5e-3;
    let mut mm025 = Scene::paper();
    mm025.mesh.spacing = 0.25e-3;
    vec![
        ("small_box", Scene::small_box()),
        ("paper 1 mm", mm1),
        ("paper 0.5 mm", mm05),
        ("paper 0.25 mm", mm025),
        ("small_box 0.5 mm", tiny),
        ("small_box 0.125 mm", fine),
    ]
}

/// Wall time per step [us] of `n` steps (None: the whole run) stepped the
/// way `way` says.
fn time_way(s: &Scene, way: usize, n: Option<u64>) -> (usize, u64, f64) {
    let mut sim = Simulation::new(s, 0.0).expect("scene builds");
    let stop = model_description::DEFAULT_STOP_TIME;
    let n = n.unwrap_or((stop / sim.dt()).ceil() as u64);
    let dt = sim.dt();
    let t = Instant::now();
    match way {
        0 => {
            for _ in 0..n {
                sim.step();
            }
        }
        1 => {
            for k in 1..=n {
                sim.advance_to(k as f64 * dt, |_| {}).expect("stable");
            }
        }
        _ => sim.advance_to(n as f64 * dt, |_| {}).expect("stable"),
    }
    let wall = t.elapsed().as_secs_f64();
    assert_eq!(sim.steps(), n);
    (sim.particles(), n, wall / n as f64 * 1e6)
}

/// Least squares y = a + b x.
fn fit(pts: &[(f64, f64)]) -> (f64, f64) {
    let m = pts.len() as f64;
    let (sx, sy) = pts.iter().fold((0.0, 0.0), |(a, b), p| (a + p.0, b + p.1));
    let (mx, my) = (sx / m, sy / m);
    let sxy: f64 = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let sxx: f64 = pts.iter().map(|p| (p.0 - mx) * (p.0 - mx)).sum();
    let b = sxy / sxx;
    (my - b * mx, b)
}

/// Least squares y = a + b sqrt(x) + c x (Cramer's rule on the normal
/// equations).
fn fit3(pts: &[(f64, f64)]) -> [f64; 3] {
    let basis = |x: f64| [1.0, x.sqrt(), x];
    let (mut m, mut r) = ([[0.0; 3]; 3], [0.0; 3]);
    for &(x, y) in pts {
        let b = basis(x);
        for i in 0..3 {
            r[i] += b[i] * y;
            for j in 0..3 {
                m[i][j] += b[i] * b[j];
            }
        }
    }
    let det = |m: [[f64; 3]; 3]| {
        m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
            - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
            + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
    };
    let d = det(m);
    [0, 1, 2].map(|k| {
        let mut mk = m;
        for i in 0..3 {
            mk[i][k] = r[i];
        }
        det(mk) / d
    })
}

fn main() {
    let threads = arg("--threads", "1,2", |x| {
        x.parse::<u32>().expect("--threads 1,2")
    });
    let forms = arg("--formulations", "1,3", |x| match x {
        "1" => Formulation::Paper,
        "2" => Formulation::Exact,
        "3" => Formulation::HighOrder,
        o => panic!("--formulations 1,2,3: unknown {o}"),
    });
    let rounds = arg("--rounds", "3", |x| x.parse::<usize>().expect("--rounds N"))[0];
    let steps = arg("--steps", "full", |x| match x {
        "full" => None,
        n => Some(n.parse::<u64>().expect("--steps N|full")),
    })[0];
    let only = arg("--scenes", "0,1,2", |x| {
        x.parse::<usize>().expect("--scenes 0,1,2")
    });
    let ways = ["step", "call/step", "run"];
    println!(
        "| formulation | threads | scene | particles | steps | step [us/step] | call/step [us/step] | run [us/step] |"
    );
    println!("|---|---|---|---|---|---|---|---|");
    let mut fits = Vec::new();
    let mut fits3 = Vec::new();
    for &f in &forms {
        for &t in &threads {
            let mut pts = vec![Vec::new(); ways.len()];
            let mut boxes = vec![Vec::new(); ways.len()];
            for (k, (name, mut s)) in scenes().into_iter().enumerate() {
                if !only.contains(&k) {
                    continue;
                }
                s.solver.formulation = f;
                s.solver.threads = t;
                let mut best = [f64::INFINITY; 3];
                let (mut np, mut ns) = (0, 0);
                for _ in 0..rounds {
                    for (w, b) in best.iter_mut().enumerate() {
                        let (p, n, us) = time_way(&s, w, steps);
                        (np, ns) = (p, n);
                        *b = b.min(us);
                    }
                }
                // The line through the paper's scene only (the box is
                // another geometry).
                for (w, b) in best.iter().enumerate() {
                    match k {
                        1..=3 => pts[w].push((np as f64, *b)),
                        _ => boxes[w].push((np as f64, *b)),
                    }
                }
                println!(
                    "| {} | {t} | {name} | {np} | {ns} | {:.1} | {:.1} | {:.1} |",
                    f.number(),
                    best[0],
                    best[1],
                    best[2]
                );
            }
            for (w, p) in pts.iter().enumerate().filter(|(_, p)| p.len() > 1) {
                let (a, b) = fit(p);
                fits.push((f.number(), t, ways[w], a, 1.0 / b));
            }
            for (w, p) in boxes.iter().enumerate().filter(|(_, p)| p.len() > 2) {
                let c = fit3(p);
                fits3.push((f.number(), t, ways[w], c));
            }
        }
    }
    println!();
    println!("| formulation | threads | way | fixed [us/step] | marginal [M updates/s] |");
    println!("|---|---|---|---|---|");
    for (f, t, w, a, r) in fits {
        println!("| {f} | {t} | {w} | {a:.1} | {r:.1} |");
    }
    if !fits3.is_empty() {
        println!();
        println!(
            "| formulation | threads | way | fixed [us/step] | edge [us/step per sqrt(particle)] | marginal [M updates/s] |"
        );
        println!("|---|---|---|---|---|---|");
        for (f, t, w, [a, b, c]) in fits3 {
            println!("| {f} | {t} | {w} | {a:.1} | {b:.3} | {:.1} |", 1.0 / c);
        }
    }
}
