//! The full sweep of the hard cases (the CI versions are in
//! tests/hard_cases/): for each case, whether it ran or was refused (and
//! the message), the largest displacement, the energy drift after the burst
//! and, where meaningful, the harmonic levels. Prints a markdown table.
//!
//! `cargo run --release --example hard_cases [-- [--out FILE] GROUP ...]`,
//! GROUP one of courant, penalty, anisotropy, drive, geometry, long,
//! blowup, faces (default: all; about 20 minutes on 2 cores); `--out
//! docs/hard-cases.md` also writes the table with its command.
//!
//! Harmonic levels are those of the second probe (10 mm below the crack of
//! the paper's scene), gated one period before the bottom echo, as in the
//! paper's-claim test of tests/engine_physics.rs, at l0 = 0.25 mm (the
//! coarsest spacing that carries 3 MHz). Energies are measured from one
//! drive period after the burst on (the driven face is then held: no work
//! is done), with Simulation::energy every microsecond.

use mpscrack::engine::analysis::{harmonics, Gate};
use mpscrack::engine::scene::{Formulation, GeometricForm};
use mpscrack::engine::{EngineError, Scene, Simulation};
use std::time::Instant;

/// One row of the table.
struct Row {
    group: &'static str,
    case: String,
    settings: String,
    outcome: String,
    max_u: String,
    drift: String,
    harmonics: String,
}

/// What a run showed.
struct Ran {
    max_u: f64,
    drift: (f64, f64),
    h: Option<(f64, f64)>,
    steps: u64,
    seconds: f64,
}

fn paper(l0: f64) -> Scene {
    let mut s = Scene::paper().at_courant_0_3();
    s.mesh.spacing = l0;
    s
}

fn gate_of(s: &Scene) -> Gate {
    let c33 = (s.material.C33 / s.material.density).sqrt();
    Gate::before_bottom_echo(s.geometry.height, s.probe2.x3, c33, s.drive.frequency)
        .unwrap_or(Gate::ALL)
}

/// Runs `sim` to `stop`: max |u| and the energy every microsecond, probe 2's
/// u3 every 20 ns for the harmonics within `gate` (if any).
fn run_sim(
    sim: &mut Simulation,
    s: &Scene,
    stop: f64,
    gate: Option<Gate>,
) -> Result<Ran, EngineError> {
    let t0 = Instant::now();
    let quiet = (s.drive.cycles + 1.0) / s.drive.frequency;
    let sample = 2e-8;
    let n = (stop / sample).round() as usize;
    let mut record = vec![sim.outputs_at(0.0).probe2[1]];
    let (mut max_u, mut e0, mut drift) = (0.0f64, f64::NAN, (f64::NAN, f64::NAN));
    for k in 1..=n {
        let t = k as f64 * sample;
        sim.advance_to(t, |_| {})?;
        let o = sim.outputs_at(t);
        record.push(o.probe2[1]);
        if k % 50 == 0 {
            let (u1, u3) = sim.displacements();
            max_u = u1
                .iter()
                .chain(u3.iter())
                .fold(max_u, |a, b| a.max(b.abs()));
            if t >= quiet {
                let e = sim.energy().total();
                if e0.is_nan() {
                    e0 = e;
                } else {
                    let r = e / e0 - 1.0;
                    drift = (r.min(drift.0), r.max(drift.1));
                }
            }
        }
    }
    let h = gate.map(|g| {
        let h = harmonics(&record, 0.0, sample, s.drive.frequency, g);
        (h.h2_db, h.h3_db)
    });
    Ok(Ran {
        max_u,
        drift,
        h,
        steps: sim.steps(),
        seconds: t0.elapsed().as_secs_f64(),
    })
}

