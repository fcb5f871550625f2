//! Crack-face contact, eq. (9), and every crack-face law: the penalty
//! spring k = k' m / dt^2 of each face pair (scaled for inclined cracks),
//! the gap, closure pressure and roughness offsets, Coulomb friction with
//! its tangential spring, the energy-consistent transition correction of a
//! pair that crossed delta = 0 in a step, and the face pairs' stiffness set
//! up from the scene.

use super::*;

/// How [`Simulation::add_contact`] is called.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Contact {
    /// Every pair a linear normal spring (the stability analysis).
    Linear,
    /// A time step: friction's slip state advances.
    Step,
    /// A diagnostic at the current state: nothing changes.
    Probe,
}

/// A contact pair that crossed delta = 0 in the last step: its delta at
/// t_k, t_{k+1} and (predicted, uncorrected) t_{k+2}, and its direction.
#[derive(Debug, Clone, Copy)]
pub(super) struct Transition {
    pair: usize,
    d0: f64,
    d1: f64,
    d2: f64,
    dir: [f64; 2],
}

impl Simulation {
    /// Eq. (9): contact accelerations added to a1, a3. With `all` every
    /// pair acts as a linear spring (for the stability analysis), otherwise
    /// only pairs in penetration push, and a pair that crossed delta = 0
    /// during the last step gets the transition correction of
    /// [`transition_correction`] (the one-sided spring is then energy
    /// consistent). Called with a1, a3 holding every other acceleration of
    /// the face particles and v1, v3 their v_{k+1/2}.
    pub(super) fn add_contact(&mut self, mode: Contact) {
        let mut f = self.take_fields();
        self.add_contact_in(&mut f, mode);
        self.put_fields(f);
    }

