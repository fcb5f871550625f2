//! A single clapping interface in a one-dimensional column against the
//! exact solution of a unilateral contact (Richardson 1979): closure
//! pressure and initial gap of the crack faces.
//!
//! Goal: the crack-face contact law with `crack.closurePressure` p0 and
//! `crack.gap` g0 transmits what a unilateral interface between two
//! identical half-spaces transmits.
//! Setup: a strip periodic in x1 (4 particles across, l0 = 0.125 mm, so a
//! plane P wave along x3 at the speed sqrt(C33 / rho)), 50 mm tall, the
//! whole top face driven by the paper's burst with 10 cycles at 1 MHz, a
//! crack across the whole period 20 mm below the top, the probe 5 mm below
//! the crack; k' = 1 (the interface spring's compliance is negligible:
//! omega Z / 2K = 3e-5). Everything reflected from the crack and the top
//! face reaches the probe only after the transmitted burst has passed it,
//! and the bottom echo later still; the record ends before either.
//! Reference: the exact response of a rigid unilateral interface to the
//! incident wave, integrated here independently of the engine from the
//! record on the crack line of the same column without the crack (the wave
//! that arrives there): incident stress s_i = Z v_i (Z = rho c, tension
//! positive). Closed, the interface transmits s_i; it opens when
//! s_i exceeds p0 and then transmits p0 while the opening grows at
//! 2 (s_i - p0) / Z; it closes when the opening is back to 0. An initial
//! gap g0 is an opening of g0 at the start (so the faces first touch when
//! the incident displacement reaches g0 / 2).
//! Tolerance: the transmitted levels at f0, 2 f0 and 3 f0 (DTFT of the
//! whole transmitted burst; dispersion between crack and probe changes
//! phases, not these magnitudes) within 0.5 dB of the reference for the
//! fundamental, 1 dB for harmonics above -30 dB and 3 dB for weaker ones
//! (near the opening threshold). Measured: p0 / S = 0.25: 2f0 / 3f0
//! -15.05 / -27.15 dB against -15.46 / -26.36; 0.5: -17.57 / -27.64
//! against -18.08 / -27.60; 0.75: -33.4 / -36.7 against -36.0 / -38.1;
//! 1.25 (never opens): no harmonics. Gap: the first contact within 0.02
//! periods of the exact time (measured in the printout); a gap of 2.2
//! times the incident displacement never closes and nothing is
//! transmitted (exactly zero below the crack).

use mpscrack::engine::analysis::{amplitude_at, db};
use mpscrack::engine::scene::Probe;
use mpscrack::engine::{Scene, Simulation};

const L0: f64 = 0.125e-3;

fn column() -> Scene {
    let mut s = Scene::paper().at_courant_0_3();
    s.mesh.spacing = L0;
    s.geometry.width = 4.0 * L0;
    s.geometry.height = 50e-3;
    s.geometry.periodic_x1 = true;
    s.drive.x1 = 2.0 * L0;
    s.drive.width = 1e-3;
    s.drive.cycles = 10.0;
    s.drive.amplitude = 1e-9;
    s.crack.x1 = 2.0 * L0;
    // Midway between two particle rows (where a horizontal crack lies).
    s.crack.x3 = 30e-3 + 0.5 * L0;
    s.crack.length = 1.5e-3;
    s.crack.penalty = 1.0;
    s.probe = Probe {
        x1: 2.0 * L0,
        x3: 25e-3,
        ..Probe::default()
    };
    // The second probe on the crack line: the incident wave there.
    s.probe2 = Probe {
        x1: 2.0 * L0,
        x3: s.crack.x3,
        ..Probe::default()
    };
    s
}

/// u3 at the probe and at the second probe every time step until the
/// transmitted burst has passed the probe.
fn record(s: &Scene) -> (Vec<f64>, Vec<f64>, f64) {
    let mut sim = Simulation::new(s, 0.0).unwrap();
    let c = (s.material.C33 / s.material.density).sqrt();
    let stop = (s.geometry.height - s.probe.x3) / c + (s.drive.cycles + 1.0) / s.drive.frequency;
    let n = (stop / sim.dt()).ceil() as usize;
    let (mut u, mut w) = (vec![sim.outputs().probe[1]], vec![sim.outputs().probe2[1]]);
    for _ in 0..n {
        sim.step();
        u.push(sim.outputs().probe[1]);
        w.push(sim.outputs().probe2[1]);
    }
    (u, w, sim.dt())
}

