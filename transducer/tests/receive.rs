//! Verification of the receiver (`transducer.mode = 2`): the face bonded to
//! a specimen of characteristic impedance Z_s over the aperture A, the
//! free-surface velocity v_f in, the voltage across the load resistance
//! R_L out (transducer::bvd::Receiver; docs/transducer.md derives the
//! circuit and quotes the figures these tests print:
//! `cargo test --release -p transducer --test receive -- --nocapture
//! --test-threads 1`).

use std::f64::consts::PI;

use model_description::transducer::defaults as d;
use transducer::bvd::{Circuit, Complex, Params, Receiver, State};

/// The receiver of the FMU's defaults (R_L = 1 MOhm, the 19 mm disc's
/// area on the paper's CFRP) with the circuit `p`.
fn receiver(p: Params, rl: f64) -> Receiver {
    Receiver {
        params: p,
        rl,
        za: d::SPECIMEN_IMPEDANCE * d::RECEIVE_WIDTH * d::LOAD_DEPTH,
    }
}

/// The transducer for a coupled (loaded) use, docs/transducer.md "R1 when
/// the load is coupled": N = 6.8 C/m, R1 = 20 Ohm of losses; the disc's
/// load adds 30 Ohm, so the loaded Q is the default's 6.4.
fn loaded_params() -> Params {
    Params {
        r1: 20.0,
        n: 6.8,
        ..Params::default()
    }
}

/// The least-squares fit y ~ a cos(w t) + b sin(w t) + c + e t over the
/// samples: the phasor a - j b of the sinusoid, with an offset and a
/// drift taken out (the slow mode R_L C0 of a high-impedance load leaves
/// a decaying offset from the start; over the window it is a line).
fn phasor(y: &[f64], t: &[f64], w: f64) -> Complex {
    let t0 = t[0];
    let span = t[t.len() - 1] - t0;
    let basis = |tk: f64| [(w * tk).cos(), (w * tk).sin(), 1.0, (tk - t0) / span - 0.5];
    let mut a = [[0.0; 4]; 4];
    let mut b = [0.0; 4];
    for (&yk, &tk) in y.iter().zip(t) {
        let f = basis(tk);
        for i in 0..4 {
            for j in 0..4 {
                a[i][j] += f[i] * f[j];
            }
            b[i] += f[i] * yk;
        }
    }
    // Gaussian elimination with partial pivoting, 4x4.
    for col in 0..4 {
        let piv = (col..4)
            .max_by(|&i, &j| a[i][col].abs().total_cmp(&a[j][col].abs()))
            .unwrap();
        a.swap(col, piv);
        b.swap(col, piv);
        for row in col + 1..4 {
            let f = a[row][col] / a[col][col];
            let pivot_row = a[col];
            for (x, p) in a[row].iter_mut().zip(pivot_row).skip(col) {
                *x -= f * p;
            }
            b[row] -= f * b[col];
        }
    }
    let mut x = [0.0; 4];
    for i in (0..4).rev() {
        let s: f64 = (i + 1..4).map(|k| a[i][k] * x[k]).sum();
        x[i] = (b[i] - s) / a[i][i];
    }
    Complex::new(x[0], -x[1])
}

fn rel_err(a: Complex, b: Complex) -> f64 {
    (a - b).abs() / b.abs()
}

/// Drives the receiver with v_f = A sin(w t) (value and derivative at each
/// step: the first-order hold of the sine, as the FMU interpolates
/// receive.velocity), `per_period` steps per period, `settle` periods and
/// then `measure` more; returns the measured V / v_f.
fn receive_steady_state(
    r: Receiver,
    f: f64,
    per_period: usize,
    settle: usize,
    measure: usize,
) -> Complex {
    let w = 2.0 * PI * f;
    let h = 1.0 / (f * per_period as f64);
    let amp = 0.01;
    let mut c = Circuit::new(r.circuit_params());
    let mut z: State = [0.0; 3];
    let (mut ts, mut v) = (vec![], vec![]);
    for k in 0..(settle + measure) * per_period {
        let t = k as f64 * h;
        let (vf, dvf) = (amp * (w * t).sin(), amp * w * (w * t).cos());
        c.step_loaded(&mut z, 0.0, 0.0, r.load(vf), r.load(dvf), h);
        if k + 1 > settle * per_period {
            let t1 = t + h;
            let o = c.outputs_loaded(&z, 0.0, 0.0, r.load(amp * (w * t1).sin()));
            ts.push(t1);
            v.push(o.terminal_voltage);
        }
    }
    // The input's phasor is amp (sin = -j e^{jwt} / 2 ...): the fit of
    // the input itself, so the ratio is free of the phase convention.
    let vin: Vec<f64> = ts.iter().map(|&t| amp * (w * t).sin()).collect();
    phasor(&v, &ts, w) / phasor(&vin, &ts, w)
}