    /// [`Simulation::add_contact`] on the fields `f` (either precision; the
    /// arithmetic in f64).
    pub(super) fn add_contact_in<T: Real>(&mut self, f: &mut Fields<T>, mode: Contact) {
        let Some(faces) = &self.faces else { return };
        let all = mode == Contact::Linear;
        let mass = self.scene.material.density * self.lattice.l0 * self.lattice.l0;
        let dt = self.dt;
        let current = self.scene.solver.geometry == GeometricForm::Current;
        let stretch = |p: &ContactPair, du: [f64; 2]| {
            if current {
                pair_stretch(p.n, p.rest, du)
            } else {
                (p.n[0] * du[0] + p.n[1] * du[1], p.n)
            }
        };
        for (k, p) in faces.pairs.iter().enumerate() {
            let (i, j) = (p.i as usize, p.j as usize);
            let du = [
                f.u1[j].wide() - f.u1[i].wide(),
                f.u3[j].wide() - f.u3[i].wide(),
            ];
            let (g, mu) = (p.gain, p.mu);
            if mu > 0.0 && !all {
                // Coulomb friction: a tangential spring of the normal
                // spring's stiffness from the pair's anchor, its force
                // capped at mu times the total normal force (static
                // pre-compression included); beyond it the anchor slips.
                let (delta, _) = stretch(p, du);
                let t = [-p.n[1], p.n[0]];
                let tau = t[0] * du[0] + t[1] * du[1];
                let pressed = -(delta + p.offset);
                let ft = if pressed > 0.0 {
                    let cap = mu * g * pressed;
                    let trial = g * (tau - self.slip[k]);
                    if trial.abs() > cap {
                        let ft = cap.copysign(trial);
                        if mode == Contact::Step {
                            let anchor = tau - ft / g;
                            self.dissipated +=
                                mass * self.pair_weight(p) * cap * (anchor - self.slip[k]).abs();
                            self.slip[k] = anchor;
                        }
                        ft
                    } else {
                        trial
                    }
                } else {
                    if mode == Contact::Step {
                        self.slip[k] = tau;
                    }
                    0.0
                };
                f.a1[i] = T::of(f.a1[i].wide() + ft * t[0]);
                f.a3[i] = T::of(f.a3[i].wide() + ft * t[1]);
                f.a1[j] = T::of(f.a1[j].wide() - ft * t[0]);
                f.a3[j] = T::of(f.a3[j].wide() - ft * t[1]);
            }
            let (delta, dir) = if all {
                (p.n[0] * du[0] + p.n[1] * du[1], p.n)
            } else {
                stretch(p, du)
            };
            // A pressed pair (offset < 0) pulls with its released
            // pre-compression once open.
            if all || delta + p.offset < 0.0 || p.offset < 0.0 {
                // F_i = -k (l0 - |r_ij|) r_ij / |r_ij| with |r_ij| - l0 = delta
                // (shifted by the pair's offset, see `contact_law`).
                let a = if all {
                    g * delta
                } else {
                    contact_law(g, delta, p.offset).1
                };
                let force = [a * dir[0], a * dir[1]];
                f.a1[i] = T::of(f.a1[i].wide() + force[0]);
                f.a3[i] = T::of(f.a3[i].wide() + force[1]);
                f.a1[j] = T::of(f.a1[j].wide() - force[0]);
                f.a3[j] = T::of(f.a3[j].wide() - force[1]);
            }
        }
        if all {
            return;
        }
        // Transitions: the previous displacement is u - dt v_{k+1/2}; the
        // pair's delta at t_{k+2} from v_{k+3/2} without a correction.
        let predicted = |a1: &[T], a3: &[T], p: &ContactPair| {
            let (i, j) = (p.i as usize, p.j as usize);
            let du = [
                f.u1[j].wide() - f.u1[i].wide(),
                f.u3[j].wide() - f.u3[i].wide(),
            ];
            let dv = [
                f.v1[j].wide() - f.v1[i].wide(),
                f.v3[j].wide() - f.v3[i].wide(),
            ];
            let (d1, dir) = stretch(p, du);
            let dw = [
                dv[0] + dt * (a1[j].wide() - a1[i].wide()),
                dv[1] + dt * (a3[j].wide() - a3[i].wide()),
            ];
            (d1, dir, dv, d1 + dt * (dir[0] * dw[0] + dir[1] * dw[1]))
        };
        let mut moved = std::mem::take(&mut self.transitions);
        moved.clear();
        for (k, p) in faces.pairs.iter().enumerate() {
            let (d1, dir, dv, d2) = predicted(&f.a1, &f.a3, p);
            let du = [
                f.u1[p.j as usize].wide() - f.u1[p.i as usize].wide() - dt * dv[0],
                f.u3[p.j as usize].wide() - f.u3[p.i as usize].wide() - dt * dv[1],
            ];
            let (d0, _) = stretch(p, du);
            if (d0 + p.offset < 0.0) != (d1 + p.offset < 0.0) {
                moved.push(Transition {
                    pair: k,
                    d0,
                    d1,
                    dir,
                    d2,
                });
            }
        }
        // One after the other: a face particle may belong to several pairs,
        // and each correction sees the ones before it.
        for t in &moved {
            let p = &faces.pairs[t.pair];
            let (i, j) = (p.i as usize, p.j as usize);
            let d2 = predicted(&f.a1, &f.a3, p).3;
            let eta = transition_correction(p.gain, p.offset, dt, t.d0, t.d1, t.d2, d2);
            f.a1[i] = T::of(f.a1[i].wide() - eta * t.dir[0]);
            f.a3[i] = T::of(f.a3[i].wide() - eta * t.dir[1]);
            f.a1[j] = T::of(f.a1[j].wide() + eta * t.dir[0]);
            f.a3[j] = T::of(f.a3[j].wide() + eta * t.dir[1]);
        }
        self.transitions = moved;
    }
}

