//! The stability limit: the largest eigenvalue of the linearised step's
//! operator (elastic part, contact springs, the driven face held) by power
//! iteration, the time step refused above it, and the contact's own limit.

use super::*;

impl Simulation {
    /// Stability is dt^2 lambda_max(K_el + k' / dt^2 K_c) <= (2 (1 - margin))^2
    /// with the contact stiffness k' m / dt^2 of eq. (9): its part
    /// k' lambda_max(K_c) does not depend on dt, so a too stiff penalty is
    /// unstable at every time step. The error naming crack.penalty then.
    pub(super) fn contact_stability_error(&mut self) -> Option<FieldError> {
        self.faces.as_ref()?;
        let bound = (2.0 * (1.0 - STABILITY_MARGIN)).powi(2);
        // dt^2 lambda_max of the springs alone: k' lambda_max(K_c).
        let contact = self.max_eigenvalue(false, true) * self.dt * self.dt;
        let penalty = self.scene.crack.penalty;
        (contact >= bound).then(|| FieldError {
            field: "crack.penalty",
            message: format!(
                "{penalty}: the crack-face contact springs k' m / dt^2 are unstable at every time step (a smaller solver.courant does not help); allowed range [0, {:.4}) for this lattice and mesh.radius",
                penalty * bound / contact
            ),
        })
    }

    /// A courant number that passes the stability check: by Weyl's
    /// inequality lambda_max(K_el + K_c) <= lambda_max(K_el) +
    /// lambda_max(K_c), so dt^2 lambda_el + k' lambda_c <= bound suffices.
    pub(super) fn max_stable_courant(&mut self) -> f64 {
        let courant = self.scene.solver.courant;
        let limit = self.stability_limit * (1.0 - STABILITY_MARGIN);
        if self.faces.is_none() {
            return courant * limit / self.dt;
        }
        let bound = (2.0 * (1.0 - STABILITY_MARGIN)).powi(2);
        let contact = self.max_eigenvalue(false, true) * self.dt * self.dt;
        let elastic = self.max_eigenvalue(true, false);
        if elastic <= 0.0 {
            return courant * limit / self.dt;
        }
        courant * ((bound - contact).max(0.0) / elastic).sqrt() / self.dt
    }

    /// The largest stable time step: 2 / sqrt(lambda_max) of the linearised
    /// operator (contacts engaged, driven u3 held), lambda_max by power
    /// iteration from a fixed pseudo-random start.
    pub(super) fn compute_stability_limit(&mut self) -> f64 {
        let lambda = self.max_eigenvalue(true, true);
        if lambda > 0.0 {
            2.0 / lambda.sqrt()
        } else {
            f64::INFINITY
        }
    }

    /// lambda_max of the linearised operator with the elastic part, the
    /// contact springs, or both (driven u3 held), by power iteration.
    /// a = (eq. 6) / rho of the linearised operator for the field (x1, x3)
    /// into a1, a3, by the stencil sweeps and the slot layout (one thread):
    /// pass 2 runs with v = 0 and dt = 1, so its velocity output is a.
    pub(super) fn apply_linearised_fast(&mut self, x1: &[f64], x3: &[f64]) {
        let op = &self.op;
        let nx = self.lattice.nx;
        let st = op.stencil.as_ref().expect("stencil");
        for r in op.runs.iter().filter(|r| r.regular) {
            let (a, b) = (r.start, r.end);
            strain_run(st, &op.m, x1, x3, a, &mut self.s1[a..b], &mut self.s3[a..b]);
        }
        self.ell
            .strain(&op.m, None, x1, x3, &mut self.s1, &mut self.s3);
        self.a1.fill(0.0);
        self.a3.fill(0.0);
        for r in op.runs.iter().filter(|r| r.regular) {
            let (a, b) = (r.start, r.end);
            accelerate_run(
                st,
                &op.m,
                Leap {
                    dt: 1.0,
                    floor: 0.0,
                },
                SRows::full(&self.s1, nx),
                SRows::full(&self.s3, nx),
                x1,
                x3,
                a,
                &mut self.a1[a..b],
                &mut self.a3[a..b],
                &mut self.un1[a..b],
                &mut self.un3[a..b],
            );
        }
        self.ell.accel(
            &op.m,
            None,
            x1,
            x3,
            &self.s1,
            &self.s3,
            &mut self.a1,
            &mut self.a3,
            nx,
        );
    }