/// Goal: the simulated receiver is the analytic transfer
/// H(w) = V / v_f = -(Z_s A / N) Z_e / (Z_e + Z_m'), Z_e = R_L || 1/(j w C0),
/// Z_m' = R1 + Z_s A / N^2 + j w L1 + 1/(j w C1).
///
/// Setup: three receivers: the FMU's defaults (R_L = 1 MOhm, N = 1.5 C/m:
/// the radiation resistance Z_s A / N^2 = 619 Ohm against R1 = 50 Ohm,
/// loaded Q = 0.48), the coupled transducer (N = 6.8 C/m, R1 = 20 Ohm, Q =
/// 6.4) across 1 MOhm and across 50 Ohm; v_f = 0.01 sin(w t) m/s at 400
/// steps per period, 100 periods to settle (the motional decay time is at
/// most 2 us; the slow mode R_L C0 = 1.5 ms of the 1 MOhm load is fitted
/// out as an offset and drift), the phasor over the next 20 periods, from
/// 0.3 to 3 MHz (the pitch-catch example's band, f0 to 3 f0). Reference:
/// the analytic H. Tolerance: 3e-4 relative, the transmitter's (the
/// first-order hold of the sine, second order in w h; (w h)^2 = 2.5e-4).
#[test]
fn received_voltage_matches_the_analytic_transfer() {
    let cases = [
        (
            "defaults, R_L = 1 MOhm",
            receiver(Params::default(), d::RECEIVE_RESISTANCE),
        ),
        (
            "N = 6.8, R1 = 20, R_L = 1 MOhm",
            receiver(loaded_params(), 1e6),
        ),
        (
            "N = 6.8, R1 = 20, R_L = 50 Ohm",
            receiver(loaded_params(), 50.0),
        ),
    ];
    let mut worst: f64 = 0.0;
    for (label, r) in cases {
        println!(
            "{label}: Z_s A = {:.1} N s/m, Z_s A / N^2 = {:.2} Ohm, loaded Q = {:.3}",
            r.za,
            r.radiation_resistance(),
            r.circuit_params().quality_factor()
        );
        for f in [0.3e6, 0.8e6, 1.0e6, 1.1547e6, 1.5e6, 2.0e6, 3.0e6] {
            let w = 2.0 * PI * f;
            let hm = receive_steady_state(r, f, 400, 100, 20);
            let ha = r.transfer(w);
            let e = rel_err(hm, ha);
            println!(
                "  f = {:.4} MHz: |V/v_f| = {:.5e} V s/m (analytic {:.5e}), phase {:8.3} deg ({:8.3}), rel. err {e:.2e}",
                f / 1e6,
                hm.abs(),
                ha.abs(),
                hm.arg().to_degrees(),
                ha.arg().to_degrees()
            );
            worst = worst.max(e);
        }
    }
    println!("worst relative error {worst:.2e}");
    assert!(worst < 3e-4, "{worst}");
}

/// Goal: second-order convergence of the received voltage in the
/// communication step (the first-order hold of receive.velocity).
///
/// Setup: the coupled transducer across 50 Ohm at 3 MHz (the highest
/// frequency of the band, where w h is largest) and at f_s, at 50, 100,
/// 200, 400 steps per period. Reference: the analytic H. Tolerance: the
/// observed order within 0.1 of 2.
#[test]
fn received_voltage_converges_at_second_order() {
    let r = receiver(loaded_params(), 50.0);
    for f in [3.0e6, r.params.series_resonance()] {
        let ha = r.transfer(2.0 * PI * f);
        let errs: Vec<f64> = [50, 100, 200, 400]
            .iter()
            .map(|&n| rel_err(receive_steady_state(r, f, n, 100, 20), ha))
            .collect();
        for (e, n) in errs.windows(2).zip([50, 100, 200]) {
            let order = (e[0] / e[1]).log2();
            println!(
                "f = {:.4} MHz, {n} -> {} steps per period: error {:.3e} -> {:.3e}, order {order:.3}",
                f / 1e6,
                2 * n,
                e[0],
                e[1]
            );
            assert!((order - 2.0).abs() < 0.1, "order {order}");
        }
    }
}