/// The exact transmitted displacement of a rigid unilateral interface
/// under closure pressure p0 with initial gap g0, for the incident
/// displacement record `u` (sampled every dt; Z the impedance).
fn unilateral(u: &[f64], dt: f64, z: f64, p0: f64, g0: f64) -> Vec<f64> {
    let mut out = vec![u[0]];
    let (mut open, mut gap) = (g0 > 0.0, g0);
    let mut ut = u[0];
    for k in 1..u.len() {
        let v = (u[k] - u[k - 1]) / dt;
        let stress = z * v;
        if !open && stress > p0 {
            open = true;
            gap = 0.0;
        }
        let vt = if open {
            gap += 2.0 * (stress - p0) / z * dt;
            if gap <= 0.0 {
                open = false;
                v
            } else {
                p0 / z
            }
        } else {
            v
        };
        ut += vt * dt;
        out.push(ut);
    }
    out
}

/// Levels of x at f0, 2 f0, 3 f0 [dB re the incident's fundamental].
fn levels(x: &[f64], dt: f64, f0: f64, base: f64) -> [f64; 3] {
    [1.0, 2.0, 3.0].map(|n| db(amplitude_at(x, dt, n * f0), base))
}

#[test]
fn closure_pressure_and_gap_against_the_unilateral_interface() {
    let s = column();
    let f0 = s.drive.frequency;
    let z = (s.material.C33 * s.material.density).sqrt();
    let mut none = s.clone();
    none.crack.enabled = false;
    // The incident wave on the crack line; the exact rule applied there
    // gives the transmitted wave there, whose levels the probe below sees.
    let (_, inc, dt) = record(&none);
    let base = amplitude_at(&inc, dt, f0);
    let peak_v = inc
        .windows(2)
        .map(|w| ((w[1] - w[0]) / dt).abs())
        .fold(0.0, f64::max);
    let peak_u = inc.iter().fold(0.0f64, |a, b| a.max(b.abs()));
    let stress = z * peak_v;
    println!("incident: stress amplitude S = {stress:.4e} Pa, displacement {peak_u:.4e} m");

    let mut cases: Vec<(String, f64, f64)> = Vec::new();
    // (p0 = 0 is left out: the opening then returns to zero exactly at the
    // end of each compressive half cycle, so whether the faces touch
    // again hangs on round-off of either solution.)
    for ratio in [0.25, 0.5, 0.75, 1.25] {
        cases.push((format!("p0 / S = {ratio}"), ratio * stress, 0.0));
    }
    for (name, p0, g0) in cases {
        let mut c = s.clone();
        c.crack.closure_pressure = p0;
        c.crack.gap = g0;
        let (got, _, _) = record(&c);
        let want = unilateral(&inc, dt, z, p0, g0);
        let (lg, lw) = (levels(&got, dt, f0, base), levels(&want, dt, f0, base));
        println!(
            "{name}: transmitted f0 / 2f0 / 3f0 {:.2} / {:.2} / {:.2} dB, exact {:.2} / {:.2} / {:.2} dB",
            lg[0], lg[1], lg[2], lw[0], lw[1], lw[2]
        );
        assert!(
            (lg[0] - lw[0]).abs() < 0.5,
            "{name}: fundamental {lg:?} vs {lw:?}"
        );
        for h in 1..3 {
            // Harmonics far below the fundamental (an interface that never
            // opens) are round-off of both: compare only audible ones.
            if lw[h] > -60.0 {
                // Near the opening threshold (weak harmonics) the open
                // fraction of each cycle hangs on the few percent by which
                // the lattice's interface stress differs from the
                // continuum's.
                let tol = if lw[h] > -30.0 { 1.0 } else { 3.0 };
                assert!((lg[h] - lw[h]).abs() < tol, "{name}: {lg:?} vs {lw:?}");
            } else {
                assert!(lg[h] < -50.0, "{name}: {lg:?} vs {lw:?}");
            }
        }
    }

    // An initial gap: the faces first touch when the incident displacement
    // reaches g0 / 2 (the upper face, free, moves twice the incident
    // displacement). Exact: the first sample where 2 |u_i - u_i(0)| >= g0
    // on the crack line (the burst starts downwards, closing the gap).
    let period = 1.0 / f0;
    for ratio in [1.2, 1.6, 1.9] {
        let g0 = ratio * peak_u;
        let exact = inc.iter().position(|&u| 2.0 * (inc[0] - u) >= g0);
        let mut c = s.clone();
        c.crack.gap = g0;
        let mut sim = Simulation::new(&c, 0.0).unwrap();
        let mut touched = None;
        for k in 1..inc.len() {
            sim.step();
            if sim.outputs().contact_ratio > 0.0 {
                touched = Some(k);
                break;
            }
        }
        let (e, t) = (exact.unwrap(), touched.expect("the faces never touched"));
        let lag = (t as f64 - e as f64) * dt / period;
        println!("g0 = {ratio} u_i: first contact at step {t}, exact {e} ({lag:+.4} periods)");
        assert!(lag.abs() < 0.02, "g0 = {ratio} u_i: {t} vs {e}");
    }
    // A gap wider than twice the incident displacement never closes: the
    // column below the crack stays at rest.
    let mut c = s.clone();
    c.crack.gap = 2.2 * peak_u;
    assert!(inc.iter().all(|&u| 2.0 * (inc[0] - u) < c.crack.gap));
    let (got, _, _) = record(&c);
    let moved = got.iter().fold(0.0f64, |a, b| a.max(b.abs()));
    println!("g0 = 2.2 u_i: max |u| below the crack {moved:.3e} m");
    assert!(moved == 0.0, "{moved}");
}

