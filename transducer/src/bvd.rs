//! The Butterworth-Van Dyke (BVD) circuit of a piezoelectric transmitter
//! and its exact discretisation; pure safe Rust, no FMI.
//!
//! A voltage source V(t) with internal resistance Rs drives the terminals;
//! across them the static capacitance C0 in parallel with the motional
//! branch R1-L1-C1. With q1 the charge on C1, i_m the motional current and
//! v_t the terminal voltage:
//!
//! ```text
//! dq1/dt     = i_m
//! L1 di_m/dt = v_t - R1 i_m - q1 / C1
//! C0 dv_t/dt = (V - v_t) / Rs - i_m          (Rs > 0)
//! v_t        = V                             (Rs = 0)
//! ```
//!
//! The mechanical side: i_m = N v, N the force factor [C/m]; the face
//! velocity is v = i_m / N and the displacement x = q1 / N. A load force
//! F [N] on the face, positive when it pushes the face back (against x,
//! out of the specimen), enters the motional branch as the voltage F / N:
//!
//! ```text
//! L1 di_m/dt = v_t - R1 i_m - q1 / C1 - F / N
//! ```
//!
//! (the mechanical equation m dv/dt = N v_t - r v - k x - F with m = N^2 L1,
//! r = N^2 R1, k = N^2 / C1), and F v is the power the face delivers to
//! the load.
//!
//! # Scaling and discretisation
//!
//! In units of the series resonance, tau = w_s t with w_s = 1/sqrt(L1 C1),
//! and with the states expressed as voltages, z = (q1/C1, i_m/(w_s C1),
//! v_t), the system is
//!
//! ```text
//! z0' = z1
//! z1' = -z0 - z1/Q + z2                   (Rs = 0: + V instead of z2)
//! z2' = -r z1 - g z2 + g V                r = C1/C0, g = 1/(w_s Rs C0)
//! ```
//!
//! with Q = sqrt(L1/C1)/R1: every coefficient is of order one for the
//! usual circuits (g is large only for a stiff source). A communication
//! step with the input V(t) = u + u' (t - t_c) (first-order hold) is the
//! exact solution of the augmented linear system (z, V, dV/dtau)' =
//! M (z, V, dV/dtau), M 5x5, whose matrix exponential exp(M w_s h) is
//! computed by scaling and squaring of its Taylor series. The result is
//! exact (to round-off) for inputs that are linear within each step, so it
//! does not depend on the step size for them, and it is stable for every
//! step size.

use std::f64::consts::PI;

/// The circuit's parameters (SI units).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Params {
    /// Source resistance Rs [Ohm]; 0 = ideal voltage source.
    pub rs: f64,
    /// Static capacitance C0 [F].
    pub c0: f64,
    /// Motional resistance R1 [Ohm].
    pub r1: f64,
    /// Motional inductance L1 [H].
    pub l1: f64,
    /// Motional capacitance C1 [F].
    pub c1: f64,
    /// Force factor N [C/m]: i_m = N v.
    pub n: f64,
}

impl Default for Params {
    fn default() -> Self {
        use model_description::transducer::defaults as d;
        Params {
            rs: d::SOURCE_RESISTANCE,
            c0: d::C0,
            r1: d::R1,
            l1: d::L1,
            c1: d::C1,
            n: d::FORCE_FACTOR,
        }
    }
}

/// A complex number, for the impedance.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Complex {
    pub re: f64,
    pub im: f64,
}

impl Complex {
    pub const fn new(re: f64, im: f64) -> Self {
        Complex { re, im }
    }
    pub fn abs(self) -> f64 {
        self.re.hypot(self.im)
    }
    pub fn arg(self) -> f64 {
        self.im.atan2(self.re)
    }
    pub fn inv(self) -> Complex {
        Complex::new(1.0, 0.0) / self
    }
}

impl std::ops::Add for Complex {
    type Output = Complex;
    fn add(self, o: Complex) -> Complex {
        Complex::new(self.re + o.re, self.im + o.im)
    }
}

impl std::ops::Sub for Complex {
    type Output = Complex;
    fn sub(self, o: Complex) -> Complex {
        Complex::new(self.re - o.re, self.im - o.im)
    }
}

impl std::ops::Mul for Complex {
    type Output = Complex;
    fn mul(self, o: Complex) -> Complex {
        Complex::new(
            self.re * o.re - self.im * o.im,
            self.re * o.im + self.im * o.re,
        )
    }
}

impl std::ops::Div for Complex {
    type Output = Complex;
    fn div(self, o: Complex) -> Complex {
        let d = o.re * o.re + o.im * o.im;
        Complex::new(
            (self.re * o.re + self.im * o.im) / d,
            (self.im * o.re - self.re * o.im) / d,
        )
    }
}