/// |r| - rest and r / |r| for r = rest n + du, computed without the
/// cancellation of |r| - rest at nanometre stretches.
#[inline]
pub(super) fn pair_stretch(n: [f64; 2], rest: f64, du: [f64; 2]) -> (f64, [f64; 2]) {
    let r = [rest * n[0] + du[0], rest * n[1] + du[1]];
    let len = (r[0] * r[0] + r[1] * r[1]).sqrt();
    let delta =
        (2.0 * rest * (n[0] * du[0] + n[1] * du[1]) + du[0] * du[0] + du[1] * du[1]) / (len + rest);
    (delta, [r[0] / len, r[1] / len])
}

/// The contact law of a pair per unit mass: its potential Phi(delta) [m^2/s^2]
/// and Phi'(delta) [m/s^2], the acceleration the pair's particles get along
/// the pair (attracting when positive), for a pair of offset s.
///
/// The spring pushes when delta + s < 0: Phi = 1/2 g min(delta + s, 0)^2
/// for s >= 0 (an open gap s). For s < 0 (faces pressed together by a
/// static closure pressure, penetration -s at equilibrium) the static
/// force is balanced by the static stress field, which is not simulated:
/// the dynamic law is the total minus its static part,
/// Phi'(delta) = g (min(delta + s, 0) - s): a linear spring (the faces act
/// as bonded) until delta = -s, then the constant g (-s) of the released
/// pre-compression. Phi is C1 and piecewise quadratic in both cases, and
/// Phi(0) = Phi'(0) = 0.
#[inline]
pub(super) fn contact_law(g: f64, delta: f64, s: f64) -> (f64, f64) {
    let c = (delta + s).min(0.0);
    let c0 = s.min(0.0);
    (0.5 * g * (c * c - c0 * c0) - g * c0 * delta, g * (c - c0))
}

/// The length [m] of a crack inside the body: its segment clipped to the
/// rectangle [0, width] x [0, height] (a crack across a periodic strip
/// counts once).
pub(super) fn crack_length_inside(c: &Crack, g: &Geometry) -> f64 {
    let (t1, t3) = (c.angle.cos(), c.angle.sin());
    let (mut lo, mut hi) = (-c.length / 2.0, c.length / 2.0);
    for (x, t, max) in [(c.x1, t1, g.width), (c.x3, t3, g.height)] {
        if t.abs() < 1e-15 {
            continue;
        }
        let (a, b) = ((0.0 - x) / t, (max - x) / t);
        lo = lo.max(a.min(b));
        hi = hi.min(a.max(b));
    }
    (hi - lo).max(0.0)
}

/// Whether a crack lies along the lattice (angle a multiple of pi / 2): its
/// faces are straight rows or columns, one pair per particle, as in the
/// paper.
pub(super) fn lattice_aligned(angle: f64) -> bool {
    let q = angle / std::f64::consts::FRAC_PI_2;
    (q - q.round()).abs() < 1e-12
}

/// The contact law of a crack's pairs (`length` its length inside the
/// body):
/// - the spring of eq. (9), g = k' / dt^2 per unit mass. On a crack along
///   the lattice every face particle has one pair, as in the paper. An
///   inclined crack's staircase faces have more pairs per unit length, in
///   several directions n_p: each is scaled by
///   (length / l0 + 1) / sum_p (n_p . N)^2 (N the crack normal), so that
///   the faces' normal stiffness per unit length, sum_p g (n_p . N)^2 /
///   length, is the aligned crack's g / l0 (the + 1: an aligned crack of
///   length L spans L / l0 + 1 particles).
/// - the offset: crack.gap plus a seeded normal sample of standard
///   deviation crack.roughness, minus the static penetration P0 = p0 L / k
///   of crack.closurePressure p0 over the pair's share L of the crack
///   length (k = m g the pair's spring).
/// - the friction coefficient.
pub(super) fn set_contact(f: &mut CrackFaces, c: &Crack, length: f64, l0: f64, dt: f64, mass: f64) {
    let n = f.pairs.len().max(1) as f64;
    let mut g = c.penalty / (dt * dt);
    if !lattice_aligned(c.angle) {
        let normal = f.line.normal;
        let sum: f64 = f
            .pairs
            .iter()
            .map(|p| (p.n[0] * normal[0] + p.n[1] * normal[1]).powi(2))
            .sum();
        if sum > 0.0 {
            g *= (length / l0 + 1.0) / sum;
        }
    }
    let pressed = if c.closure_pressure > 0.0 && g > 0.0 {
        c.closure_pressure * (length / n) / (mass * g)
    } else {
        0.0
    };
    let mut rng = SplitMix64(u64::from(c.seed) ^ 0x6d70_7363_7261_636b);
    for p in &mut f.pairs {
        let rough = if c.roughness > 0.0 {
            c.roughness * rng.normal()
        } else {
            0.0
        };
        p.offset = c.gap + rough - pressed;
        p.gain = g;
        p.mu = c.friction;
    }
}

