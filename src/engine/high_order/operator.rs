//! The elastic operator of formulation 3 and its assembly.
//!
//! The discrete strain energy per unit thickness is a quadrature of the
//! exact orthotropic energy density over the nodes plus a stabiliser:
//!
//! ```text
//! E = sum_n w_n 1/2 (C11 e11^2 + 2 C13 e11 e33 + C33 e33^2 + C55 g13^2)
//!   + sum_lines sum_windows beta (Delta^(s+1) u)^2
//! ```
//!
//! with `w_n = Hx Hz` the SBP weights of node n's own lines, the strains
//! `e11 = Dx u1`, `e33 = Dz u3`, `g13 = Dz u1 + Dx u3` by the SBP
//! derivatives of `sbp.rs` along them, and the stabiliser's (s+1)-th
//! differences along every line (weight `beta = alpha_s C tau` with C11 or
//! C55 for u1, u3 along x1 and C55 or C33 along x3, tau the transverse
//! weight of the window's nodes). The equations of motion are
//! `rho l0^2 w_i a_i = -dE/du_i`:
//!
//! - **Energy stable by construction.** The stiffness K = d^2E/du^2 is
//!   symmetric; it is positive semi-definite because each node's term is
//!   the material's positive definite form and the stabiliser a sum of
//!   squares. Its null space is the rigid motions only: a field with all
//!   (s+1)-th differences zero is a polynomial of degree s along every
//!   line, on which the derivatives are exact, so zero strains leave u1
//!   constant along rows, u3 along columns, and g13 = 0 then a rigid
//!   rotation. The symplectic Euler step conserves the discrete energy
//!   (its leapfrog form), whatever the boundaries.
//! - **Free surfaces and crack faces** are natural boundaries: the SBP
//!   property turns `-dE/du` into the divergence of the stress plus a
//!   penalty on the traction at the end of every line, which vanishes for
//!   the traction-free solution.
//! - **Accuracy.** In the interior the derivatives are central of order
//!   2s; the stabiliser's weight cancels the leading dispersion error of
//!   `D^T D` along each axis (`sbp::stabiliser`), so the diagonal terms
//!   are of order 2s + 2 and the mixed ones of order 2s. Boundary closures
//!   are of order s (order s + 1 or more overall, measured by the tests and
//!   the report).
//!
//! In the interior the operator is one fixed stencil of index offsets
//! (`Stencil`); the particles within s + 1 of an end of a line of their
//! neighbourhood (faces, crack, twins) get rows of their own (`Rows`).

use super::kernels::{classes, stencil_at, Coefficients};
use super::layout::Layout;
use super::sbp::{closure_rows, stabiliser, Closure, LineOperator};
use std::collections::HashMap;

/// The stiffness moduli [Pa] and density [kg/m^3].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Material {
    pub rho: f64,
    pub c11: f64,
    pub c13: f64,
    pub c33: f64,
    pub c55: f64,
}

/// A block of acceleration coefficients [1/s^2]: a1 += b[0] u1 + b[1] u3,
/// a3 += b[2] u1 + b[3] u3.
pub type Block = [f64; 4];

/// The interior stencil: index offsets and their blocks, split into the
/// centre, the offsets along the axes (only b[0], b[3] nonzero) and the
/// others (only b[1], b[2]). The interior operator is even (its blocks at
/// o and -o are equal: products of two odd central differences), so each
/// pair is one entry, applied to the sum u(i + o) + u(i - o): a quarter of
/// the arithmetic.
#[derive(Debug, Clone, PartialEq)]
pub struct Stencil {
    /// (b11, b33) at the particle itself.
    pub centre: (f64, f64),
    /// (offset o > 0, b11, b33) along the axes, for o and -o.
    pub axes: Vec<(isize, f64, f64)>,
    /// (offset o > 0, b13, b31) off the axes, for o and -o.
    pub mixed: Vec<(isize, f64, f64)>,
    /// (dx, dz, block) of every entry, for the symbol.
    pub entries: Vec<(i32, i32, Block)>,
    /// The mixed entries as a product of two central differences (see
    /// [`Cross`]), which the sweep applies.
    pub cross: Cross,
    /// Particles per lattice row (the index offset of one row).
    pub nx: usize,
}