fn settings_of(s: &Scene) -> String {
    let m = &s.material;
    let form = match (s.solver.formulation, s.solver.geometry) {
        (Formulation::Paper, GeometricForm::Linearised) => "lin",
        (Formulation::Paper, GeometricForm::Current) => "cur",
        (_, GeometricForm::Linearised) => "formulation 2, lin",
        (_, GeometricForm::Current) => "formulation 2, cur",
    };
    format!(
        "l0 {} mm, {} x {} mm, C {:.4}/{:.4}/{:.4}/{:.4} GPa, crack {}, k' {}, A {:.3e} m, Courant {}, {form}",
        s.mesh.spacing * 1e3,
        s.geometry.width * 1e3,
        s.geometry.height * 1e3,
        m.C11 / 1e9,
        m.C13 / 1e9,
        m.C33 / 1e9,
        m.C55 / 1e9,
        if s.crack.enabled {
            format!(
                "{} mm at ({}, {}) mm, {:.0} deg",
                s.crack.length * 1e3,
                s.crack.x1 * 1e3,
                s.crack.x3 * 1e3,
                s.crack.angle.to_degrees()
            )
        } else {
            "none".into()
        },
        s.crack.penalty,
        s.drive.amplitude,
        s.solver.courant,
    ) + &faces_of(s)
}

/// The crack-face settings beyond the paper's, where set.
fn faces_of(s: &Scene) -> String {
    let c = &s.crack;
    let mut out = String::new();
    if c.closure_pressure > 0.0 {
        out += &format!(", p0 {} kPa", c.closure_pressure / 1e3);
    }
    if c.gap > 0.0 {
        out += &format!(", gap {} nm", c.gap * 1e9);
    }
    if c.friction > 0.0 {
        out += &format!(", mu {}", c.friction);
    }
    if c.roughness > 0.0 {
        out += &format!(", roughness {} nm (seed {})", c.roughness * 1e9, c.seed);
    }
    if !s.cracks.is_empty() {
        out += &format!(", {} more crack(s)", s.cracks.len());
    }
    out
}

/// One case: build (with or without the stability check), run, tabulate.
fn case(
    group: &'static str,
    name: &str,
    s: &Scene,
    stop: f64,
    gate: Option<Gate>,
    checked: bool,
) -> Row {
    let built = if checked {
        Simulation::new(s, 0.0)
    } else {
        Simulation::new_without_stability_check(s, 0.0)
    };
    let mut row = Row {
        group,
        case: name.to_string(),
        settings: format!("{}, {:.0} us", settings_of(s), stop * 1e6),
        outcome: String::new(),
        max_u: String::new(),
        drift: String::new(),
        harmonics: String::new(),
    };
    let mut sim = match built {
        Err(e) => {
            row.outcome = format!("refused: {e}");
            return row;
        }
        Ok(sim) => sim,
    };
    let pairs = sim.faces().map_or(0, |f| f.pairs.len());
    let ratio = sim.dt() / sim.stability_limit();
    match run_sim(&mut sim, s, stop, gate) {
        Err(e) => row.outcome = format!("**blow-up** reported: {e}"),
        Ok(r) => {
            row.outcome = format!(
                "ran{} ({} steps, {:.1} s, dt/limit {ratio:.3}, {pairs} pairs)",
                if checked { "" } else { " unchecked" },
                r.steps,
                r.seconds
            );
            let a = s.drive.amplitude.abs().max(1e-30);
            row.max_u = format!("{:.2} A", r.max_u / a);
            row.drift = if r.drift.0.is_nan() {
                "n/a (run ends before the quiet time)".into()
            } else {
                format!("[{:+.1e}, {:+.1e}]", r.drift.0, r.drift.1)
            };
            if let Some((h2, h3)) = r.h {
                row.harmonics = format!("{h2:.1} / {h3:.1}");
            }
        }
    }
    row
}

