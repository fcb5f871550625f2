//! Verification of the BVD circuit and its discretisation against the
//! circuit's analytic formulas (docs/transducer.md quotes the figures these
//! tests print; `cargo test --release -p transducer --test verification --
//! --nocapture` prints them).

use std::f64::consts::PI;

use transducer::bvd::{Circuit, Complex, Params, State};

/// The phasor of `y` at `w`: (2/n) sum y_k exp(-j w t_k), over samples that
/// cover whole periods (exact for a sinusoid of frequency w).
fn phasor(y: &[f64], t: &[f64], w: f64) -> Complex {
    let n = y.len() as f64;
    let (mut re, mut im) = (0.0, 0.0);
    for (&yk, &tk) in y.iter().zip(t) {
        re += yk * (w * tk).cos();
        im -= yk * (w * tk).sin();
    }
    Complex::new(2.0 * re / n, 2.0 * im / n)
}

/// Drives `p` with V = sin(w t) (value and derivative at each step, so the
/// input is the first-order-hold of the sine), `per_period` steps per
/// period, for `settle` periods and then `measure` more; returns the
/// terminal impedance v_t / i and the face-displacement transfer x / V
/// measured over the last periods.
fn steady_state(
    p: Params,
    f: f64,
    per_period: usize,
    settle: usize,
    measure: usize,
) -> (Complex, Complex) {
    let w = 2.0 * PI * f;
    let h = 1.0 / (f * per_period as f64);
    let mut c = Circuit::new(p);
    let mut z: State = [0.0; 3];
    let (mut ts, mut vt, mut cur, mut x, mut vin) = (vec![], vec![], vec![], vec![], vec![]);
    let total = (settle + measure) * per_period;
    for k in 0..total {
        let t = k as f64 * h;
        c.step(&mut z, (w * t).sin(), w * (w * t).cos(), h);
        let t1 = (k + 1) as f64 * h;
        if k + 1 > settle * per_period {
            let o = c.outputs(&z, (w * t1).sin(), w * (w * t1).cos());
            ts.push(t1);
            vt.push(o.terminal_voltage);
            cur.push(o.source_current);
            x.push(o.x);
            vin.push((w * t1).sin());
        }
    }
    let vt_p = phasor(&vt, &ts, w);
    let i_p = phasor(&cur, &ts, w);
    let x_p = phasor(&x, &ts, w);
    let v_p = phasor(&vin, &ts, w);
    (vt_p / i_p, x_p / v_p)
}

fn rel_err(a: Complex, b: Complex) -> f64 {
    (a - b).abs() / b.abs()
}

/// Goal: the simulated terminal impedance is the analytic
/// Z(w) = 1/(j w C0) || (R1 + j w L1 + 1/(j w C1)).
///
/// Setup: the default circuit (Rs = 50 Ohm), V = sin(w t) at 400 steps per
/// period, 100 periods to settle (the motional decay time 2 L1/R1 = 2 us is
/// below 3 periods at the lowest frequency, so the transient is below
/// 1e-12), phasors over the next 20 periods, from 0.5 to 2 MHz through f_s
/// and f_p. Reference: the analytic Z and the analytic transfer x/V =
/// Z/(Z + Rs) / (Zm j w N). Tolerance: 3e-4 relative. The only error is the
/// first-order hold of the sine, second order in w h (next test); measured
/// at most 0.8 (w h)^2 over the sweep, (w h)^2 = 2.5e-4 here.
#[test]
fn impedance_matches_the_analytic_bvd_impedance() {
    let p = Params::default();
    let fs = p.series_resonance();
    let fp = p.parallel_resonance();
    let mut worst: f64 = 0.0;
    for f in [0.5e6, 0.8e6, 0.95e6, fs, 1.05e6, 1.1e6, fp, 1.3e6, 2.0e6] {
        let w = 2.0 * PI * f;
        let (z, tx) = steady_state(p, f, 400, 100, 20);
        let za = p.impedance(w);
        let zm = p.motional_impedance(w);
        let txa = za / (za + Complex::new(p.rs, 0.0)) / (zm * Complex::new(0.0, w * p.n));
        let (ez, ex) = (rel_err(z, za), rel_err(tx, txa));
        println!(
            "f = {:.6} MHz: |Z| = {:8.3} Ohm (analytic {:8.3}), phase {:7.2} deg ({:7.2}), rel. err {ez:.2e}; |x/V| = {:.4e} m/V, rel. err {ex:.2e}",
            f / 1e6,
            z.abs(),
            za.abs(),
            z.arg().to_degrees(),
            za.arg().to_degrees(),
            tx.abs()
        );
        worst = worst.max(ez).max(ex);
    }
    println!("worst relative error {worst:.2e}");
    assert!(worst < 3e-4, "{worst}");
}