impl Params {
    /// Series (motional) angular resonance w_s = 1/sqrt(L1 C1) [rad/s].
    pub fn omega_s(&self) -> f64 {
        1.0 / (self.l1 * self.c1).sqrt()
    }
    /// Series resonance f_s = 1/(2 pi sqrt(L1 C1)) [Hz].
    pub fn series_resonance(&self) -> f64 {
        self.omega_s() / (2.0 * PI)
    }
    /// Parallel resonance f_p = f_s sqrt(1 + C1/C0) [Hz]: the resonance of
    /// L1 with C1 and C0 in series (open terminals).
    pub fn parallel_resonance(&self) -> f64 {
        self.series_resonance() * (1.0 + self.c1 / self.c0).sqrt()
    }
    /// Quality factor of the motional branch, Q = sqrt(L1/C1)/R1 [1].
    pub fn quality_factor(&self) -> f64 {
        (self.l1 / self.c1).sqrt() / self.r1
    }
    /// The impedance of the motional branch, R1 + j w L1 + 1/(j w C1) [Ohm].
    pub fn motional_impedance(&self, w: f64) -> Complex {
        Complex::new(self.r1, w * self.l1 - 1.0 / (w * self.c1))
    }
    /// The terminal impedance Z(w) = 1/(j w C0) || (R1 + j w L1 + 1/(j w C1))
    /// [Ohm] (without the source resistance).
    pub fn impedance(&self, w: f64) -> Complex {
        let y0 = Complex::new(0.0, w * self.c0);
        (y0 + self.motional_impedance(w).inv()).inv()
    }
}

/// The receiver: the transducer's face bonded to a specimen of
/// characteristic impedance Z_s [kg/(m^2 s)] over the aperture A [m^2],
/// the terminals across the load resistance R_L [Ohm].
///
/// A plane wave arriving at the aperture, whose free-surface velocity
/// (the velocity the surface would have without the transducer) is v_f,
/// acts on a face moving with v as the force F = Z_s A (v - v_f) (positive
/// pushing the face back, as the load of [`Circuit::step_loaded`]): the
/// blocked force Z_s A v_f (the face held, v = 0) behind the source
/// impedance Z_s A (the specimen's radiation resistance; v = v_f leaves
/// the surface free, F = 0). In the circuit the force source is the
/// voltage Z_s A v_f / N in the motional branch and the radiation
/// resistance Z_s A / N^2 is in series with R1; the terminals see C0 in
/// parallel with R_L. That is the transmitter's circuit with Rs = R_L,
/// R1 + Z_s A / N^2 for R1 and the load -Z_s A v_f: [`Receiver::circuit`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Receiver {
    /// The transducer's circuit (its `rs` is not used: R_L takes its
    /// place).
    pub params: Params,
    /// Load resistance R_L [Ohm] across the terminals.
    pub rl: f64,
    /// Z_s A [N s/m]: the specimen's characteristic impedance times the
    /// aperture.
    pub za: f64,
}

impl Receiver {
    /// The specimen's radiation resistance in the motional branch,
    /// Z_s A / N^2 [Ohm].
    pub fn radiation_resistance(&self) -> f64 {
        self.za / (self.params.n * self.params.n)
    }
    /// The circuit the receiver steps: Rs = R_L, R1 + Z_s A / N^2.
    pub fn circuit_params(&self) -> Params {
        Params {
            rs: self.rl,
            r1: self.params.r1 + self.radiation_resistance(),
            ..self.params
        }
    }
    /// The load force [N] on the face for the free-surface velocity `vf`
    /// [m/s] (the part of F = Z_s A (v - v_f) not in the circuit's R1).
    pub fn load(&self, vf: f64) -> f64 {
        -self.za * vf
    }
    /// The analytic transfer H(w) = V / v_f [V s/m] from the free-surface
    /// velocity to the terminal voltage in the steady state:
    /// H = -(Z_s A / N) Z_e / (Z_e + Z_m'), Z_e = R_L || 1/(j w C0), Z_m' =
    /// R1 + Z_s A / N^2 + j w L1 + 1/(j w C1). (The sign: v_f along face.x
    /// drives the motional current i_m = N v out of C0.)
    pub fn transfer(&self, w: f64) -> Complex {
        let p = self.circuit_params();
        let ye = Complex::new(1.0 / self.rl, w * p.c0);
        let ze = ye.inv();
        let zm = p.motional_impedance(w);
        Complex::new(-self.za / p.n, 0.0) * ze / (ze + zm)
    }
    /// The open-circuit limit of [`Receiver::transfer`] (R_L -> infinity):
    /// -(Z_s A / N) / (1 + j w C0 Z_m').
    pub fn open_circuit_transfer(&self, w: f64) -> Complex {
        let p = self.circuit_params();
        let zm = p.motional_impedance(w);
        Complex::new(-self.za / p.n, 0.0)
            / (Complex::new(1.0, 0.0) + Complex::new(0.0, w * p.c0) * zm)
    }
}

