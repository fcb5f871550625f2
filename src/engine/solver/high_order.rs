//! Formulation 3 in the simulation: its operator and crack faces built
//! from the scene (the operator itself is src/engine/high_order/), and its
//! time step: the accelerations by the interior stencil and the particles'
//! own rows, the contact of eq. (9), eq. (7)-(8) and the drive as for the
//! other formulations.

use super::*;
use crate::engine::high_order::operator::{stencil_block, ClassRuns, Stencil};
use crate::engine::high_order::{row_cracks, HighOrder, Layout, Material};

/// Half the order of formulation 3's interior differences (order 2s = 6):
/// the lowest order whose plane waves meet 0.1 % phase error at ten
/// particles per wavelength in every direction (the mixed derivative's
/// error is that of the central difference, k^(2s) / (2s + 1)! (s!)^2).
pub const HIGH_ORDER_S: usize = 3;

/// Formulation 3's operator and the faces of its cracks (one
/// [`CrackFaces`] per crack, laws not yet set), if the scene asks for it.
pub(super) fn high_order_operator(
    s: &Scene,
    lattice: &Lattice,
    cracks: &[&Crack],
) -> Result<Option<(HighOrder, Vec<CrackFaces>)>, EngineError> {
    if s.solver.formulation != Formulation::HighOrder {
        return Ok(None);
    }
    let (nx, nz, l0) = (lattice.nx, lattice.nz, lattice.l0);
    let field = |field: &'static str, message: String| -> EngineError {
        SceneError(vec![FieldError { field, message }]).into()
    };
    let rows = row_cracks(s, cracks, nx, nz, l0)
        .map_err(|e| -> EngineError { SceneError(vec![e]).into() })?;
    let layout = Layout::new(
        nx,
        nz,
        [s.geometry.periodic_x1, s.geometry.periodic_x3],
        &rows,
    )
    .map_err(|e| field("crack.x3", e))?;
    let m = &s.material;
    let material = Material {
        rho: m.density,
        c11: m.C11,
        c13: m.C13,
        c33: m.C33,
        c55: m.C55,
    };
    let op = HighOrder::new(layout, material, l0, HIGH_ORDER_S)
        .map_err(|e| field("solver.formulation", e))?;
    // The faces: each twin (upper face) paired with the particle it
    // doubles (lower face), at distance 0 (the linearised stretch is the
    // relative displacement along the pair's normal, down).
    let mut faces = Vec::with_capacity(cracks.len());
    let mut k = 0;
    for (c, r) in cracks.iter().zip(&rows) {
        let count = r.columns.1 - r.columns.0 + 1;
        let pairs: Vec<ContactPair> = op.layout.faces[k..k + count]
            .iter()
            .map(|&(twin, under)| ContactPair {
                i: twin,
                j: under,
                n: [0.0, -1.0],
                rest: 0.0,
                offset: 0.0,
                gain: 0.0,
                mu: 0.0,
            })
            .collect();
        k += count;
        let line = CrackLine {
            centre: [c.x1, r.row as f64 * l0],
            tangent: [1.0, 0.0],
            normal: [0.0, 1.0],
            length: c.length,
        };
        faces.push(CrackFaces {
            line,
            plus: pairs.iter().map(|p| p.i).collect(),
            minus: pairs.iter().map(|p| p.j).collect(),
            pairs,
        });
    }
    Ok(Some((op, faces)))
}

impl Simulation {
    /// The mass of particle i in units of rho l0^2 (formulation 3's
    /// quadrature weight; 1 for the other formulations).
    #[inline]
    pub(super) fn mass_weight(&self, i: usize) -> f64 {
        self.op.high.as_ref().map_or(1.0, |h| h.weight[i])
    }

    /// The mass weight of a contact pair's spring k' m w / dt^2 (the mean
    /// of its particles' weights; they are equal on full-order lines).
    #[inline]
    pub(super) fn pair_weight(&self, p: &ContactPair) -> f64 {
        match &self.op.high {
            Some(h) => 0.5 * (h.weight[p.i as usize] + h.weight[p.j as usize]),
            None => 1.0,
        }
    }

    /// The lattice site of particle i (a twin's is the particle it
    /// doubles).
    #[inline]
    pub(super) fn site(&self, i: usize) -> usize {
        self.op.high.as_ref().map_or(i, |h| h.layout.site(i))
    }

