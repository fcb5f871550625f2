//! Diagnostics of a running simulation: the discrete energy (kinetic,
//! elastic, contact, drive work) and the blow-up check on the fields and
//! outputs.

use super::*;

impl Simulation {
    /// A non-finite value, a particle velocity above 0.25 c_max (the
    /// driven face's excepted) or a displacement above l0 stops the run: an instability grows
    /// exponentially, so it passes these within a few checks, while a
    /// physical state (even a crack open by several drive amplitudes)
    /// stays far below them.
    /// Whether an output displacement is beyond the blow-up limit or not
    /// finite.
    pub(super) fn outputs_suspect(&self) -> bool {
        let umax = BLOWUP_DISPLACEMENT * self.lattice.l0;
        let o = &self.cur;
        [
            o.probe[0],
            o.probe[1],
            o.probe2[0],
            o.probe2[1],
            o.opening,
            o.drive_u3,
        ]
        .iter()
        .any(|x| x.is_nan() || x.abs() > umax)
            || !o.friction_energy.is_finite()
    }

    pub(super) fn check_blowup(&self) -> Result<(), EngineError> {
        match &self.single {
            Some(f) => self.check_blowup_in(&f.u1, &f.u3, &f.v1, &f.v3),
            None => self.check_blowup_in(&self.u1, &self.u3, &self.v1, &self.v3),
        }
    }

    /// [`Simulation::check_blowup`] of the fields u1, u3, v1, v3 (either
    /// precision).
    pub(super) fn check_blowup_in<T: Real>(
        &self,
        u1: &[T],
        u3: &[T],
        v1: &[T],
        v3: &[T],
    ) -> Result<(), EngineError> {
        let vmax = BLOWUP_VELOCITY * self.scene.c_max();
        let umax = BLOWUP_DISPLACEMENT * self.lattice.l0;
        // The common case, nothing wrong, by a branch-free pass that
        // vectorises (this runs at the end of every communication step);
        // the particle is looked for only when something is.
        let clean = |f: &[T], limit: f64| {
            f.chunks(256).all(|c| {
                !c.iter().fold(false, |b, &x| {
                    let x = x.wide();
                    b | x.is_nan() | (x.abs() > limit)
                })
            })
        };
        let v3_clean = clean(v3, vmax) || {
            // The driven face may move at any speed (below).
            (0..v3.len()).all(|i| {
                v3[i].wide().abs() <= vmax || self.driven.binary_search(&(i as u32)).is_ok()
            })
        };
        if clean(v1, vmax) && v3_clean && clean(u1, umax) && clean(u3, umax) {
            return Ok(());
        }
        let bad = |x: f64, limit: f64| x.is_nan() || x.abs() > limit;
        let over = |f: &[T], limit: f64| f.iter().position(|&x| bad(x.wide(), limit));
        // The driven face's velocity is the importer's (a step in a direct
        // drive is legal): it is checked through its displacement.
        let driven = |i: &usize| self.driven.binary_search(&(*i as u32)).is_ok();
        let over_v3 = || (0..v3.len()).find(|i| bad(v3[*i].wide(), vmax) && !driven(i));
        let (what, i) = if let Some(i) = over(v1, vmax).or_else(over_v3) {
            (
                format!(
                    "velocity ({:.3e}, {:.3e}) m/s exceeds {BLOWUP_VELOCITY} c_max = {vmax:.3e} m/s or is not finite",
                    v1[i].wide(), v3[i].wide()
                ),
                i,
            )
        } else if let Some(i) = over(u1, umax).or_else(|| over(u3, umax)) {
            (
                format!(
                    "displacement ({:.3e}, {:.3e}) m exceeds {BLOWUP_DISPLACEMENT} l0 = {umax:.3e} m or is not finite",
                    u1[i].wide(), u3[i].wide()
                ),
                i,
            )
        } else {
            return Ok(());
        };
        let p = self.lattice.position(self.site(i));
        Err(EngineError::BlowUp {
            step: self.step,
            time: self.time(),
            message: format!("{what} at particle ({:.4e}, {:.4e}) m", p[0], p[1]),
        })
    }

    /// The energy per unit thickness at t_k: kinetic from the leapfrog
    /// product v_{k-1/2} . v_{k+1/2} (exactly conserved with the quadratic
    /// strain energy for a linear system), strain -1/2 m u . a_el(u), contact
    /// the pairs' m Phi(delta) (1/2 k delta^2 in penetration for the paper's
    /// touching faces; `contact_law`).
    pub fn energy(&mut self) -> Energy {
        self.sync_double();
        let m = self.scene.material.density * self.lattice.l0 * self.lattice.l0;
        self.elastic_acceleration();
        let mut strain = 0.0;
        match self.op.exact.as_ref().filter(|_| self.op.current) {
            // Formulation 2, current configuration: the nonlinear strain
            // energy itself (src/engine/hyper.rs).
            Some(x) => {
                strain = hyper::strain_energy(x, &self.op.nb, &self.op.r0, &self.u1, &self.u3, m)
            }
            None => {
                for i in 0..self.u1.len() {
                    strain -= 0.5
                        * m
                        * self.mass_weight(i)
                        * (self.u1[i] * self.a1[i] + self.u3[i] * self.a3[i]);
                }
            }
        }
        let mut contact = 0.0;
        let current = self.op.current;
        if let Some(f) = &self.faces {
            for p in &f.pairs {
                let (i, j) = (p.i as usize, p.j as usize);
                let du = [self.u1[j] - self.u1[i], self.u3[j] - self.u3[i]];
                // The stretch the contact force uses (`add_contact`).
                let d = if current {
                    pair_stretch(p.n, p.rest, du).0
                } else {
                    p.n[0] * du[0] + p.n[1] * du[1]
                };
                contact += m * self.pair_weight(p) * contact_law(p.gain, d, p.offset).0;
            }
            // The tangential springs of friction, stretched from their
            // anchors (at most to the slip limit).
            for (k, p) in f.pairs.iter().enumerate() {
                let (g, mu) = (p.gain, p.mu);
                if mu > 0.0 {
                    let (i, j) = (p.i as usize, p.j as usize);
                    let du = [self.u1[j] - self.u1[i], self.u3[j] - self.u3[i]];
                    let pressed = -(p.n[0] * du[0] + p.n[1] * du[1] + p.offset);
                    if pressed > 0.0 {
                        let tau = -p.n[1] * du[0] + p.n[0] * du[1];
                        let e = (tau - self.slip[k]).clamp(-mu * pressed, mu * pressed);
                        contact += 0.5 * m * self.pair_weight(p) * g * e * e;
                    }
                }
            }
        }
        self.add_contact(Contact::Probe);
        let driven_fixed = |i: usize| self.driven.binary_search(&(i as u32)).is_ok();
        let mut kinetic = 0.0;
        for i in 0..self.u1.len() {
            let w1 = self.v1[i] + self.dt * self.a1[i];
            let w3 = if driven_fixed(i) {
                self.v3[i]
            } else {
                self.v3[i] + self.dt * self.a3[i]
            };
            kinetic += 0.5 * m * self.mass_weight(i) * (self.v1[i] * w1 + self.v3[i] * w3);
        }
        Energy {
            kinetic,
            strain,
            contact,
        }
    }
}

/// Energy per unit thickness [J/m].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Energy {
    pub kinetic: f64,
    pub strain: f64,
    pub contact: f64,
}

impl Energy {
    pub fn total(&self) -> f64 {
        self.kinetic + self.strain + self.contact
    }
}