/// Goal: second-order convergence of the sinusoidal response in the step
/// size (the first-order hold of a smooth input), the order the coupling
/// with MpsCrack relies on.
///
/// Setup: the impedance at f_p (the largest error of the sweep) at 50,
/// 100, 200, 400 steps per period. Reference: the analytic Z. Tolerance:
/// the observed order within 0.1 of 2.
#[test]
fn sinusoidal_response_converges_at_second_order() {
    let p = Params::default();
    let f = p.parallel_resonance();
    let za = p.impedance(2.0 * PI * f);
    let errs: Vec<f64> = [50, 100, 200, 400]
        .iter()
        .map(|&n| rel_err(steady_state(p, f, n, 100, 20).0, za))
        .collect();
    for (w, n) in errs.windows(2).zip([50, 100, 200]) {
        let order = (w[0] / w[1]).log2();
        println!(
            "{n} -> {} steps per period: error {:.3e} -> {:.3e}, order {order:.3}",
            2 * n,
            w[0],
            w[1]
        );
        assert!((order - 2.0).abs() < 0.1, "order {order}");
    }
}

/// Fits y_{k+1} = c1 y_k + c2 y_{k-1} by least squares (Prony): for the
/// samples of a damped sinusoid A r^k cos(theta k + phi), c1 = 2 r cos
/// theta and c2 = -r^2. Returns the undamped angular frequency
/// sqrt(theta^2 + sigma^2)/h and the decay rate sigma = -ln(r)/h.
fn prony(y: &[f64], h: f64) -> (f64, f64) {
    let (mut a11, mut a12, mut a22, mut b1, mut b2) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for k in 1..y.len() - 1 {
        let (p, q, r) = (y[k], y[k - 1], y[k + 1]);
        a11 += p * p;
        a12 += p * q;
        a22 += q * q;
        b1 += p * r;
        b2 += q * r;
    }
    let det = a11 * a22 - a12 * a12;
    let c1 = (b1 * a22 - b2 * a12) / det;
    let c2 = (a11 * b2 - a12 * b1) / det;
    let r = (-c2).sqrt();
    let theta = (c1 / (2.0 * r)).acos();
    let sigma = -r.ln() / h;
    (((theta / h).powi(2) + sigma * sigma).sqrt(), sigma)
}

/// Rings the circuit from the state `z0` with the source at 0 V; returns
/// the motional current's Prony fit.
fn ring(p: Params, z0: State, h: f64, steps: usize) -> (f64, f64) {
    let mut c = Circuit::new(p);
    let mut z = z0;
    let mut y = Vec::with_capacity(steps);
    for _ in 0..steps {
        c.step(&mut z, 0.0, 0.0, h);
        y.push(c.outputs(&z, 0.0, 0.0).motional_current);
    }
    prony(&y, h)
}

/// Goal: the series and parallel resonance frequencies and the damping of
/// the simulated circuit are the analytic ones.
///
/// Setup: free ringing of the default circuit, sampled every 37 ns over
/// 6 us. Short-circuited terminals (Rs = 0, V = 0), released with C1
/// charged: the motional branch alone rings at w_s = 1/sqrt(L1 C1).
/// Open terminals (Rs = 1e12 Ohm), released with C0 charged: L1 rings with
/// C1 and C0 in series, at w_p = w_s sqrt(1 + C1/C0). Both decay at
/// R1 / (2 L1). Reference: those formulas. Tolerance: 1e-9 relative (the
/// discretisation is exact for these inputs; the open terminals leak
/// through 1e12 Ohm, a shift of about 1e-10).
#[test]
fn free_ringing_gives_series_and_parallel_resonance() {
    let p = Params {
        rs: 0.0,
        ..Params::default()
    };
    let (w, sigma) = ring(p, [1.0, 0.0, 0.0], 37e-9, 160);
    let (ws, alpha) = (p.omega_s(), p.r1 / (2.0 * p.l1));
    println!(
        "short circuit: f = {:.9e} Hz (f_s = {:.9e}), decay {sigma:.9e} 1/s (R1/2L1 = {alpha:.9e})",
        w / (2.0 * PI),
        p.series_resonance()
    );
    assert!((w / ws - 1.0).abs() < 1e-9, "{w} vs {ws}");
    assert!((sigma / alpha - 1.0).abs() < 1e-9, "{sigma} vs {alpha}");

    let p = Params {
        rs: 1e12,
        ..Params::default()
    };
    let (w, sigma) = ring(p, [0.0, 0.0, 1.0], 37e-9, 160);
    let wp = 2.0 * PI * p.parallel_resonance();
    println!(
        "open circuit: f = {:.9e} Hz (f_p = {:.9e}), decay {sigma:.9e} 1/s",
        w / (2.0 * PI),
        p.parallel_resonance()
    );
    assert!((w / wp - 1.0).abs() < 1e-9, "{w} vs {wp}");
    assert!((sigma / alpha - 1.0).abs() < 1e-9, "{sigma} vs {alpha}");
}