/// The interior's mixed terms factored: b13(dx, dz) = g13 f(dx) f(dz) and
/// b31 likewise, f odd with f(k) = e[k - 1] for k = 1..s (e[0] = 1). In
/// the interior every mixed block is a product of a derivative along x1
/// and one along x3 at a node of weight 1 (C13 Dx^T Dz + C55 Dz^T Dx, and
/// central differences commute), so the factors reproduce the assembled
/// entries to round-off (checked when the stencil is built). Applied as
/// t(j) = sum_k e_k (u(j + k nx) - u(j - k nx)) along the block's row and
/// g sum_k e_k (t(i + k) - t(i - k)): 4s loads and 2s products per
/// component instead of the 2s^2 pairs' 4s^2 and 2s^2.
#[derive(Debug, Clone, PartialEq)]
pub struct Cross {
    pub g13: f64,
    pub g31: f64,
    pub e: Vec<f64>,
}

impl Cross {
    /// The factors of the mixed entries `entries` ((dx, dz, block)), if
    /// they are a product to 1e-12 of their largest (s = 2, 3 or 4: the
    /// sweep's [`cross`] is compiled for those).
    fn new(entries: &[(i32, i32, Block)], s: usize) -> Result<Cross, String> {
        let at = |dx: i32, dz: i32| {
            entries
                .iter()
                .find(|e| e.0 == dx && e.1 == dz)
                .map(|e| e.2)
                .unwrap_or_default()
        };
        if !(2..=4).contains(&s) {
            return Err(format!(
                "interior stencil of half-order {s}: the sweep takes s = 2, 3 or 4"
            ));
        }
        let g = at(1, 1);
        let (g13, g31) = (g[1], g[2]);
        if g13 == 0.0 || g31 == 0.0 {
            return Err("interior stencil: no mixed entry at (1, 1)".into());
        }
        let e: Vec<f64> = (1..=s as i32).map(|k| at(k, 1)[1] / g13).collect();
        let f = |k: i32| match k {
            0 => 0.0,
            k if k > 0 => e.get(k as usize - 1).copied().unwrap_or(0.0),
            k => -e.get((-k) as usize - 1).copied().unwrap_or(0.0),
        };
        let scale = entries
            .iter()
            .fold(0.0f64, |a, e| a.max(e.2[1].abs()).max(e.2[2].abs()));
        for &(dx, dz, b) in entries {
            let (p13, p31) = (g13 * f(dx) * f(dz), g31 * f(dx) * f(dz));
            if (b[1] - p13).abs() > 1e-12 * scale || (b[2] - p31).abs() > 1e-12 * scale {
                return Err(format!(
                    "interior stencil: the mixed entry at ({dx}, {dz}) is not a product of central differences: {b:?}"
                ));
            }
        }
        Ok(Cross { g13, g31, e })
    }
}

/// Rows of their own: particle `irregular[k]` has the entries
/// `col[start[k]..start[k + 1]]`, `block[..]`.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Rows {
    pub irregular: Vec<u32>,
    pub start: Vec<u32>,
    pub col: Vec<u32>,
    pub block: Vec<Block>,
}

/// The rows of their own grouped by equal coefficients at equal index
/// offsets: along a flat face, and along a crack's twins, every particle
/// at the same distance from it has the same row, so runs of them sweep
/// like the interior (the particles near corners and crack tips make
/// classes of their own).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Classes {
    /// Each class's entries: (index offset, block), in the rows' order.
    pub stencils: Vec<Vec<(isize, Block)>>,
    /// Runs (a, b, class, k): particles a..b, consecutive in one lattice
    /// row or among the twins, are rows k.. of `Rows::irregular`.
    pub runs: Vec<(usize, usize, u32, usize)>,
    /// Column runs (i, rows, class): particles i, i + nx, .., one above
    /// the other, of one class. Near the left and right faces each
    /// particle of a row has a class of its own (its distance from the
    /// face), so these particles sweep in blocks up a column rather than
    /// one at a time along the row. Every particle of a row of its own is
    /// in exactly one run or column run.
    pub columns: Vec<(usize, usize, u32)>,
}

