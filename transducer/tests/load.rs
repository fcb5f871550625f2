//! The mechanical load on the face (`load.force` times `load.depth`, the
//! force F [N] the motional branch feels as the voltage F / N): no load is
//! the unloaded circuit bit for bit, a constant load deflects the face by
//! F / k (k = N^2 / C1), loads linear within a step are integrated exactly,
//! and the energy balance closes.

use std::f64::consts::PI;

use transducer::bvd::{Circuit, Params, State};

/// A piecewise linear signal with breakpoints every `hb` [s], scaled by
/// `a`: value and slope at t.
fn pwl(t: f64, hb: f64, a: f64, seed: f64) -> (f64, f64) {
    let knot = |k: i64| a * ((k as f64) * 1.7 + seed).sin() + 0.3 * a * ((k as f64) * 0.3).cos();
    let k = (t / hb + 1e-9).floor() as i64;
    let (x, y) = (knot(k), knot(k + 1));
    let slope = (y - x) / hb;
    (x + slope * (t - k as f64 * hb), slope)
}

/// Goal: without a load the loaded step and outputs are the unloaded ones,
/// bit for bit (the default load.force = 0 is the FMU of before).
/// Setup: 2000 steps of 10 ns with a piecewise linear voltage, by
/// `Circuit::step` and by `Circuit::step_loaded` with F = 0, for Rs = 50
/// and 0 Ohm.
/// Reference: the unloaded path. Tolerance: identical bits.
#[test]
fn no_load_is_the_unloaded_circuit_bit_for_bit() {
    for rs in [50.0, 0.0] {
        let p = Params {
            rs,
            ..Params::default()
        };
        let (mut a, mut b) = (Circuit::new(p), Circuit::new(p));
        let (mut za, mut zb): (State, State) = ([0.0; 3], [0.0; 3]);
        let h = 1e-8;
        for k in 0..2000 {
            let t = k as f64 * h;
            let (u, du) = pwl(t, 4e-8, 10.0, 0.0);
            a.step(&mut za, u, du, h);
            b.step_loaded(&mut zb, u, du, 0.0, 0.0, h);
            assert_eq!(za.map(f64::to_bits), zb.map(f64::to_bits), "step {k}");
            let (oa, ob) = (a.outputs(&za, u, du), b.outputs_loaded(&zb, u, du, 0.0));
            assert_eq!(oa, ob);
        }
    }
}

/// Goal: the load acts through the force factor with the stated sign.
/// Setup: no voltage (V = 0, Rs = 50 Ohm), a constant load F = 1 N
/// (pushing the face back) from t = 0, 400 us (200 motional decay times
/// 2 L1 / R1 = 2 us) in steps of 50 ns.
/// Reference: the static deflection x = -F C1 / N^2 (the branch's
/// stiffness k = N^2 / C1 = 4.5e9 N/m: x = -2.22e-10 m), face.v and the
/// acceleration 0. Tolerance: 1e-9 relative (the ringing has decayed by
/// exp(-200)).
#[test]
fn a_constant_load_deflects_the_face_by_its_stiffness() {
    let p = Params::default();
    let mut c = Circuit::new(p);
    let mut z: State = [0.0; 3];
    let f = 1.0;
    let h = 5e-8;
    for _ in 0..8000 {
        c.step_loaded(&mut z, 0.0, 0.0, f, 0.0, h);
    }
    let o = c.outputs_loaded(&z, 0.0, 0.0, f);
    let want = -f * p.c1 / (p.n * p.n);
    println!(
        "static load: x = {:.12e} m, F C1 / N^2 = {want:.12e} m",
        o.x
    );
    assert!((o.x / want - 1.0).abs() < 1e-9, "{} vs {want}", o.x);
    assert!(o.v.abs() < 1e-9 * want.abs() * p.omega_s());
    assert!(o.a.abs() < 1e-9 * want.abs() * p.omega_s().powi(2));
}

/// Goal: a load linear within each step is integrated exactly (the step
/// size does not matter), like the voltage.
/// Setup: a piecewise linear voltage (10 V scale) and load (1 N scale),
/// breakpoints every hb, stepped at hb and hb / 8, hb = 40 ns and 5 us,
/// Rs = 50 and 0 Ohm.
/// Reference: the finer step. Tolerance: 1e-11 of the largest state (the
/// voltage alone: 3.2e-14, docs/transducer.md).
#[test]
fn a_piecewise_linear_load_is_exact_for_every_step() {
    for rs in [50.0, 0.0] {
        for hb in [4e-8, 5e-6] {
            let p = Params {
                rs,
                ..Params::default()
            };
            let run = |sub: usize| {
                let h = hb / sub as f64;
                let mut c = Circuit::new(p);
                let mut z: State = [0.0; 3];
                let mut out = vec![];
                for k in 0..40 * sub {
                    let t = k as f64 * h;
                    let (u, du) = pwl(t, hb, 10.0, 0.0);
                    let (f, df) = pwl(t, hb, 1.0, 0.5);
                    c.step_loaded(&mut z, u, du, f, df, h);
                    if (k + 1) % sub == 0 {
                        out.push(z);
                    }
                }
                out
            };
            let (a, b) = (run(1), run(8));
            let scale = b.iter().flatten().fold(0.0f64, |m, x| m.max(x.abs()));
            let worst = a
                .iter()
                .flatten()
                .zip(b.iter().flatten())
                .map(|(x, y)| (x - y).abs())
                .fold(0.0, f64::max)
                / scale;
            println!("piecewise linear load, Rs = {rs}, hb = {hb:e}: {worst:.2e}");
            assert!(worst < 1e-11, "Rs {rs} hb {hb}: {worst:e}");
        }
    }
}