/// Goal: rough faces are a seeded, reproducible gap sample of the stated
/// spread; bad face parameters are refused naming the field.
/// Setup: the paper's scene at l0 = 0.25 mm with a 20 mm crack (81 pairs),
/// crack.roughness 1 nm.
/// Reference: the same seed gives the same offsets, another seed others;
/// the sample's standard deviation is the parameter.
/// Tolerance: the standard deviation of 81 normal samples within 25 % of
/// sigma (about 3 of its standard errors); the mean within 0.5 sigma.
#[test]
fn rough_faces_are_seeded_and_bad_face_parameters_are_refused() {
    let mut s = Scene::paper();
    s.mesh.spacing = 0.25e-3;
    s.crack.length = 20e-3;
    s.crack.roughness = 1e-9;
    let offsets = |s: &Scene| -> Vec<f64> {
        let sim = Simulation::new(s, 0.0).unwrap();
        sim.faces()
            .unwrap()
            .pairs
            .iter()
            .map(|p| p.offset)
            .collect()
    };
    let a = offsets(&s);
    assert_eq!(a, offsets(&s));
    let mut other = s.clone();
    other.crack.seed = 7;
    assert_ne!(a, offsets(&other));
    let n = a.len() as f64;
    let mean = a.iter().sum::<f64>() / n;
    let sd = (a.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
    println!("{} pairs: mean {mean:.3e} m, sd {sd:.3e} m", a.len());
    assert!(
        (sd / 1e-9 - 1.0).abs() < 0.25 && mean.abs() < 0.5e-9,
        "{sd} {mean}"
    );
    s.crack.roughness = 0.0;
    assert!(offsets(&s).iter().all(|&x| x == 0.0));

    let refused = |f: &dyn Fn(&mut Scene), field: &str| {
        let mut b = Scene::paper();
        f(&mut b);
        let e = Simulation::new(&b, 0.0).err().expect("accepted");
        assert!(e.to_string().contains(field), "{field}: {e}");
    };
    refused(&|b| b.crack.gap = 1e-3, "crack.gap");
    refused(&|b| b.crack.gap = -1e-9, "crack.gap");
    refused(
        &|b| b.crack.closure_pressure = -1.0,
        "crack.closurePressure",
    );
    refused(&|b| b.crack.closure_pressure = 2e9, "crack.closurePressure");
    refused(
        &|b| {
            b.crack.closure_pressure = 1e5;
            b.crack.gap = 1e-9;
        },
        "crack.closurePressure",
    );
    refused(&|b| b.crack.roughness = 1.0, "crack.roughness");
}

/// Goal: Coulomb friction on the faces (`crack.friction`) sticks below and
/// slips above the friction limit of a pressed interface, as a rigid
/// interface with Coulomb friction does, and reports its dissipation.
/// Setup: the column of the closure-pressure test (periodic in x1, crack
/// across the period) without a drive, pressed by p0 = 1 MPa; a
/// Hann-windowed 8-cycle 1 MHz shear wave (u1, travelling down at eq.
/// (6)'s shear speed sqrt(2 C55 / rho)) set as the initial field above the
/// crack; mu p0 against the incident shear stress amplitude T.
/// Reference: a rigid interface with friction transmits the incident shear
/// stress clipped at +-mu p0 (it slips, at the rate 2 (t_i - t_t) / Z,
/// exactly while |t_i| > mu p0), computed from the incident wave on the
/// crack line of the same column without the crack; the dissipation is
/// the integral of mu p0 |slip rate| over the crack width.
/// Tolerance: transmitted f0 within 0.5 dB, 3 f0 within 1 dB where above
/// -40 dB (symmetric clipping: odd harmonics); 2 f0 below -40 dB; sticking
/// (mu p0 > T) dissipates nothing and transmits no harmonics; the
/// dissipated energy within 10 % of the reference. Measured: mu p0 / T =
/// 0.3: f0 / 3f0 -5.29 / -29.09 dB against -5.38 / -28.87, dissipation
/// 1.979e-4 against 1.976e-4 J/m; 0.6: -1.37 / -31.88 against -1.39 /
/// -31.77, 2.953e-5 against 2.951e-5 J/m; 1.2: sticks, no dissipation.
#[test]
fn friction_against_the_stick_slip_limit() {
    let mut s = column();
    s.geometry.height = 70e-3;
    s.drive.width = 0.0;
    s.crack.closure_pressure = 1e6;
    s.crack.friction = 0.5;
    let rho = s.material.density;
    let c = (2.0 * s.material.C55 / rho).sqrt();
    let z = rho * c;
    let f0 = 1e6;
    let (k, cycles, top) = (2.0 * std::f64::consts::PI * f0 / c, 8.0, 61e-3);
    let len = cycles * c / f0;
    // u1 = A w(x3) sin(k (x3 - top)) on [top - len, top]; moving down:
    // v1 = c du1/dx3.
    let field = |x3: f64, amp: f64| -> (f64, f64) {
        let y = (top - x3) / len;
        if !(0.0..=1.0).contains(&y) {
            return (0.0, 0.0);
        }
        let w = 0.5 - 0.5 * (2.0 * std::f64::consts::PI * y).cos();
        let dw = -std::f64::consts::PI / len * (2.0 * std::f64::consts::PI * y).sin();
        let ph = k * (x3 - top);
        (
            amp * w * ph.sin(),
            c * amp * (dw * ph.sin() + w * k * ph.cos()),
        )
    };
    let run = |sc: &Scene, amp: f64| -> (Vec<f64>, Vec<f64>, f64, f64) {
        let mut sim = Simulation::new(sc, 0.0).unwrap();
        let lat = sim.lattice().clone();
        let n = lat.len();
        let (mut u1, mut v1) = (vec![0.0; n], vec![0.0; n]);
        for i in 0..n {
            (u1[i], v1[i]) = field(lat.position(i)[1], amp);
        }
        let zero = vec![0.0; n];
        sim.set_fields(&u1, &zero, &v1, &zero);
        let stop = (top - sc.probe.x3) / c + 1e-6;
        let steps = (stop / sim.dt()).ceil() as usize;
        let (mut a, mut b) = (vec![0.0], vec![0.0]);
        for _ in 0..steps {
            sim.step();
            a.push(sim.outputs().probe[0]);
            b.push(sim.outputs().probe2[0]);
        }
        (a, b, sim.outputs().friction_energy, sim.dt())
    };
    let amp = 1e-9;
    let mut none = s.clone();
    none.crack.enabled = false;
    let (_, inc, _, dt) = run(&none, amp);
    let base = amplitude_at(&inc, dt, f0);
    let t_peak = z * inc
        .windows(2)
        .map(|w| ((w[1] - w[0]) / dt).abs())
        .fold(0.0, f64::max);
    let p0 = s.crack.closure_pressure;
    for ratio in [0.3, 0.6, 1.2] {
        // The amplitude that puts mu p0 at `ratio` T.
        let a = amp * s.crack.friction * p0 / (ratio * t_peak);
        let (got, _, dissipated, _) = run(&s, a);
        let scale = a / amp;
        let limit = s.crack.friction * p0;
        let (mut ut, mut want, mut diss) = (0.0, vec![0.0], 0.0);
        for w in inc.windows(2) {
            let ti = z * scale * (w[1] - w[0]) / dt;
            let tt = ti.clamp(-limit, limit);
            diss += limit * (2.0 * (ti - tt) / z).abs() * dt * s.geometry.width;
            ut += tt / z * dt;
            want.push(ut);
        }
        let got: Vec<f64> = got.iter().map(|x| x / scale).collect();
        let want: Vec<f64> = want.iter().map(|x| x / scale).collect();
        let (lg, lw) = (levels(&got, dt, f0, base), levels(&want, dt, f0, base));
        println!(
            "mu p0 / T = {ratio}: transmitted f0 / 2f0 / 3f0 {:.2} / {:.2} / {:.2} dB, exact {:.2} / {:.2} / {:.2} dB; dissipated {dissipated:.4e} J/m, exact {diss:.4e}",
            lg[0], lg[1], lg[2], lw[0], lw[1], lw[2]
        );
        assert!((lg[0] - lw[0]).abs() < 0.5, "{ratio}: {lg:?} vs {lw:?}");
        assert!(lg[1] < -40.0, "{ratio}: {lg:?}");
        if lw[2] > -40.0 {
            assert!((lg[2] - lw[2]).abs() < 1.0, "{ratio}: {lg:?} vs {lw:?}");
        } else {
            assert!(lg[2] < -40.0, "{ratio}: {lg:?}");
        }
        if diss > 0.0 {
            assert!(
                (dissipated / diss - 1.0).abs() < 0.1,
                "{dissipated} vs {diss}"
            );
        } else {
            assert!(dissipated == 0.0, "{dissipated}");
        }
    }
}

/// Goal: several cracks from the scene file's `cracks` list are cut,
/// paired and in contact each like the first; a bad entry is refused
/// naming the list and the entry.
/// Setup: the paper's scene at l0 = 1 mm; a second 2 mm crack 8 mm to the
/// side of the first, from a TOML scene file; 60 us.
/// Reference: the pair count of the two alone (3 + 3 at 1 mm, counted by
/// building each alone); the faces clap (contact ratio falls below 1 and
/// returns), energy bounded after the burst.
/// Tolerance: pairs exactly the sum; energy after the burst within 1e-3.
#[test]
fn several_cracks_from_a_scene_file() {
    let toml = r#"
        [mesh]
        spacing = 1e-3
        [[cracks]]
        x1 = 0.033
        x3 = 0.0375
        length = 0.002
    "#;
    let s = Scene::from_str(toml, true).unwrap();
    assert_eq!(s.cracks.len(), 1);
    let pairs = |s: &Scene| {
        Simulation::new(s, 0.0)
            .unwrap()
            .faces()
            .unwrap()
            .pairs
            .len()
    };
    let mut first = s.clone();
    first.cracks.clear();
    let mut second = s.clone();
    second.crack = s.cracks[0].clone();
    second.cracks.clear();
    let (a, b, both) = (pairs(&first), pairs(&second), pairs(&s));
    println!("pairs: {a} + {b} = {both}");
    assert_eq!(both, a + b);

    let mut sim = Simulation::new(&s, 0.0).unwrap();
    let quiet = (s.drive.cycles + 1.0) / s.drive.frequency;
    sim.advance_to(quiet, |_| {}).unwrap();
    let e0 = sim.energy().total();
    let (mut lo, mut hi, mut min_contact) = (0.0f64, 0.0f64, 1.0f64);
    for k in 1..=60 {
        sim.advance_to(quiet + k as f64 * 1e-6, |_| {}).unwrap();
        let r = sim.energy().total() / e0 - 1.0;
        (lo, hi) = (lo.min(r), hi.max(r));
        min_contact = min_contact.min(sim.outputs().contact_ratio);
    }
    println!("two cracks: drift [{lo:+.2e}, {hi:+.2e}], min contact ratio {min_contact:.2}");
    assert!(lo > -1e-3 && hi < 1e-3);
    assert!(min_contact < 1.0);

    let mut bad = s.clone();
    bad.cracks[0].length = 1e-4;
    let e = Simulation::new(&bad, 0.0).err().expect("accepted");
    assert!(e.to_string().contains("cracks[0]: crack.length"), "{e}");
    bad.cracks[0].length = f64::NAN;
    let e = Simulation::new(&bad, 0.0).err().expect("accepted");
    assert!(e.to_string().contains("cracks[0].length"), "{e}");
}
