//! The particles off the regular runs (near faces and the crack), grouped
//! by row.
//!
//! Each such particle's interactions sit in slots: slot k of particle p
//! holds its k-th interaction in the order of its interaction list, so the
//! sums are formed in the same order as [`super::operators`]' reference;
//! a particle runs over its own slot count (a surface particle has 8 or 9
//! of the 12). Within a row group the layout is slot-major.
//!
//! The row groups let the fused sweep handle a row's irregular particles
//! with the row (on the row band's thread).

use super::operators::{Mps, Neighbours, PairCoefficients};
use super::stencil::{Moduli, Real, SRows, RING};

/// The irregular particles' interactions, slot-major within row groups.
#[derive(Debug, Clone)]
pub struct Irregular {
    /// The particles (in index order).
    pub particles: Vec<u32>,
    slots: usize,
    /// Row q's particles are `particles[rows[q]..rows[q + 1]]`.
    rows: Vec<usize>,
    /// Slot k of the group's particle p (group start g, size P) is at
    /// `g * slots + k * P + p`: the neighbour.
    nbr: Vec<u32>,
    /// The neighbour's place in the fused sweep's ring of rows.
    ring_at: Vec<u32>,
    /// Each particle's own place in the ring.
    ring_self: Vec<u32>,
    /// 1 for a real interaction, 0 for an empty slot.
    mask: Vec<f64>,
    /// Initial offsets (a placeholder of length l0 in empty slots).
    r0: Vec<[f64; 2]>,
    /// Linearised coefficients (zero in empty slots).
    coef: Vec<PairCoefficients>,
    /// Each particle's slot count.
    len: Vec<u8>,
    /// The particles outside contact (whose acceleration is final after
    /// pass 2, so the fused sweep updates them with their row), grouped
    /// by row as `particles`: row q's are `free[free_rows[q]..free_rows[q + 1]]`.
    free: Vec<u32>,
    free_rows: Vec<usize>,
    /// The others (in contact), in index order.
    held: Vec<u32>,
}

/// The ring position of particle j of a lattice with rows of nx.
fn ring_pos(j: usize, nx: usize) -> u32 {
    (((j / nx) % RING) * nx + j % nx) as u32
}