/// Goal: the open-circuit limit: as R_L grows the receiver tends to the
/// open-circuit transfer -(Z_s A / N) / (1 + j w C0 Z_m'), and
/// receive.resistance = 1e12 Ohm (its upper bound) is that limit.
///
/// Setup: the coupled transducer, analytic H at R_L = 1e2 .. 1e12 Ohm
/// against the open-circuit formula at 0.5, 1, 2 MHz; the simulation at
/// 1e12 Ohm (400 steps per period) against the open-circuit formula.
/// Reference: the open-circuit formula (a separate expression, not the
/// R_L limit of the code's). Tolerance: the analytic gap falls as 1 /
/// (w C0 R_L) (within a factor 2 of it) and is below 1e-9 at 1e12 Ohm;
/// the simulation within 3e-4 (the discretisation, as above).
#[test]
fn the_open_circuit_limit() {
    let p = loaded_params();
    for f in [0.5e6, 1.0e6, 2.0e6] {
        let w = 2.0 * PI * f;
        let open = receiver(p, 1e12).open_circuit_transfer(w);
        for rl in [1e2, 1e4, 1e6, 1e9, 1e12] {
            let gap = rel_err(receiver(p, rl).transfer(w), open);
            let scale = 1.0 / (w * p.c0 * rl);
            println!(
                "f = {:.1} MHz, R_L = {rl:.0e} Ohm: |H - H_open| / |H_open| = {gap:.3e}, 1 / (w C0 R_L) = {scale:.3e}",
                f / 1e6
            );
            if rl >= 1e4 {
                assert!(gap < 2.0 * scale && gap > 0.2 * scale, "{gap} vs {scale}");
            }
        }
        assert!(rel_err(receiver(p, 1e12).transfer(w), open) < 1e-9);
        let sim = receive_steady_state(receiver(p, 1e12), f, 400, 100, 20);
        let e = rel_err(sim, open);
        println!(
            "f = {:.1} MHz: simulated at R_L = 1e12 Ohm against the open circuit: {e:.2e}",
            f / 1e6
        );
        assert!(e < 3e-4, "{e}");
    }
}

/// The transmitter's steady-state x / V for V = sin(w t) (value and
/// derivative each step), as verification.rs measures it.
fn transmit_steady_state(p: Params, f: f64, per_period: usize) -> Complex {
    let w = 2.0 * PI * f;
    let h = 1.0 / (f * per_period as f64);
    let mut c = Circuit::new(p);
    let mut z: State = [0.0; 3];
    let (mut ts, mut x, mut vin) = (vec![], vec![], vec![]);
    let (settle, measure) = (100, 20);
    for k in 0..(settle + measure) * per_period {
        let t = k as f64 * h;
        c.step(&mut z, (w * t).sin(), w * (w * t).cos(), h);
        if k + 1 > settle * per_period {
            let t1 = t + h;
            let o = c.outputs(&z, (w * t1).sin(), w * (w * t1).cos());
            ts.push(t1);
            x.push(o.x);
            vin.push((w * t1).sin());
        }
    }
    phasor(&x, &ts, w) / phasor(&vin, &ts, w)
}

/// Goal: electromechanical reciprocity of the two-port: the receiver is
/// the transmitter run backwards. With the source resistance of the
/// transmitter equal to the receiver's load (Rs = R_L) and the same
/// specimen load on the face (the transmitter radiating into Z_s A, i.e.
/// R1 + Z_s A / N^2), the received voltage per blocked force is
/// V / F_b = -R_L j w (x / V_s), x / V_s the transmitter's face
/// displacement per source voltage (the minus sign: F_b along face.x
/// drives the motional current out of C0, the source's current into it).
///
/// Setup: the coupled transducer, R_L = Rs = 50 and 1000 Ohm, at 0.8, 1,
/// 1.3 and 2 MHz, both simulated at 400 steps per period (the transmitter
/// through `Circuit::step`, the receiver through the load input with
/// F_b = Z_s A v_f). Reference: the transmitter's simulated transfer.
/// Tolerance: 5e-4 relative (each within 3e-4 of its analytic value; the
/// analytic identity is exact, tested to 1e-12).
#[test]
fn reception_is_transmission_reversed() {
    let mut worst: f64 = 0.0;
    for rl in [50.0, 1000.0] {
        let r = receiver(loaded_params(), rl);
        let tx = r.circuit_params(); // Rs = R_L, R1 + Z_s A / N^2
        for f in [0.8e6, 1.0e6, 1.3e6, 2.0e6] {
            let w = 2.0 * PI * f;
            let jw = Complex::new(0.0, w);
            // Analytic: the transmitter's x / V = Zt / ((Zt + Rs) Zm' j w N).
            let zt = tx.impedance(w);
            let xv = zt
                / (zt + Complex::new(tx.rs, 0.0))
                / (tx.motional_impedance(w) * Complex::new(0.0, w * tx.n));
            let want = Complex::new(-rl, 0.0) * jw * xv;
            let ha = r.transfer(w) / Complex::new(r.za, 0.0);
            assert!(rel_err(ha, want) < 1e-12, "analytic {ha:?} vs {want:?}");
            // Simulated, both directions.
            let vf = receive_steady_state(r, f, 400, 100, 20) / Complex::new(r.za, 0.0);
            let xs = transmit_steady_state(tx, f, 400);
            let e = rel_err(vf, Complex::new(-rl, 0.0) * jw * xs);
            println!(
                "R_L = Rs = {rl} Ohm, f = {:.1} MHz: |V/F_b| = {:.5e} V/N, R_L w |x/V_s| = {:.5e} V/N, rel. diff {e:.2e}",
                f / 1e6,
                vf.abs(),
                rl * w * xs.abs()
            );
            worst = worst.max(e);
        }
    }
    println!("worst relative difference {worst:.2e}");
    assert!(worst < 5e-4, "{worst}");
}