/// A refusal expected at construction (no run).
fn refusal(group: &'static str, name: &str, s: &Scene) -> Row {
    let outcome = match Simulation::new(s, 0.0) {
        Err(e) => format!("refused: {e}"),
        Ok(_) => "**accepted**".into(),
    };
    Row {
        group,
        case: name.into(),
        settings: settings_of(s),
        outcome,
        max_u: String::new(),
        drift: String::new(),
        harmonics: String::new(),
    }
}

fn courant(rows: &mut Vec<Row>) {
    for (formulation, form) in [
        (Formulation::Paper, GeometricForm::Linearised),
        (Formulation::Paper, GeometricForm::Current),
        (Formulation::Exact, GeometricForm::Linearised),
    ] {
        let mut s = paper(0.25e-3);
        s.solver.geometry = form;
        s.solver.formulation = formulation;
        let sim = Simulation::new(&s, 0.0).expect("paper scene");
        let at03 = 0.3 * sim.stability_limit() / sim.dt();
        // A Courant number where the elastic limit binds, below it (the
        // contact springs' part shrinks as dt^2): formulation 2's limit is
        // near 1.1.
        let probe = if formulation == Formulation::Paper {
            1.5
        } else {
            1.0
        };
        s.solver.courant = probe;
        let sim = Simulation::new(&s, 0.0).expect("probe courant");
        let limit = probe * sim.stability_limit() / sim.dt();
        let edge = 0.98 * limit;
        s.solver.courant = edge * (1.0 - 1e-6);
        let below = Simulation::new(&s, 0.0).is_ok();
        s.solver.courant = edge * (1.0 + 1e-6);
        let above = match Simulation::new(&s, 0.0) {
            Err(e) => format!("refused: {e}"),
            Ok(_) => "**accepted**".into(),
        };
        rows.push(Row {
            group: "courant",
            case: format!("{formulation:?}, {form:?}: limit and refusal"),
            settings: "paper scene, l0 0.25 mm, crack".into(),
            outcome: format!(
                "at Courant 0.3 the limit is Courant {at03:.4} (dt / limit {:.4}, margin x{:.2}); at {probe} it is {limit:.5} (elastic); {:.7} accepted: {below}; {:.7}: {above}",
                0.3 / at03,
                at03 / 0.3,
                edge * (1.0 - 1e-6),
                edge * (1.0 + 1e-6)
            ),
            max_u: String::new(),
            drift: String::new(),
            harmonics: String::new(),
        });
    }
    // The limit is real: just below and above it, without the check.
    let mut s = paper(1e-3);
    s.solver.courant = 1.5;
    let sim = Simulation::new(&s, 0.0).unwrap();
    let limit = 1.5 * sim.stability_limit() / sim.dt();
    for f in [0.99, 1.02] {
        let mut t = s.clone();
        t.solver.courant = limit * f;
        rows.push(case(
            "courant",
            &format!("{f} x the limit, unchecked"),
            &t,
            4000.0 * t.time_step(),
            None,
            false,
        ));
    }
}

fn penalty(rows: &mut Vec<Row>) {
    let base = paper(0.25e-3);
    let g = gate_of(&base);
    let mut none = base.clone();
    none.crack.enabled = false;
    rows.push(case("penalty", "no crack", &none, g.end, Some(g), true));
    for k in [0.01, 0.03, 0.1, 0.3, 1.0, 1.5, 1.9] {
        let mut s = base.clone();
        s.crack.penalty = k;
        rows.push(case(
            "penalty",
            &format!("k' = {k}"),
            &s,
            g.end,
            Some(g),
            true,
        ));
    }
    for k in [1.91, 1.95] {
        let mut s = base.clone();
        s.crack.penalty = k;
        rows.push(refusal("penalty", &format!("k' = {k}"), &s));
    }
    // Long runs: where the one-sided spring starts pumping energy.
    for k in [0.1, 0.5, 1.0, 1.5, 1.9] {
        let mut s = paper(0.5e-3);
        s.crack.penalty = k;
        rows.push(case(
            "penalty",
            &format!("k' = {k}, long run"),
            &s,
            550e-6,
            None,
            true,
        ));
    }
}