impl Irregular {
    /// The slot layout of `particles` (in index order) from the interaction
    /// lists and their initial offsets and (linearised) coefficients, on a
    /// lattice of `nz` rows of `nx`.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        particles: &[u32],
        nb: &Neighbours,
        r0: &[[f64; 2]],
        coef: &[PairCoefficients],
        l0: f64,
        nx: usize,
        nz: usize,
    ) -> Self {
        let np = particles.len();
        let slots = particles
            .iter()
            .map(|&i| nb.of(i as usize).len())
            .max()
            .unwrap_or(0);
        let rows: Vec<usize> = (0..=nz)
            .map(|q| particles.partition_point(|&i| (i as usize) < q * nx))
            .collect();
        let mut ell = Irregular {
            particles: particles.to_vec(),
            slots,
            nbr: vec![0; slots * np],
            ring_at: vec![0; slots * np],
            ring_self: particles
                .iter()
                .map(|&i| ring_pos(i as usize, nx))
                .collect(),
            mask: vec![0.0; slots * np],
            r0: vec![[l0, 0.0]; slots * np],
            coef: vec![PairCoefficients::default(); slots * np],
            len: particles
                .iter()
                .map(|&i| nb.of(i as usize).len() as u8)
                .collect(),
            free: particles.to_vec(),
            free_rows: rows.clone(),
            held: Vec::new(),
            rows,
        };
        for q in 0..nz {
            let (g0, g1) = (ell.rows[q], ell.rows[q + 1]);
            let size = g1 - g0;
            for (p, &i) in particles[g0..g1].iter().enumerate() {
                let s = nb.start[i as usize] as usize;
                for k in 0..slots {
                    let at = g0 * slots + k * size + p;
                    ell.nbr[at] = i;
                    ell.ring_at[at] = ring_pos(i as usize, nx);
                    if let Some(&j) = nb.of(i as usize).get(k) {
                        ell.nbr[at] = j;
                        ell.ring_at[at] = ring_pos(j as usize, nx);
                        ell.mask[at] = 1.0;
                        ell.r0[at] = r0[s + k];
                        ell.coef[at] = coef[s + k];
                    }
                }
            }
        }
        ell
    }

    /// The irregular particles of row q.
    pub fn row(&self, q: usize) -> &[u32] {
        &self.particles[self.rows[q]..self.rows[q + 1]]
    }

    /// Mark the particles in contact (`contact`, any order): their
    /// acceleration gets the contact forces after pass 2, so they are not
    /// among [`Irregular::free_row`]'s.
    pub fn set_contact(&mut self, contact: &[u32], nx: usize) {
        let mut touched = contact.to_vec();
        touched.sort_unstable();
        let (held, free) = self
            .particles
            .iter()
            .partition(|i| touched.binary_search(i).is_ok());
        (self.held, self.free) = (held, free);
        self.free_rows = (0..self.rows.len())
            .map(|q| self.free.partition_point(|&i| (i as usize) < q * nx))
            .collect();
    }

    /// The irregular particles in contact (index order).
    pub fn held(&self) -> &[u32] {
        &self.held
    }

    /// The irregular particles of row q outside contact.
    pub fn free_row(&self, q: usize) -> &[u32] {
        &self.free[self.free_rows[q]..self.free_rows[q + 1]]
    }

    /// The coefficients of slot `at` for the displacement difference du:
    /// the stored linearised ones, or eq. (1)-(3)'s from r = r0 + du.
    #[inline(always)]
    fn coefficients(&self, at: usize, mps: Option<&Mps>, du: [f64; 2]) -> PairCoefficients {
        match mps {
            None => self.coef[at],
            Some(mps) => {
                let r0 = self.r0[at];
                let c = mps.coefficients(r0, [r0[0] + du[0], r0[1] + du[1]]);
                let w = self.mask[at];
                PairCoefficients {
                    gx: c.gx * w,
                    gz: c.gz * w,
                    lap: c.lap * w,
                }
            }
        }
    }

    /// Pass 1, eq. (1), at the irregular particles of row q: `put(i, ring
    /// position of i, s1, s3)` for each. `mps` selects the
    /// current-configuration form. The fields may be single precision; the
    /// sums are formed in f64 either way.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    pub fn strain_row<T: Real>(
        &self,
        q: usize,
        m: &Moduli,
        mps: Option<&Mps>,
        u1: &[T],
        u3: &[T],
        mut put: impl FnMut(usize, usize, f64, f64),
    ) {
        let (g0, g1) = (self.rows[q], self.rows[q + 1]);
        let np = g1 - g0;
        let base = g0 * self.slots;
        for p in 0..np {
            let i = self.particles[g0 + p] as usize;
            let (mut e11, mut e33) = (0.0, 0.0);
            for k in 0..self.len[g0 + p] as usize {
                let at = base + k * np + p;
                let j = self.nbr[at] as usize;
                let du = [u1[j].wide() - u1[i].wide(), u3[j].wide() - u3[i].wide()];
                let c = self.coefficients(at, mps, du);
                e11 += du[0] * c.gx;
                e33 += du[1] * c.gz;
            }
            put(
                i,
                self.ring_self[g0 + p] as usize,
                m.a11 * e11 + m.b13 * e33,
                m.b13 * e11 + m.a33 * e33,
            );
        }
    }

    /// Pass 2, eq. (2)-(3), at the irregular particles of row q, with the
    /// pass-1 fields from `s1`, `s3`: `put(i, a1, a3)` for each.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    pub fn accel_row<T: Real>(
        &self,
        q: usize,
        m: &Moduli,
        mps: Option<&Mps>,
        u1: &[T],
        u3: &[T],
        s1: SRows<T>,
        s3: SRows<T>,
        mut put: impl FnMut(usize, f64, f64),
    ) {
        let (g0, g1) = (self.rows[q], self.rows[q + 1]);
        let np = g1 - g0;
        let base = g0 * self.slots;
        for p in 0..np {
            let i = self.particles[g0 + p] as usize;
            let ri = self.ring_self[g0 + p] as usize;
            let (s1i, s3i) = (s1.get(i, ri).wide(), s3.get(i, ri).wide());
            let (mut d1, mut d3, mut l1, mut l3) = (0.0, 0.0, 0.0, 0.0);
            for k in 0..self.len[g0 + p] as usize {
                let at = base + k * np + p;
                let (j, rj) = (self.nbr[at] as usize, self.ring_at[at] as usize);
                let du = [u1[j].wide() - u1[i].wide(), u3[j].wide() - u3[i].wide()];
                let c = self.coefficients(at, mps, du);
                d1 += (s1.get(j, rj).wide() + s1i) * c.gx;
                d3 += (s3.get(j, rj).wide() + s3i) * c.gz;
                l1 += du[0] * c.lap;
                l3 += du[1] * c.lap;
            }
            put(i, d1 + m.g55 * l1, d3 + m.g55 * l3);
        }
    }

    /// Pass 1 at every irregular particle: s1, s3 at the particles' indices.
    #[allow(clippy::too_many_arguments)]
    pub fn strain(
        &self,
        m: &Moduli,
        mps: Option<&Mps>,
        u1: &[f64],
        u3: &[f64],
        s1: &mut [f64],
        s3: &mut [f64],
    ) {
        for q in 0..self.rows.len() - 1 {
            self.strain_row(q, m, mps, u1, u3, |i, _, a, b| {
                s1[i] = a;
                s3[i] = b;
            });
        }
    }

    /// Pass 2 at every irregular particle: a1, a3 at the particles' indices
    /// (`nx` the row length).
    #[allow(clippy::too_many_arguments)]
    pub fn accel(
        &self,
        m: &Moduli,
        mps: Option<&Mps>,
        u1: &[f64],
        u3: &[f64],
        s1: &[f64],
        s3: &[f64],
        a1: &mut [f64],
        a3: &mut [f64],
        nx: usize,
    ) {
        let (s1, s3) = (SRows::full(s1, nx), SRows::full(s3, nx));
        for q in 0..self.rows.len() - 1 {
            self.accel_row(q, m, mps, u1, u3, s1, s3, |i, a, b| {
                a1[i] = a;
                a3[i] = b;
            });
        }
    }
}