/// The operator of formulation 3 on a layout.
#[derive(Debug, Clone)]
pub struct HighOrder {
    /// The order of the central differences is 2s.
    pub s: usize,
    pub layout: Layout,
    pub material: Material,
    pub l0: f64,
    /// The SBP operator of each line.
    ops: Vec<LineOperator>,
    /// The quadrature weight w_i = Hx Hz of each particle (its mass is
    /// rho l0^2 w_i).
    pub weight: Vec<f64>,
    pub stencil: Option<Stencil>,
    /// Runs [a, b) of consecutive particles of one row on the stencil.
    pub runs: Vec<(usize, usize)>,
    pub rows: Rows,
    pub classes: Classes,
    /// The most lattice rows any particle's row reaches (a twin counted on
    /// the row it doubles): a row whose neighbourhood this far is at rest
    /// stays at rest for a step.
    pub row_reach: usize,
    /// The sweep's coefficients in double precision (the interior
    /// stencil's and the classes') and rounded to single precision.
    pub double: Coefficients<f64>,
    pub single: Coefficients<f32>,
}

impl HighOrder {
    /// The operator of order 2s on `layout` (lattice rows of `layout.nx`
    /// particles), spacing l0 [m].
    pub fn new(layout: Layout, material: Material, l0: f64, s: usize) -> Result<Self, String> {
        let closures = (1..=s).map(Closure::new).collect::<Result<Vec<_>, _>>()?;
        let ops: Vec<LineOperator> = layout
            .lines
            .iter()
            .map(|l| LineOperator::new(l.members.len(), s, l.periodic, &closures))
            .collect();
        let n = layout.len();
        let weight: Vec<f64> = (0..n)
            .map(|i| {
                let [(lx, px), (lz, pz)] = layout.own[i];
                ops[lx as usize].h[px as usize] * ops[lz as usize].h[pz as usize]
            })
            .collect();
        let mut op = HighOrder {
            s,
            layout,
            material,
            l0,
            ops,
            weight,
            stencil: None,
            runs: Vec::new(),
            rows: Rows::default(),
            classes: Classes::default(),
            row_reach: 0,
            double: Coefficients::of(None, &Classes::default()),
            single: Coefficients::of(None, &Classes::default()),
        };
        let regular = op.regular();
        let scale = -1.0 / (material.rho * l0 * l0);
        let (nx, lattice) = (op.layout.nx, op.layout.nx * op.layout.nz);
        if let Some(i0) = (0..lattice).find(|&i| regular[i]) {
            let mut axes = Vec::new();
            let mut mixed = Vec::new();
            let mut entries = Vec::new();
            let mut centre = (0.0, 0.0);
            let row = op.assemble_row(i0);
            let at = |off: isize| {
                row.iter()
                    .find(|e| e.0 as isize - i0 as isize == off)
                    .map(|e| e.1.map(|v| v * scale))
            };
            for &(j, k) in &row {
                let off = j as isize - i0 as isize;
                let b = k.map(|v| v * scale);
                let (dx, dz) = (
                    (j as usize % nx) as i32 - (i0 % nx) as i32,
                    (j as usize / nx) as i32 - (i0 / nx) as i32,
                );
                entries.push((dx, dz, b));
                if off == 0 {
                    centre = (b[0], b[3]);
                    continue;
                }
                if off < 0 {
                    continue;
                }
                // The pair's mean: the two differ by round-off only.
                let m = at(-off).ok_or_else(|| format!("interior stencil: no entry at -{off}"))?;
                let pair = [0, 1, 2, 3].map(|c| 0.5 * (b[c] + m[c]));
                let scale = b.iter().fold(0.0f64, |a, v| a.max(v.abs()));
                if (0..4).any(|c| (b[c] - m[c]).abs() > 1e-12 * scale) {
                    return Err(format!(
                        "interior stencil not even at offset {off}: {b:?} vs {m:?}"
                    ));
                }
                if dx == 0 || dz == 0 {
                    axes.push((off, pair[0], pair[3]));
                } else {
                    mixed.push((off, pair[1], pair[2]));
                }
            }
            let cross = Cross::new(&entries, s)?;
            op.stencil = Some(Stencil {
                centre,
                axes,
                mixed,
                entries,
                cross,
                nx,
            });
        }
        let mut rows = Rows::default();
        rows.start.push(0);
        for i in 0..n {
            if regular.get(i).copied().unwrap_or(false) {
                match op.runs.last_mut() {
                    Some(r) if r.1 == i && i % nx > 0 => r.1 = i + 1,
                    _ => op.runs.push((i, i + 1)),
                }
                continue;
            }
            rows.irregular.push(i as u32);
            let s = scale / op.weight[i];
            for (j, k) in op.assemble_row(i) {
                rows.col.push(j);
                rows.block.push(k.map(|v| v * s));
            }
            rows.start.push(rows.col.len() as u32);
        }
        let row_of = |j: usize| op.layout.site(j) / nx;
        let mut reach = op.stencil.as_ref().map_or(0, |st| {
            st.entries
                .iter()
                .map(|e| e.1.unsigned_abs() as usize)
                .max()
                .unwrap_or(0)
        });
        for (k, &i) in rows.irregular.iter().enumerate() {
            let (s, e) = (rows.start[k] as usize, rows.start[k + 1] as usize);
            for &j in &rows.col[s..e] {
                reach = reach.max(row_of(i as usize).abs_diff(row_of(j as usize)));
            }
        }
        op.row_reach = reach;
        rigid_translations_are_free(op.stencil.as_ref(), &rows)?;
        op.classes = classes(&rows, nx, lattice);
        op.rows = rows;
        op.double = Coefficients::of(op.stencil.as_ref(), &op.classes);
        op.single = Coefficients::of(op.stencil.as_ref(), &op.classes);
        Ok(op)
    }