/// A piecewise linear input with breakpoints every `hb` seconds: value and
/// slope at t.
fn pwl(t: f64, hb: f64) -> (f64, f64) {
    let knot = |k: i64| 10.0 * ((k as f64) * 1.7).sin() + 3.0 * ((k as f64) * 0.3).cos();
    let k = (t / hb + 1e-9).floor() as i64;
    let (a, b) = (knot(k), knot(k + 1));
    let slope = (b - a) / hb;
    (a + slope * (t - k as f64 * hb), slope)
}

fn run_pwl(p: Params, hb: f64, sub: usize, breaks: usize) -> Vec<State> {
    let h = hb / sub as f64;
    let mut c = Circuit::new(p);
    let mut z = [0.0; 3];
    let mut out = vec![];
    for k in 0..breaks * sub {
        let t = k as f64 * h;
        let (u, du) = pwl(t, hb);
        c.step(&mut z, u, du, h);
        if (k + 1) % sub == 0 {
            out.push(z);
        }
    }
    out
}

/// Goal: for inputs that are linear within each step the result does not
/// depend on the step size (the discretisation is exact), also for steps
/// far beyond the resonance period and for a stiff source.
///
/// Setup: a piecewise linear voltage with breakpoints every hb, stepped at
/// hb and at hb/8, for hb = 40 ns and hb = 5 us (five periods), with
/// Rs = 50, 1e-3 and 0 Ohm. Reference: the run with the finer step.
/// Tolerance: 1e-11 of the largest state (round-off of the products of
/// transition matrices).
#[test]
fn piecewise_linear_inputs_are_integrated_exactly_for_any_step() {
    for rs in [50.0, 1e-3, 0.0] {
        let p = Params {
            rs,
            ..Params::default()
        };
        for hb in [40e-9, 5e-6] {
            let coarse = run_pwl(p, hb, 1, 200);
            let fine = run_pwl(p, hb, 8, 200);
            let scale = fine
                .iter()
                .flat_map(|z| z.iter())
                .fold(0.0_f64, |m, x| m.max(x.abs()));
            let diff = coarse
                .iter()
                .zip(&fine)
                .flat_map(|(a, b)| a.iter().zip(b).map(|(x, y)| (x - y).abs()))
                .fold(0.0_f64, f64::max);
            println!(
                "Rs = {rs:e} Ohm, hb = {hb:e} s: max |coarse - fine| / max |z| = {:.2e}",
                diff / scale
            );
            assert!(scale > 0.1, "the input moves the circuit");
            assert!(diff <= 1e-11 * scale, "Rs {rs}, hb {hb}: {diff} vs {scale}");
        }
    }
}

/// Goal: the defaults are a plausible 1 MHz contact transducer: f_s =
/// 1 MHz, Q between 2 and 20, and 10 V at 1 MHz through the 50 Ohm source
/// move the face by about 10 nm in the steady state.
///
/// Reference: the analytic transfer function (checked against the
/// simulation above). Tolerance: the stated ranges.
#[test]
fn defaults_give_about_10_nm_for_10_v_at_1_mhz() {
    let p = Params::default();
    assert!((p.series_resonance() / 1e6 - 1.0).abs() < 1e-5);
    let q = p.quality_factor();
    assert!((2.0..20.0).contains(&q), "{q}");
    let (_, tx) = steady_state(p, 1e6, 100, 60, 10);
    let x = 10.0 * tx.abs();
    println!(
        "10 V at 1 MHz: face amplitude {x:.4e} m; f_s = {:.6e} Hz, f_p = {:.6e} Hz, Q = {q:.4}",
        p.series_resonance(),
        p.parallel_resonance()
    );
    assert!((5e-9..20e-9).contains(&x), "{x}");
}