fn anisotropy(rows: &mut Vec<Row>) {
    let cases: [(&str, f64, f64, f64, f64); 7] = [
        ("C11/C33 = 50", 755.0, 8.0, 15.1, 6.5),
        ("C33/C11 = 50", 15.1, 8.0, 755.0, 6.5),
        ("C11 = C33", 125.5, 8.0, 125.5, 6.5),
        (
            "isotropic (formulation 1 at equality)",
            21.0,
            8.0,
            21.0,
            6.5,
        ),
        ("C13 < 0", 125.5, -8.0, 15.1, 6.5),
        (
            "barely positive definite (C55 = 1e-3 C33)",
            125.5,
            f64::NAN,
            15.1,
            0.0151,
        ),
        (
            "formulation 1 at equality with the paper's C55",
            125.5,
            f64::NAN,
            15.1,
            6.5,
        ),
    ];
    for (name, c11, c13, c33, c55) in cases {
        let mut s = paper(0.25e-3);
        let m = &mut s.material;
        m.C11 = c11 * 1e9;
        m.C33 = c33 * 1e9;
        m.C55 = c55 * 1e9;
        m.C13 = if c13.is_nan() {
            ((m.C11 - 2.0 * m.C55) * (m.C33 - 2.0 * m.C55)).sqrt() * (1.0 - 1e-12)
        } else {
            c13 * 1e9
        };
        let pd = m.C13 / (m.C11 * m.C33).sqrt();
        let g = gate_of(&s);
        let mut row = case("anisotropy", name, &s, g.end, Some(g), true);
        row.case = format!("{name} (C13 / sqrt(C11 C33) = {pd:.5})");
        rows.push(row);
    }
    let mut s = paper(0.25e-3);
    s.material.C13 = 1.01 * (s.material.C11 * s.material.C33).sqrt();
    rows.push(refusal("anisotropy", "not positive definite", &s));
    let mut s = paper(0.25e-3);
    s.material.C11 = 21e9;
    s.material.C33 = 21e9;
    s.material.C13 = 8e9 * (1.0 + 1e-9);
    rows.push(refusal("anisotropy", "just past formulation 1", &s));
}

fn drive(rows: &mut Vec<Row>) {
    let g = gate_of(&paper(0.25e-3));
    for (form, amp) in [
        (GeometricForm::Linearised, 10e-6),
        (GeometricForm::Current, 1e-6),
        (GeometricForm::Current, 10e-6),
        (GeometricForm::Current, 12.5e-6),
    ] {
        let mut s = paper(0.25e-3);
        s.solver.geometry = form;
        s.drive.amplitude = amp;
        rows.push(case(
            "drive",
            &format!("{form:?}, {} um", amp * 1e6),
            &s,
            55e-6,
            Some(g),
            true,
        ));
    }
    // A coarser lattice: 10 um is 0.02 l0 instead of 0.04 l0.
    let mut s = paper(0.5e-3);
    s.solver.geometry = GeometricForm::Current;
    s.drive.amplitude = 10e-6;
    rows.push(case(
        "drive",
        "Current, 10 um, l0 0.5 mm",
        &s,
        150e-6,
        None,
        true,
    ));
    // The same without the crack: the current form's own energy drift.
    let mut s = paper(0.25e-3);
    s.solver.geometry = GeometricForm::Current;
    s.drive.amplitude = 10e-6;
    s.crack.enabled = false;
    rows.push(case(
        "drive",
        "Current, 10 um, no crack",
        &s,
        55e-6,
        Some(g),
        true,
    ));
    let mut s = paper(0.25e-3);
    s.drive.amplitude = 13e-6;
    rows.push(refusal("drive", "13 um", &s));
}