    /// One time step of formulation 3: in row bands over the worker
    /// threads, the stencil's runs in blocks (accelerations, then eq.
    /// (7)-(8) at once) and the accelerations of the lattice particles with
    /// rows of their own; then the twins' rows, the contact, and their
    /// update.
    pub(super) fn step_high(&mut self) {
        let h = self.op.high.as_ref().expect("formulation 3");
        let (u1, u3) = (&self.u1[..], &self.u3[..]);
        let dt = self.dt;
        let ftz = self.live.flush_subnormals;
        let lattice = h.layout.nx * h.layout.nz;
        let pass = |b0: usize, b1: usize, [v1, v3, un1, un3, a1, a3]: [&mut [f64]; 6]| {
            crate::simd::flushing(ftz, || {
                if let Some(st) = &h.stencil {
                    let lo = h.runs.partition_point(|r| r.1 <= b0);
                    let hi = h.runs.partition_point(|r| r.0 < b1);
                    crate::simd::dispatch(Runs {
                        st,
                        dt,
                        u1,
                        u3,
                        runs: &h.runs[lo..hi.max(lo)],
                        b0,
                        out: [v1, v3, un1, un3],
                    });
                }
                let runs = &h.classes.runs;
                let lo = runs.partition_point(|r| r.1 <= b0);
                let hi = runs.partition_point(|r| r.0 < b1.min(lattice));
                crate::simd::dispatch(ClassRuns {
                    classes: &h.classes,
                    runs: &runs[lo..hi.max(lo)],
                    u1,
                    u3,
                    b0,
                    out: [a1, a3],
                });
            });
        };
        let arrays = [
            &mut self.v1[..],
            &mut self.v3[..],
            &mut self.un1[..],
            &mut self.un3[..],
            &mut self.a1[..],
            &mut self.a3[..],
        ];
        let bands = &self.bands[..];
        over_bands(&self.pool, bands, arrays, &pass);
        let runs = &h.classes.runs;
        let first_twin = runs.partition_point(|r| r.0 < lattice);
        crate::simd::dispatch(ClassRuns {
            classes: &h.classes,
            runs: &runs[first_twin..],
            u1: &self.u1,
            u3: &self.u3,
            b0: 0,
            out: [&mut self.a1[..], &mut self.a3[..]],
        });
        self.add_contact(Contact::Step);
        let h = self.op.high.as_ref().expect("formulation 3");
        for &i in &h.rows.irregular {
            let i = i as usize;
            self.un1[i] = advance(dt, self.u1[i], &mut self.v1[i], self.a1[i]);
            self.un3[i] = advance(dt, self.u3[i], &mut self.v3[i], self.a3[i]);
        }
        self.finish_step();
    }
}

/// Particles of a run whose sums stay in registers (one block).
const BLOCK: usize = 8;

/// The stencil's runs of one band, for [`crate::simd::dispatch`]: the
/// accelerations and eq. (7)-(8) into `out` (v1, v3, un1, un3 of the band,
/// from particle `b0`).
struct Runs<'a, 'b> {
    st: &'a Stencil,
    dt: f64,
    u1: &'a [f64],
    u3: &'a [f64],
    runs: &'a [(usize, usize)],
    b0: usize,
    out: [&'b mut [f64]; 4],
}

impl crate::simd::Kernel for Runs<'_, '_> {
    type Output = ();
    #[inline(always)]
    fn run(self) {
        let [v1, v3, un1, un3] = self.out;
        for &(a, b) in self.runs {
            let full = (b - a) / BLOCK * BLOCK;
            let mut i = a;
            while i < b {
                let o = i - self.b0;
                let out = [&mut v1[o..], &mut v3[o..], &mut un1[o..], &mut un3[o..]];
                if i < a + full {
                    run_block::<BLOCK>(self.st, self.dt, self.u1, self.u3, i, out);
                    i += BLOCK;
                } else {
                    run_block::<1>(self.st, self.dt, self.u1, self.u3, i, out);
                    i += 1;
                }
            }
        }
    }
}

/// W particles from a: the stencil's accelerations ([`stencil_block`]),
/// then v += dt a, u_next = u + dt v.
#[inline(always)]
fn run_block<const W: usize>(
    st: &Stencil,
    dt: f64,
    u1: &[f64],
    u3: &[f64],
    a: usize,
    [v1, v3, un1, un3]: [&mut [f64]; 4],
) {
    let (x, z) = stencil_block::<W>(st, a, u1, u3);
    let (c1, c3) = (&u1[a..a + W], &u3[a..a + W]);
    let (v1, v3, un1, un3) = (&mut v1[..W], &mut v3[..W], &mut un1[..W], &mut un3[..W]);
    for k in 0..W {
        un1[k] = advance(dt, c1[k], &mut v1[k], x[k]);
        un3[k] = advance(dt, c3[k], &mut v3[k], z[k]);
    }
}