/// The state: (q1/C1, i_m/(w_s C1), v_t), all in volts.
pub type State = [f64; 3];

/// The size of the augmented system: three states, the input, its slope.
const K: usize = 5;
type Mat = [[f64; K]; K];

fn mat_mul(a: &Mat, b: &Mat) -> Mat {
    let mut c = [[0.0; K]; K];
    for i in 0..K {
        for k in 0..K {
            let aik = a[i][k];
            if aik == 0.0 {
                continue;
            }
            for j in 0..K {
                c[i][j] += aik * b[k][j];
            }
        }
    }
    c
}

fn norm_inf(a: &Mat) -> f64 {
    a.iter()
        .map(|r| r.iter().map(|x| x.abs()).sum::<f64>())
        .fold(0.0, f64::max)
}

/// exp(a) by scaling and squaring: a / 2^s of norm at most 1/2, its Taylor
/// series to round-off (at most 30 terms; the remainder after n terms is
/// below 0.5^(n+1)/(n+1)!), squared s times.
pub fn expm(a: &Mat) -> Mat {
    let norm = norm_inf(a);
    let s = if norm > 0.5 {
        (norm / 0.5).log2().ceil() as i32
    } else {
        0
    };
    let scale = 0.5_f64.powi(s);
    let mut x = *a;
    for row in x.iter_mut() {
        for v in row.iter_mut() {
            *v *= scale;
        }
    }
    let mut e = [[0.0; K]; K];
    let mut term = [[0.0; K]; K];
    for i in 0..K {
        e[i][i] = 1.0;
        term[i][i] = 1.0;
    }
    for n in 1..=30 {
        term = mat_mul(&term, &x);
        let f = 1.0 / n as f64;
        for row in term.iter_mut() {
            for v in row.iter_mut() {
                *v *= f;
            }
        }
        for i in 0..K {
            for j in 0..K {
                e[i][j] += term[i][j];
            }
        }
        if norm_inf(&term) <= f64::EPSILON * 1e-3 * norm_inf(&e) {
            break;
        }
    }
    for _ in 0..s {
        e = mat_mul(&e, &e);
    }
    e
}

/// The circuit ready to step: its generator matrix in units of 1/w_s and
/// the transition matrix of the last step size; the same for the load
/// force as the input (its response added to the voltage's: the system is
/// linear).
#[derive(Debug, Clone)]
pub struct Circuit {
    pub params: Params,
    omega_s: f64,
    m: Mat,
    cache: Option<(f64, Mat)>,
    m_load: Mat,
    cache_load: Option<(f64, Mat)>,
}

/// What the outputs are at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Outputs {
    /// Face displacement x = q1/N [m].
    pub x: f64,
    /// Face velocity v = i_m/N [m/s].
    pub v: f64,
    /// Face acceleration dv/dt [m/s^2].
    pub a: f64,
    /// Terminal voltage v_t [V].
    pub terminal_voltage: f64,
    /// Motional current i_m [A].
    pub motional_current: f64,
    /// Source current [A].
    pub source_current: f64,
}

impl Circuit {
    /// The circuit of `params`; they must be positive and finite (Rs may be
    /// 0), which the FMU checks against the variables' ranges first.
    pub fn new(params: Params) -> Circuit {
        let q = params.quality_factor();
        let mut m = [[0.0; K]; K];
        m[0][1] = 1.0;
        m[1][0] = -1.0;
        m[1][1] = -1.0 / q;
        if params.rs > 0.0 {
            let g = 1.0 / (params.omega_s() * params.rs * params.c0);
            m[1][2] = 1.0;
            m[2][1] = -params.c1 / params.c0;
            m[2][2] = -g;
            m[2][3] = g;
        } else {
            m[1][3] = 1.0;
        }
        m[3][4] = 1.0;
        // The load: the same circuit with the input phi = F / N [V] in the
        // motional branch (z1' = ... - phi) and none from the source.
        let mut m_load = m;
        for row in m_load.iter_mut() {
            row[3] = 0.0;
        }
        m_load[2][3] = 0.0;
        m_load[1][3] = -1.0;
        Circuit {
            params,
            omega_s: params.omega_s(),
            m,
            cache: None,
            m_load,
            cache_load: None,
        }
    }

    /// The transition matrix exp(M w_s h) (cached for the last `h`).
    fn transition(&mut self, h: f64) -> Mat {
        let (m, omega_s) = (self.m, self.omega_s);
        Self::cached(&mut self.cache, &m, omega_s, h)
    }