/// A small seeded generator (splitmix64) for the roughness sample: the
/// same seed gives the same faces on every platform.
pub(super) struct SplitMix64(u64);

impl SplitMix64 {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
    /// Uniform in (0, 1).
    fn uniform(&mut self) -> f64 {
        ((self.next() >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    }
    /// Standard normal (Box-Muller).
    fn normal(&mut self) -> f64 {
        let (a, b) = (self.uniform(), self.uniform());
        (-2.0 * a.ln()).sqrt() * (2.0 * std::f64::consts::PI * b).cos()
    }
}

/// The energy-consistent correction of a one-sided contact spring at a
/// transition, as an acceleration eta of the pair's relative motion (+eta
/// dir on j, -eta dir on i) [m/s^2].
///
/// Symplectic Euler conserves E_k = 1/2 m v_{k-1/2} . v_{k+1/2} + U(u_k)
/// exactly for a quadratic potential U. From step k to k+1 it changes by
/// the trapezoid-rule error of U along u_k -> u_{k+1}, which for the
/// piecewise-quadratic spring Phi(delta) = 1/2 k min(delta, 0)^2 is
/// nonzero only when delta changes sign:
/// e/m = [Phi_1 - Phi_0 - 1/2 (delta_1 - delta_0) (Phi'_0 + Phi'_1)] / m
/// (-1/2 g p x < 0 entering, +1/2 g p q > 0 leaving, with p the
/// penetration and x, q the gaps on either side: of relative size k'
/// and random sign, these pump a stiff contact while the crack claps).
///
/// Extra forces H applied at step k+1 change the energy over the next two
/// steps by their work 1/2 (u_{k+2} - u_k) . H, and move u_{k+2} by
/// dt^2 H / m. Added one pair after another, the pair's eta adds
/// dt^2 eta^2 + (D - D0 / 2) eta, D = delta_2 - delta_0 with the
/// corrections so far (`d2`), D0 without any (`d2_free`); the eta that
/// cancels e is the root of dt^2 eta^2 + (D - D0 / 2) eta + e/m = 0 that
/// vanishes with e. Without a real root (a grazing transition that gained
/// energy) the eta that removes the most is taken.
pub(super) fn transition_correction(
    g: f64,
    offset: f64,
    dt: f64,
    d0: f64,
    d1: f64,
    d2_free: f64,
    d2: f64,
) -> f64 {
    let (phi0, dphi0) = contact_law(g, d0, offset);
    let (phi1, dphi1) = contact_law(g, d1, offset);
    let e = phi1 - phi0 - 0.5 * (d1 - d0) * (dphi0 + dphi1);
    let half = (d2 - d0) - 0.5 * (d2_free - d0);
    if half == 0.0 {
        return 0.0;
    }
    let disc = half * half - 4.0 * dt * dt * e;
    if disc < 0.0 {
        return -half / (2.0 * dt * dt);
    }
    // The small root of dt^2 eta^2 + half eta + e = 0, without cancellation.
    -2.0 * e / (half + half.signum() * disc.sqrt())
}