fn geometry(rows: &mut Vec<Row>) {
    use std::f64::consts::{FRAC_PI_2, PI};
    let l0 = 0.25e-3;
    type Tweak = Box<dyn Fn(&mut Scene)>;
    let cases: Vec<(&str, Tweak)> = vec![
        (
            "surface-breaking: vertical from the bottom face",
            Box::new(move |s| {
                s.crack.angle = FRAC_PI_2;
                s.crack.x1 = 0.025 + l0 / 2.0;
                s.crack.x3 = 0.001;
            }),
        ),
        (
            "vertical from the bottom face, on a particle column",
            Box::new(|s| {
                s.crack.angle = FRAC_PI_2;
                s.crack.x3 = 0.001;
            }),
        ),
        (
            "horizontal on the bottom face",
            Box::new(|s| s.crack.x3 = 0.0),
        ),
        ("reaching the left face", Box::new(|s| s.crack.x1 = 0.001)),
        ("2 l0 long", Box::new(move |s| s.crack.length = 2.0 * l0)),
        (
            "inclined 30 degrees",
            Box::new(|s| s.crack.angle = 30f64.to_radians()),
        ),
        (
            "inclined 45 degrees",
            Box::new(|s| s.crack.angle = 45f64.to_radians()),
        ),
        (
            "angle pi (the same line as 0)",
            Box::new(|s| s.crack.angle = PI),
        ),
        (
            "along the top face (angle pi)",
            Box::new(|s| {
                s.crack.angle = PI;
                s.crack.x3 = 0.1;
            }),
        ),
        (
            "probe A on the upper crack face",
            Box::new(move |s| s.probe.x3 = 0.0375 + l0 / 2.0),
        ),
        (
            "aperture 1 mm (narrower than the crack)",
            Box::new(|s| s.drive.width = 0.001),
        ),
    ];
    for (name, tweak) in cases {
        let mut s = paper(l0);
        tweak(&mut s);
        let g = gate_of(&s);
        rows.push(case("geometry", name, &s, g.end, Some(g), true));
    }
    let mut s = paper(l0);
    s.crack.x3 = 0.1;
    rows.push(refusal("geometry", "horizontal on the top face", &s));
    let mut s = paper(l0);
    s.drive.width = l0 / 2.0;
    s.drive.x1 = 0.025 + l0 / 2.0;
    rows.push(refusal("geometry", "aperture between two particles", &s));
}

fn long(rows: &mut Vec<Row>) {
    for form in [GeometricForm::Linearised, GeometricForm::Current] {
        let mut s = paper(0.5e-3);
        s.solver.geometry = form;
        rows.push(case(
            "long",
            &format!("{form:?}, 10 x the default stop time"),
            &s,
            550e-6,
            None,
            true,
        ));
    }
}

fn blowup(rows: &mut Vec<Row>) {
    let mut inclined = paper(1e-3);
    inclined.crack.angle = 30f64.to_radians();
    inclined.crack.penalty = 2.0;
    let mut fast = inclined.clone();
    fast.solver.courant = 1.0;
    let mut horizontal = paper(1e-3);
    horizontal.crack.penalty = 1.95;
    // Each refused, then run without the check. The first is above the
    // springs' limit but never all engaged together: the energy-consistent
    // contact keeps it bounded.
    for (name, s) in [
        ("30-degree crack, k' = 2", inclined),
        ("30-degree crack, k' = 2, Courant 1", fast),
        ("horizontal crack, k' = 1.95", horizontal),
    ] {
        rows.push(refusal("blowup", name, &s));
        rows.push(case(
            "blowup",
            "the same, unchecked",
            &s,
            60e-6,
            None,
            false,
        ));
    }
}