    /// exp(m w_s h), cached in `cache` for the last `h`.
    fn cached(cache: &mut Option<(f64, Mat)>, m: &Mat, omega_s: f64, h: f64) -> Mat {
        if let Some((hc, e)) = *cache {
            if hc == h {
                return e;
            }
        }
        let ht = omega_s * h;
        let mut a = *m;
        for row in a.iter_mut() {
            for v in row.iter_mut() {
                *v *= ht;
            }
        }
        let e = expm(&a);
        *cache = Some((h, e));
        e
    }

    /// [`Circuit::step`] with the load force F = f + df (t - t_c) [N, N/s]
    /// on the face as well; exact for inputs linear in the step. Without a
    /// load (f = df = 0) it is [`Circuit::step`], bit for bit.
    pub fn step_loaded(&mut self, z: &mut State, u: f64, du: f64, f: f64, df: f64, h: f64) {
        self.step(z, u, du, h);
        if f == 0.0 && df == 0.0 {
            return;
        }
        let (m, omega_s) = (self.m_load, self.omega_s);
        let e = Self::cached(&mut self.cache_load, &m, omega_s, h);
        // The forced response from rest (the state's own evolution is in
        // the step above).
        let n = self.params.n;
        let aug = [0.0, 0.0, 0.0, f / n, df / (n * omega_s)];
        // (With Rs = 0 the terminal voltage is the source's: its row of
        // the load's system is zero.)
        for (i, x) in z.iter_mut().enumerate() {
            *x += (0..K).map(|j| e[i][j] * aug[j]).sum::<f64>();
        }
    }

    /// [`Circuit::outputs`] with the load force `f` [N] on the face (its
    /// acceleration feels it).
    pub fn outputs_loaded(&self, z: &State, u: f64, du: f64, f: f64) -> Outputs {
        let mut o = self.outputs(z, u, du);
        if f != 0.0 {
            let p = &self.params;
            o.a -= f / (p.n * p.l1) / p.n;
        }
        o
    }

    /// Advances `z` over a step of `h` [s] with the input V = u + du (t -
    /// t_c) [V, V/s]; exact for that input.
    pub fn step(&mut self, z: &mut State, u: f64, du: f64, h: f64) {
        let e = self.transition(h);
        let aug = [z[0], z[1], z[2], u, du / self.omega_s];
        let mut next = [0.0; 3];
        for (i, n) in next.iter_mut().enumerate() {
            *n = (0..K).map(|j| e[i][j] * aug[j]).sum();
        }
        if self.params.rs == 0.0 {
            next[2] = u + du * h;
        }
        *z = next;
    }

    /// The outputs for the state `z` and the input value `u` with slope
    /// `du` at the same instant.
    pub fn outputs(&self, z: &State, u: f64, du: f64) -> Outputs {
        let p = &self.params;
        let q1 = p.c1 * z[0];
        let im = self.omega_s * p.c1 * z[1];
        let vt = if p.rs > 0.0 { z[2] } else { u };
        let dim = (vt - p.r1 * im - q1 / p.c1) / p.l1;
        let source_current = if p.rs > 0.0 {
            (u - vt) / p.rs
        } else {
            p.c0 * du + im
        };
        Outputs {
            x: q1 / p.n,
            v: im / p.n,
            a: dim / p.n,
            terminal_voltage: vt,
            motional_current: im,
            source_current,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn expm_of_a_rotation_and_a_decay() {
        // exp([[0, t], [-t, 0]]) = [[cos t, sin t], [-sin t, cos t]]; a
        // decay exp(-40) in the third slot; t = 7 needs squarings.
        let t = 7.0;
        let mut a = [[0.0; K]; K];
        a[0][1] = t;
        a[1][0] = -t;
        a[2][2] = -40.0;
        let e = expm(&a);
        assert!((e[0][0] - t.cos()).abs() < 1e-13);
        assert!((e[0][1] - t.sin()).abs() < 1e-13);
        assert!((e[1][0] + t.sin()).abs() < 1e-13);
        assert!((e[2][2] - (-40.0_f64).exp()).abs() < 1e-25);
        assert_eq!(e[3][3], 1.0);
    }

    #[test]
    fn impedance_limits() {
        let p = Params::default();
        // At f_s the motional branch is R1 alone.
        let zm = p.motional_impedance(p.omega_s());
        assert!((zm.re - p.r1).abs() < 1e-12 && zm.im.abs() < 1e-9);
        // Far below resonance the terminals are C0 + C1 in parallel.
        let w = 1e-3 * p.omega_s();
        let z = p.impedance(w);
        let want = 1.0 / (w * (p.c0 + p.c1));
        assert!((z.abs() / want - 1.0).abs() < 1e-5, "{z:?} {want}");
    }
}