/// A 5-cycle 10 V burst at 1 MHz: value and slope at t.
fn burst(t: f64) -> (f64, f64) {
    let w = 2.0 * PI * 1e6;
    if t < 5e-6 {
        (10.0 * (w * t).sin(), 10.0 * w * (w * t).cos())
    } else {
        (0.0, 0.0)
    }
}

/// The burst through the default circuit with a viscous load F = r v on
/// the face fed back from the outputs at each step's start (value r v,
/// slope r a: an explicit master loop at step h), for `n` steps; returns
/// the face displacements at the step ends and the energies (in, to the
/// load, lost in Rs and R1, stored at the end) [J].
fn viscous_load(r: f64, h: f64, n: usize) -> (Vec<f64>, [f64; 4]) {
    let p = Params::default();
    let mut c = Circuit::new(p);
    let mut z: State = [0.0; 3];
    let powers = |c: &Circuit, z: &State, u: f64, du: f64, f: f64| {
        let o = c.outputs_loaded(z, u, du, f);
        let power = [
            u * o.source_current,
            f * o.v,
            p.rs * o.source_current.powi(2) + p.r1 * o.motional_current.powi(2),
        ];
        (o, power)
    };
    let (mut e, mut x) = ([0.0; 4], vec![]);
    let (mut f, mut df) = (0.0, 0.0);
    let (u0, du0) = burst(0.0);
    let mut before = powers(&c, &z, u0, du0, 0.0).1;
    for k in 0..n {
        let t = k as f64 * h;
        let (u, du) = burst(t);
        c.step_loaded(&mut z, u, du, f, df, h);
        // The load at the step's end as the step saw it (the line's end),
        // then the next step's from the new outputs.
        let (u1, du1) = burst(t + h);
        let (_, after) = powers(&c, &z, u1, du1, f + df * h);
        for (e, (a, b)) in e.iter_mut().zip(before.iter().zip(&after)) {
            *e += 0.5 * (a + b) * h;
        }
        let o = c.outputs_loaded(&z, u1, du1, f + df * h);
        (f, df) = (r * o.v, r * o.a);
        before = powers(&c, &z, u1, du1, f).1;
        x.push(o.x);
    }
    let q1 = p.c1 * z[0];
    let o = c.outputs_loaded(&z, 0.0, 0.0, f);
    e[3] = 0.5 * p.c0 * o.terminal_voltage.powi(2)
        + 0.5 * p.l1 * o.motional_current.powi(2)
        + 0.5 * q1 * q1 / p.c1;
    (x, e)
}

/// Goal: a viscous load r on the face is the motional resistance r / N^2
/// added to R1 (the sign and the force factor of the load), and the
/// energy balance of the loaded transducer closes: electrical energy in =
/// energy delivered to the load + losses in Rs and R1 + the energy stored
/// in C0, L1 and C1.
/// Setup: the 5-cycle 10 V burst, 20 us, the load F = r v with r = 112.5 N
/// s/m (r / N^2 = 50 Ohm, doubling R1) fed back from the outputs at each
/// step's start (an explicit master loop) at steps of 4, 2 and 1 ns; the
/// powers u i_s, F v, Rs i_s^2 + R1 i_m^2 by the trapezoidal rule.
/// Reference: the unloaded circuit with R1 + r / N^2 = 100 Ohm (exact), its
/// face displacement; the balance.
/// Tolerance: the displacement within 1e-5 of its peak at 1 ns (measured
/// 3.7e-5, 9.2e-6, 2.3e-6 at 4, 2, 1 ns), converging at order 2 +- 0.1
/// (1.998: the feedback's first-order hold); the balance within 5e-4 of the
/// energy in (2.05e-4, 5.1e-5, 1.27e-5: the trapezoidal rule's second
/// order). The load takes 24 % of the energy in.
#[test]
fn a_viscous_load_is_motional_resistance_and_the_energy_balance_closes() {
    let p = Params::default();
    let r = 50.0 * p.n * p.n;
    let reference = |h: f64, n: usize| {
        let mut c = Circuit::new(Params {
            r1: p.r1 + r / (p.n * p.n),
            ..p
        });
        let mut z: State = [0.0; 3];
        (0..n)
            .map(|k| {
                let (u, du) = burst(k as f64 * h);
                c.step(&mut z, u, du, h);
                c.outputs(&z, 0.0, 0.0).x
            })
            .collect::<Vec<_>>()
    };
    let mut errors = vec![];
    for h in [4e-9f64, 2e-9, 1e-9] {
        let n = (20e-6 / h).round() as usize;
        let (x, e) = viscous_load(r, h, n);
        let want = reference(h, n);
        let peak = want.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let err = x
            .iter()
            .zip(&want)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max)
            / peak;
        let miss = (e[0] - e[1] - e[2] - e[3]).abs() / e[0];
        println!(
            "viscous load, h = {h:e}: face x within {err:.3e} of the peak ({peak:.4e} m) of R1 + \
             r/N^2; energy in {:.6e} J, to the load {:.6e} J, losses {:.6e} J, stored {:.3e} J, \
             balance miss {miss:.2e}",
            e[0], e[1], e[2], e[3]
        );
        assert!(e[1] > 0.2 * e[0], "the load takes a share: {e:?}");
        assert!(miss < 5e-4, "h {h:e}: {miss:e}");
        errors.push(err);
    }
    let order = (errors[1] / errors[2]).log2();
    println!("viscous load: order {order:.3}");
    assert!(errors[2] < 1e-5, "{errors:?}");
    assert!((order - 2.0).abs() < 0.1, "{errors:?}");
}