    /// Number of particles.
    pub fn len(&self) -> usize {
        self.weight.len()
    }

    pub fn is_empty(&self) -> bool {
        self.weight.is_empty()
    }

    /// Row p of line l's derivative as (particle, coefficient) in units
    /// of 1 / l0 (the energy's factor l0^2 cancels them).
    fn d_row(&self, l: u32, p: u32) -> impl Iterator<Item = (u32, f64)> + '_ {
        let line = &self.layout.lines[l as usize];
        self.ops[l as usize]
            .row(p as usize)
            .map(move |(q, c)| (line.members[q], c))
    }

    /// The stencils (along x1, along x3) of node n's strains.
    fn node_stencils(&self, n: usize) -> [Vec<(u32, f64)>; 2] {
        let [(lx, px), (lz, pz)] = self.layout.own[n];
        [self.d_row(lx, px).collect(), self.d_row(lz, pz).collect()]
    }

    /// The particles whose rows are the interior stencil: every lattice
    /// particle of the box of half-width s + 1 around them is "plain"
    /// (on a row and a column of the full order, at least max(r, s + 1)
    /// from their ends, on no other line), and they are at least 2s from
    /// the lattice's edges (no wrap within the stencil).
    fn regular(&self) -> Vec<bool> {
        let lay = &self.layout;
        let (nx, nz) = (lay.nx, lay.nz);
        let lattice = nx * nz;
        let margin = closure_rows(self.s).max(self.s + 1);
        let plain: Vec<bool> = (0..lattice)
            .map(|i| {
                lay.memberships(i).len() == 2
                    && lay.own[i].iter().all(|&(l, p)| {
                        let op = &self.ops[l as usize];
                        let len = op.len();
                        op.s == self.s
                            && (op.periodic
                                || (p as usize >= margin && (p as usize) + margin < len))
                    })
            })
            .collect();
        // The stencil reaches 2s: no wrap within it either (a periodic
        // lattice's lines have no ends to keep it off the seam).
        let (b, e) = (self.s + 1, 2 * self.s);
        (0..lattice)
            .map(|i| {
                let (ix, iz) = (i % nx, i / nx);
                ix >= e
                    && iz >= e
                    && ix + e < nx
                    && iz + e < nz
                    && (iz - b..=iz + b).all(|z| (ix - b..=ix + b).all(|x| plain[z * nx + x]))
            })
            .collect()
    }

    /// Row i of the stiffness K = d^2 E / du^2 [Pa]: (particle, block
    /// [K11, K13, K31, K33]) sorted by particle.
    pub fn assemble_row(&self, i: usize) -> Vec<(u32, Block)> {
        let m = &self.material;
        let lay = &self.layout;
        let mut acc: HashMap<u32, Block> = HashMap::new();
        // Nodes whose strains involve u_i: owners of the lines i is on,
        // near it.
        let reach = closure_rows(self.s) + self.s;
        let mut nodes: Vec<u32> = Vec::new();
        for &(l, p) in lay.memberships(i) {
            let line = &lay.lines[l as usize];
            let len = line.members.len() as isize;
            let p = p as isize;
            for d in -(reach as isize)..=reach as isize {
                let q = if line.periodic {
                    (p + d).rem_euclid(len)
                } else if p + d < 0 || p + d >= len {
                    continue;
                } else {
                    p + d
                };
                if line.owned[q as usize] {
                    nodes.push(line.members[q as usize]);
                }
            }
        }
        nodes.sort_unstable();
        nodes.dedup();
        for &n in &nodes {
            let [xs, zs] = self.node_stencils(n as usize);
            let coef = |st: &[(u32, f64)]| {
                st.iter()
                    .filter(|e| e.0 as usize == i)
                    .map(|e| e.1)
                    .sum::<f64>()
            };
            let (xi, zi) = (coef(&xs), coef(&zs));
            if xi == 0.0 && zi == 0.0 {
                continue;
            }
            let w = self.weight[n as usize];
            for &(j, xj) in &xs {
                let k = acc.entry(j).or_default();
                k[0] += w * m.c11 * xi * xj;
                k[1] += w * m.c55 * zi * xj;
                k[2] += w * m.c13 * zi * xj;
                k[3] += w * m.c55 * xi * xj;
            }
            for &(j, zj) in &zs {
                let k = acc.entry(j).or_default();
                k[0] += w * m.c55 * zi * zj;
                k[1] += w * m.c13 * xi * zj;
                k[2] += w * m.c55 * xi * zj;
                k[3] += w * m.c33 * zi * zj;
            }
        }
        // The stabiliser: windows of s + 1 differences through i on each
        // of its lines (on an upper line only the windows with a twin).
        for &(l, p) in lay.memberships(i) {
            let line = &lay.lines[l as usize];
            let op = &self.ops[l as usize];
            if op.s == 0 {
                continue;
            }
            let q = op.s + 1;
            let len = line.members.len();
            if len < q + 1 {
                continue;
            }
            let alpha = stabiliser(op.s);
            let binom: Vec<f64> = (0..=q)
                .map(|k| {
                    let c = (1..=k).fold(1.0, |c, t| c * (q + 1 - t) as f64 / t as f64);
                    if (q - k).is_multiple_of(2) {
                        c
                    } else {
                        -c
                    }
                })
                .collect();
            let (c1, c3) = if line.dir == 0 {
                (m.c11, m.c55)
            } else {
                (m.c55, m.c33)
            };
            let p = p as usize;
            let starts: Vec<usize> = if line.periodic {
                (0..=q).map(|k| (p + len - k) % len).collect()
            } else {
                (p.saturating_sub(q)..=p.min(len - 1 - q)).collect()
            };
            for a in starts {
                let win: Vec<u32> = (0..=q).map(|k| line.members[(a + k) % len]).collect();
                if !(0..=q).any(|k| line.owned[(a + k) % len]) {
                    continue;
                }
                // The transverse weight: the other direction's H.
                let other = 1 - line.dir;
                let tau = win
                    .iter()
                    .map(|&w| {
                        let (lo, po) = lay.own[w as usize][other];
                        self.ops[lo as usize].h[po as usize]
                    })
                    .sum::<f64>()
                    / (q + 1) as f64;
                let ki = (p + len - a) % len;
                for (k, &j) in win.iter().enumerate() {
                    let c = alpha * tau * binom[ki] * binom[k];
                    let e = acc.entry(j).or_default();
                    e[0] += c * c1;
                    e[3] += c * c3;
                }
            }
        }
        let mut row: Vec<(u32, Block)> = acc.into_iter().collect();
        row.sort_unstable_by_key(|e| e.0);
        row
    }

    /// a = -(rho l0^2 w)^-1 K u for every particle (one thread; the
    /// reference the sweeps are tested against).
    pub fn apply(&self, u1: &[f64], u3: &[f64], a1: &mut [f64], a3: &mut [f64]) {
        if let Some(st) = &self.double.interior {
            for &(a, b) in &self.runs {
                for i in a..b {
                    (a1[i], a3[i]) = stencil_at(st, i, u1, u3);
                }
            }
        }
        for k in 0..self.rows.irregular.len() {
            let i = self.rows.irregular[k] as usize;
            (a1[i], a3[i]) = self.row_at(k, u1, u3);
        }
    }

    /// The acceleration of irregular particle number k (of
    /// `rows.irregular`).
    #[inline]
    pub fn row_at(&self, k: usize, u1: &[f64], u3: &[f64]) -> (f64, f64) {
        let r = &self.rows;
        let (s, e) = (r.start[k] as usize, r.start[k + 1] as usize);
        let (mut x, mut z) = (0.0, 0.0);
        for (&j, b) in r.col[s..e].iter().zip(&r.block[s..e]) {
            let j = j as usize;
            x += b[0] * u1[j] + b[1] * u3[j];
            z += b[2] * u1[j] + b[3] * u3[j];
        }
        (x, z)
    }

    /// The symbol of the interior stencil for a mode exp(i k.x), k in
    /// units of 1 / l0: a = -D(k) u_hat, D = [D11, D13, D33] [1/s^2].
    pub fn symbol(&self, kx: f64, kz: f64) -> Option<[f64; 3]> {
        let st = self.stencil.as_ref()?;
        let mut d = [0.0; 3];
        for &(dx, dz, b) in &st.entries {
            let c = (kx * dx as f64 + kz * dz as f64).cos();
            d[0] -= b[0] * c;
            d[1] -= b[1] * c;
            d[2] -= b[3] * c;
        }
        Some(d)
    }
}