/// The crack faces beyond the paper on the paper's scene: closure
/// pressure, gap, friction, roughness, a second crack.
fn faces(rows: &mut Vec<Row>) {
    let base = paper(0.25e-3);
    let g = gate_of(&base);
    type Tweak = fn(&mut Scene);
    let tweaks: [(&str, Tweak); 9] = [
        ("closure pressure 10 kPa", |s| {
            s.crack.closure_pressure = 1e4
        }),
        ("closure pressure 30 kPa", |s| {
            s.crack.closure_pressure = 3e4
        }),
        ("closure pressure 100 kPa", |s| {
            s.crack.closure_pressure = 1e5
        }),
        ("gap 5 nm", |s| s.crack.gap = 5e-9),
        ("gap 20 nm", |s| s.crack.gap = 20e-9),
        ("friction 0.5", |s| s.crack.friction = 0.5),
        ("friction 0.5, closure pressure 30 kPa", |s| {
            s.crack.friction = 0.5;
            s.crack.closure_pressure = 3e4;
        }),
        ("roughness 5 nm (seed 0)", |s| s.crack.roughness = 5e-9),
        ("a second crack 8 mm aside", |s| {
            let mut c = s.crack.clone();
            c.x1 += 8e-3;
            s.cracks.push(c);
        }),
    ];
    for (name, f) in tweaks {
        let mut s = base.clone();
        f(&mut s);
        rows.push(case("faces", name, &s, g.end, Some(g), true));
    }
}

fn main() {
    let mut args: Vec<String> = std::env::args().skip(1).collect();
    let out = args.iter().position(|a| a == "--out").map(|k| {
        let path = args.get(k + 1).cloned().expect("--out FILE");
        args.drain(k..=k + 1);
        path
    });
    let want = |g: &str| args.is_empty() || args.iter().any(|a| a == g);
    let mut rows = Vec::new();
    type Group = fn(&mut Vec<Row>);
    let groups: [(&str, Group); 8] = [
        ("courant", courant),
        ("penalty", penalty),
        ("anisotropy", anisotropy),
        ("drive", drive),
        ("geometry", geometry),
        ("long", long),
        ("blowup", blowup),
        ("faces", faces),
    ];
    for (name, f) in groups {
        if want(name) {
            let t = Instant::now();
            f(&mut rows);
            eprintln!("{name}: {:.0} s", t.elapsed().as_secs_f64());
        }
    }
    let mut md = String::new();
    md += "| group | case | settings | outcome | max abs u | energy drift after the burst | 2nd / 3rd harmonic (dB re 1st) |\n";
    md += "|---|---|---|---|---|---|---|\n";
    let cell = |s: &str| s.replace('|', "\\|");
    for r in &rows {
        md += &format!(
            "| {} | {} | {} | {} | {} | {} | {} |\n",
            r.group,
            cell(&r.case),
            cell(&r.settings),
            cell(&r.outcome),
            r.max_u,
            r.drift,
            r.harmonics
        );
    }
    print!("{md}");
    if let Some(path) = out {
        let cpu = std::fs::read_to_string("/proc/cpuinfo")
            .ok()
            .and_then(|c| {
                c.lines()
                    .find(|l| l.starts_with("model name"))
                    .map(|l| l.split(':').nth(1).unwrap_or("").trim().to_string())
            })
            .unwrap_or_else(|| "unknown CPU".into());
        let threads = std::thread::available_parallelism().map_or(1, |n| n.get());
        let doc = format!(
            "# Hard cases: the full sweep\n\nWritten by `cargo run --release --example hard_cases -- --out docs/hard-cases.md` \
             ({threads} threads, {cpu}); the CI versions are in `tests/hard_cases/`. Each case runs stably to its \
             end with finite outputs, or is refused up front with the message shown. Energies from one drive period \
             after the burst on (every microsecond); harmonic levels of the second probe (10 mm below the crack), \
             gated one period before the bottom echo, at l0 = 0.25 mm unless stated.\n\n{md}"
        );
        std::fs::write(&path, doc).unwrap_or_else(|e| panic!("{path}: {e}"));
        eprintln!("wrote {path}");
    }
}