    pub(super) fn max_eigenvalue(&mut self, elastic: bool, contact: bool) -> f64 {
        let n = self.u1.len();
        let mut seed = 0x9E3779B97F4A7C15u64;
        let mut rnd = || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        let mut x1: Vec<f64> = (0..n).map(|_| rnd()).collect();
        let mut x3: Vec<f64> = (0..n).map(|_| rnd()).collect();
        let saved = (std::mem::take(&mut self.u1), std::mem::take(&mut self.u3));
        let weights: Option<Vec<f64>> = self.op.high.as_ref().map(|h| h.weight.clone());
        let weights = weights.as_deref();
        let mut lambda = 0.0;
        for _ in 0..POWER_ITERATIONS {
            for &i in &self.driven {
                x3[i as usize] = 0.0;
            }
            // The norm and Rayleigh quotient of the mass inner product
            // (formulation 3's masses differ; the others' weights are 1).
            let norm = match weights {
                Some(w) => (0..n)
                    .map(|i| w[i] * (x1[i] * x1[i] + x3[i] * x3[i]))
                    .sum::<f64>()
                    .sqrt(),
                None => x1.iter().chain(&x3).map(|v| v * v).sum::<f64>().sqrt(),
            };
            if norm == 0.0 {
                break;
            }
            x1.iter_mut().chain(x3.iter_mut()).for_each(|v| *v /= norm);
            // The linearised operator by the sweep's kernels.
            if elastic {
                match self.sweep {
                    Sweep::Fused | Sweep::Passes => self.apply_linearised_fast(&x1, &x3),
                    Sweep::Exact | Sweep::Hyper => self.apply_exact_fast(&x1, &x3),
                    Sweep::HighOrder => self.apply_high_fast(&x1, &x3),
                    Sweep::Reference => self.op.apply(
                        &x1,
                        &x3,
                        &mut self.s1,
                        &mut self.s3,
                        &mut self.a1,
                        &mut self.a3,
                    ),
                }
            } else {
                self.a1.iter_mut().for_each(|v| *v = 0.0);
                self.a3.iter_mut().for_each(|v| *v = 0.0);
            }
            self.u1 = std::mem::take(&mut x1);
            self.u3 = std::mem::take(&mut x3);
            if contact {
                self.add_contact(Contact::Linear);
            }
            x1 = std::mem::take(&mut self.u1);
            x3 = std::mem::take(&mut self.u3);
            for &i in &self.driven {
                self.a3[i as usize] = 0.0;
            }
            // Rayleigh quotient of -A (unit x).
            lambda = match weights {
                Some(w) => -(0..n)
                    .map(|i| w[i] * (x1[i] * self.a1[i] + x3[i] * self.a3[i]))
                    .sum::<f64>(),
                None => -x1
                    .iter()
                    .zip(&self.a1)
                    .chain(x3.iter().zip(&self.a3))
                    .map(|(x, a)| x * a)
                    .sum::<f64>(),
            };
            for i in 0..n {
                x1[i] = -self.a1[i];
                x3[i] = -self.a3[i];
            }
        }
        self.u1 = saved.0;
        self.u3 = saved.1;
        self.a1.iter_mut().for_each(|v| *v = 0.0);
        self.a3.iter_mut().for_each(|v| *v = 0.0);
        // The power iteration approaches lambda_max from below; the interior
        // Fourier symbol bounds the bulk elastic modes exactly.
        if elastic {
            lambda.max(self.interior_symbol_max())
        } else {
            lambda
        }
    }

    /// The largest eigenvalue of eq. (6)'s symbol on the infinite lattice:
    /// for a mode exp(i k.x) the gradient and divergence are i g_a(k),
    /// g_a = d/n0 sum w r_a sin(k.r) / r^2, the Laplacian -L(k),
    /// L = 2d/n0 sum w (1 - cos(k.r)) / r^2, so omega^2 is the larger
    /// eigenvalue of [[A11 g1^2 + G L, B13 g1 g3], [B13 g1 g3, A33 g3^2 + G L]]
    /// (per rho), over the Brillouin zone by [`crate::engine::exact::symbol_max`].
    pub(super) fn interior_symbol_max(&self) -> f64 {
        if let Some(x) = &self.op.exact {
            return x.symbol_max();
        }
        if let Some(h) = &self.op.high {
            return h.symbol_max();
        }
        let l0 = self.lattice.l0;
        let offs = lattice_offsets(self.scene.mesh.radius);
        let re = self.scene.mesh.radius;
        let w: Vec<(f64, f64, f64, f64)> = offs
            .iter()
            .map(|&(dx, dz)| {
                let (x, z) = (dx as f64, dz as f64);
                let r2 = x * x + z * z;
                (x, z, crate::engine::kernel::weight(r2.sqrt(), re), r2)
            })
            .collect();
        let n0: f64 = w.iter().map(|t| t.2).sum();
        let m = &self.op.m;
        let symbol = |kx: f64, kz: f64| {
            let (mut g1, mut g3, mut lap) = (0.0, 0.0, 0.0);
            for &(x, z, wt, r2) in &w {
                let ph = kx * x + kz * z;
                g1 += wt * x * ph.sin() / r2;
                g3 += wt * z * ph.sin() / r2;
                lap += wt * (1.0 - ph.cos()) / r2;
            }
            let (g1, g3, lap) = (2.0 / n0 * g1, 2.0 / n0 * g3, 4.0 / n0 * lap);
            [
                m.a11 * g1 * g1 + m.g55 * lap,
                m.b13 * g1 * g3,
                m.a33 * g3 * g3 + m.g55 * lap,
            ]
        };
        let best = crate::engine::exact::symbol_max(symbol);
        best / (l0 * l0)
    }
}