impl HighOrder {
    /// The largest eigenvalue of the interior symbol over the Brillouin
    /// zone [1/s^2] (0 without a stencil).
    pub fn symbol_max(&self) -> f64 {
        if self.stencil.is_none() {
            return 0.0;
        }
        crate::engine::exact::symbol_max(|kx, kz| self.symbol(kx, kz).unwrap_or_default())
    }
}

/// The single-precision sweep applies every row to differences u(j) -
/// u(i) (the particle's own coefficient implied,
/// [`super::kernels::Precision::DIFFERENCES`]): that is the operator when
/// each row's blocks sum to zero, i.e. a rigid translation has no force.
/// Checked to 1e-10 of each row's largest block (the rows are exact to
/// round-off).
fn rigid_translations_are_free(stencil: Option<&Stencil>, rows: &Rows) -> Result<(), String> {
    let check = |what: String, blocks: &mut dyn Iterator<Item = Block>| {
        let (mut sum, mut big) = ([0.0f64; 4], 0.0f64);
        for b in blocks {
            for c in 0..4 {
                sum[c] += b[c];
                big = big.max(b[c].abs());
            }
        }
        match sum.iter().all(|x| x.abs() <= 1e-10 * big) {
            true => Ok(()),
            false => Err(format!(
                "{what}: its blocks sum to {sum:?}, not zero: a rigid translation would have a force"
            )),
        }
    };
    if let Some(st) = stencil {
        check(
            "interior stencil".into(),
            &mut st.entries.iter().map(|e| e.2),
        )?;
    }
    for k in 0..rows.irregular.len() {
        let (s, e) = (rows.start[k] as usize, rows.start[k + 1] as usize);
        check(
            format!("the row of particle {}", rows.irregular[k]),
            &mut rows.block[s..e].iter().copied(),
        )?;
    }
    Ok(())
}

#[cfg(test)]
mod tests;
