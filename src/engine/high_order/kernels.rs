//! The sweep's kernels of formulation 3: the interior stencil's
//! accelerations in blocks of W particles ([`stencil_block`], its mixed
//! terms factored), and the rows of their own grouped into classes of
//! equal coefficients ([`classes`]) swept in runs along rows
//! ([`ClassRuns`]) and up columns ([`ColumnRuns`]), each the sums of
//! [`HighOrder::row_at`](super::HighOrder::row_at) in its order (the same bits). They are
//! `#[inline(always)]` for [`crate::simd::dispatch`]; the walks over runs
//! are written out in each kernel rather than shared through a helper
//! taking a closure, whose body would be compiled without the dispatch's
//! target features.

use super::operator::{Block, Classes, Rows, Stencil};
use super::HighOrder;
use crate::engine::stencil::Real;
use std::collections::HashMap;

/// The interior stencil as the sweep applies it, in its precision T: the
/// centre, the pairs along the axes and the factored mixed terms of
/// [`Stencil`] (see [`super::operator::Cross`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Interior<T> {
    /// (b11, b33) at the particle itself.
    pub centre: (T, T),
    /// (offset o > 0, b11, b33) along the axes, for o and -o.
    pub axes: Vec<(isize, T, T)>,
    /// The mixed terms' factors g13, g31 and e[k - 1] = f(k).
    pub g13: T,
    pub g31: T,
    pub e: Vec<T>,
    /// Particles per lattice row.
    pub nx: usize,
}

/// The coefficients of formulation 3's sweep in precision T, rounded once
/// from the operator's f64 ones (for f64 they are those): the interior
/// stencil and each class's blocks ([`Classes::stencils`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Coefficients<T> {
    pub interior: Option<Interior<T>>,
    pub classes: Vec<Vec<(isize, [T; 4])>>,
}

impl<T: Real> Coefficients<T> {
    pub(super) fn of(stencil: Option<&Stencil>, classes: &Classes) -> Self {
        let r = T::of;
        Coefficients {
            interior: stencil.map(|st| Interior {
                centre: (r(st.centre.0), r(st.centre.1)),
                axes: st.axes.iter().map(|&(o, a, b)| (o, r(a), r(b))).collect(),
                g13: r(st.cross.g13),
                g31: r(st.cross.g31),
                e: st.cross.e.iter().map(|&x| r(x)).collect(),
                nx: st.nx,
            }),
            classes: classes
                .stencils
                .iter()
                .map(|c| c.iter().map(|&(o, b)| (o, b.map(r))).collect())
                .collect(),
        }
    }
}

/// The precisions formulation 3 sweeps in: f64, and f32 for
/// `solver.singlePrecision`.
pub trait Precision: Real {
    /// Apply each row to the differences u(j) - u(i) (the particle's own
    /// coefficient implied: a rigid translation has no force, checked when
    /// the operator is built) rather than to u(j) itself. In single
    /// precision the plain sum cancels a large own term against the
    /// neighbours' and the probes' round-off was 50 times formulation 1's
    /// (tests/engine_single.rs, `single_precision_follows_double_precision`
    /// with f32's `DIFFERENCES = false`); the differences, each exact for close
    /// neighbours, bring it to formulation 1's. Double precision keeps the
    /// plain sum (fewer operations; its round-off is far below anything
    /// measured).
    const DIFFERENCES: bool;
    /// The operator's coefficients in this precision.
    fn coefficients(h: &HighOrder) -> &Coefficients<Self>;
}

impl Precision for f64 {
    const DIFFERENCES: bool = false;
    #[inline(always)]
    fn coefficients(h: &HighOrder) -> &Coefficients<f64> {
        &h.double
    }
}

impl Precision for f32 {
    const DIFFERENCES: bool = true;
    #[inline(always)]
    fn coefficients(h: &HighOrder) -> &Coefficients<f32> {
        &h.single
    }
}

/// Group the rows of their own into classes and runs ([`Classes`]).
pub(super) fn classes(rows: &Rows, nx: usize, lattice: usize) -> Classes {
    let mut ids: HashMap<Vec<(isize, [u64; 4])>, u32> = HashMap::new();
    let mut out = Classes::default();
    for (k, &i) in rows.irregular.iter().enumerate() {
        let i = i as usize;
        let (s, e) = (rows.start[k] as usize, rows.start[k + 1] as usize);
        let entries: Vec<(isize, Block)> = rows.col[s..e]
            .iter()
            .zip(&rows.block[s..e])
            .map(|(&j, &b)| (j as isize - i as isize, b))
            .collect();
        let key: Vec<(isize, [u64; 4])> = entries
            .iter()
            .map(|(o, b)| (*o, b.map(f64::to_bits)))
            .collect();
        let next = ids.len() as u32;
        let class = *ids.entry(key).or_insert_with(|| {
            out.stencils.push(entries);
            next
        });
        match out.runs.last_mut() {
            Some(r)
                if r.1 == i
                    && r.2 == class
                    && (i >= lattice || !i.is_multiple_of(nx))
                    && (r.0 >= lattice) == (i >= lattice) =>
            {
                r.1 = i + 1
            }
            _ => out.runs.push((i, i + 1, class, k)),
        }
    }
    // Lattice particles alone in their run go up their column with the
    // particles of their class above them (also alone in theirs).
    let single = |r: &(usize, usize, u32, usize)| r.1 - r.0 == 1 && r.0 < lattice;
    let mut open: HashMap<usize, usize> = HashMap::new();
    let mut columns: Vec<(usize, usize, u32)> = Vec::new();
    for r in out.runs.iter().filter(|r| single(r)) {
        let (i, class) = (r.0, r.2);
        match open.get(&(i % nx)).copied() {
            Some(c) if columns[c].0 + columns[c].1 * nx == i && columns[c].2 == class => {
                columns[c].1 += 1;
            }
            _ => {
                open.insert(i % nx, columns.len());
                columns.push((i, 1, class));
            }
        }
    }
    columns.retain(|c| c.1 > 1);
    let mut in_column = std::collections::HashSet::new();
    for &(i, rows, _) in &columns {
        in_column.extend((0..rows).map(|z| i + z * nx));
    }
    out.runs
        .retain(|r| !(single(r) && in_column.contains(&r.0)));
    columns.sort_unstable();
    out.columns = columns;
    out
}

/// The stencil's acceleration at regular particle i.
#[inline(always)]
pub fn stencil_at(st: &Interior<f64>, i: usize, u1: &[f64], u3: &[f64]) -> (f64, f64) {
    let (x, z) = stencil_block::<f64, 1>(st, i, u1, u3);
    (x[0], z[0])
}

/// The stencil's accelerations at the W regular particles from a (the
/// sweep's block and, at W = 1, [`stencil_at`]: one arithmetic, the same
/// bits). With [`Precision::DIFFERENCES`] the axes' pairs act on
/// u(i + o) - u(i) and u(i - o) - u(i) and the centre is implied (the
/// mixed terms are differences already).
#[inline(always)]
pub fn stencil_block<T: Precision, const W: usize>(
    st: &Interior<T>,
    a: usize,
    u1: &[T],
    u3: &[T],
) -> ([T; W], [T; W]) {
    let (c1, c3) = (&u1[a..a + W], &u3[a..a + W]);
    let (mut x, mut z) = ([T::default(); W], [T::default(); W]);
    if !T::DIFFERENCES {
        for k in 0..W {
            x[k] = st.centre.0 * c1[k];
            z[k] = st.centre.1 * c3[k];
        }
    }
    for &(o, b11, b33) in &st.axes {
        let (hi, lo) = ((a as isize + o) as usize, (a as isize - o) as usize);
        let (p1, p3) = (&u1[hi..hi + W], &u3[hi..hi + W]);
        let (m1, m3) = (&u1[lo..lo + W], &u3[lo..lo + W]);
        for k in 0..W {
            let (s1, s3) = match T::DIFFERENCES {
                true => (
                    (p1[k] - c1[k]) + (m1[k] - c1[k]),
                    (p3[k] - c3[k]) + (m3[k] - c3[k]),
                ),
                false => (p1[k] + m1[k], p3[k] + m3[k]),
            };
            x[k] += b11 * s1;
            z[k] += b33 * s3;
        }
    }
    match st.e.len() {
        2 => cross::<T, W, 2>(st, a, u1, u3, &mut x, &mut z),
        3 => cross::<T, W, 3>(st, a, u1, u3, &mut x, &mut z),
        4 => cross::<T, W, 4>(st, a, u1, u3, &mut x, &mut z),
        s => panic!("interior stencil of half-order {s}: the cross terms take s = 2, 3 or 4"),
    }
    (x, z)
}

/// The mixed terms of W particles from a ([`super::operator::Cross`]),
/// added to x, z.
#[inline(always)]
fn cross<T: Real, const W: usize, const S: usize>(
    c: &Interior<T>,
    a: usize,
    u1: &[T],
    u3: &[T],
    x: &mut [T; W],
    z: &mut [T; W],
) {
    const MAX: usize = 32;
    const { assert!(W + 2 * S <= MAX) };
    let nx = c.nx;
    let e = &c.e[..S];
    // t along the row from a - S: the x3 differences of u3 (for a1) and
    // u1 (for a3).
    let (mut t1, mut t3) = ([T::default(); MAX], [T::default(); MAX]);
    let j0 = a - S;
    for (k, &ek) in e.iter().enumerate() {
        let d = (k + 1) * nx;
        let (p1, m1) = (
            &u1[j0 + d..j0 + d + W + 2 * S],
            &u1[j0 - d..j0 - d + W + 2 * S],
        );
        let (p3, m3) = (
            &u3[j0 + d..j0 + d + W + 2 * S],
            &u3[j0 - d..j0 - d + W + 2 * S],
        );
        for j in 0..W + 2 * S {
            t1[j] += ek * (p1[j] - m1[j]);
            t3[j] += ek * (p3[j] - m3[j]);
        }
    }
    let (mut s1, mut s3) = ([T::default(); W], [T::default(); W]);
    for (k, &ek) in e.iter().enumerate() {
        let (hi, lo) = (S + k + 1, S - k - 1);
        for w in 0..W {
            s1[w] += ek * (t1[hi + w] - t1[lo + w]);
            s3[w] += ek * (t3[hi + w] - t3[lo + w]);
        }
    }
    for w in 0..W {
        x[w] += c.g13 * s3[w];
        z[w] += c.g31 * s1[w];
    }
}

/// The accelerations of the class runs `runs` into a1, a3 (band slices from
/// particle `b0`): per particle the sums of [`HighOrder::row_at`](super::HighOrder::row_at), in its
/// order (the same bits), W particles at a time.
pub struct ClassRuns<'a, 'b, T> {
    /// Each class's blocks in the sweep's precision.
    pub stencils: &'a [Vec<(isize, [T; 4])>],
    pub runs: &'a [(usize, usize, u32, usize)],
    pub u1: &'a [T],
    pub u3: &'a [T],
    pub b0: usize,
    pub out: [&'b mut [T]; 2],
}

impl<T: Precision> crate::simd::Kernel for ClassRuns<'_, '_, T> {
    type Output = ();
    #[inline(always)]
    fn run(self) {
        const W: usize = 8;
        let [a1, a3] = self.out;
        for &(a, b, class, _) in self.runs {
            let st = &self.stencils[class as usize];
            let mut i = a;
            while i < b {
                let o = i - self.b0;
                if i + W <= b {
                    class_block::<T, W>(st, self.u1, self.u3, i, &mut a1[o..], &mut a3[o..]);
                    i += W;
                } else {
                    class_block::<T, 1>(st, self.u1, self.u3, i, &mut a1[o..], &mut a3[o..]);
                    i += 1;
                }
            }
        }
    }
}

/// The accelerations of the column runs within lattice rows [r0, r1) into
/// a1, a3 (band slices from particle `b0`): per particle the sums of
/// [`HighOrder::row_at`](super::HighOrder::row_at), in its order (the same bits), W rows at a time.
pub struct ColumnRuns<'a, 'b, T> {
    /// The column runs ([`Classes::columns`]).
    pub columns: &'a [(usize, usize, u32)],
    /// Each class's blocks in the sweep's precision.
    pub stencils: &'a [Vec<(isize, [T; 4])>],
    pub nx: usize,
    pub rows: (usize, usize),
    pub u1: &'a [T],
    pub u3: &'a [T],
    pub b0: usize,
    pub out: [&'b mut [T]; 2],
}

impl<T: Precision> crate::simd::Kernel for ColumnRuns<'_, '_, T> {
    type Output = ();
    #[inline(always)]
    fn run(self) {
        const W: usize = 4;
        let [a1, a3] = self.out;
        let (nx, (r0, r1)) = (self.nx, self.rows);
        for &(first, rows, class) in self.columns {
            let z0 = first / nx;
            let (lo, hi) = (z0.max(r0), (z0 + rows).min(r1));
            if lo >= hi {
                continue;
            }
            let st = &self.stencils[class as usize];
            let mut i = first + (lo - z0) * nx;
            let mut z = lo;
            while z < hi {
                let o = i - self.b0;
                if z + W <= hi {
                    column_block::<T, W>(st, self.u1, self.u3, i, nx, &mut a1[o..], &mut a3[o..]);
                    z += W;
                    i += W * nx;
                } else {
                    class_block::<T, 1>(st, self.u1, self.u3, i, &mut a1[o..], &mut a3[o..]);
                    z += 1;
                    i += nx;
                }
            }
        }
    }
}

/// W particles a, a + nx, .. of one class (the sums of [`class_block`]).
#[inline(always)]
fn column_block<T: Precision, const W: usize>(
    st: &[(isize, [T; 4])],
    u1: &[T],
    u3: &[T],
    a: usize,
    nx: usize,
    a1: &mut [T],
    a3: &mut [T],
) {
    let (mut x, mut z) = ([T::default(); W], [T::default(); W]);
    let span = (W - 1) * nx + 1;
    let (c1, c3) = (&u1[a..a + span], &u3[a..a + span]);
    for &(o, b) in st {
        let lo = (a as isize + o) as usize;
        let (p1, p3) = (&u1[lo..lo + span], &u3[lo..lo + span]);
        for k in 0..W {
            let (d1, d3) = match T::DIFFERENCES {
                true => (p1[k * nx] - c1[k * nx], p3[k * nx] - c3[k * nx]),
                false => (p1[k * nx], p3[k * nx]),
            };
            x[k] += b[0] * d1 + b[1] * d3;
            z[k] += b[2] * d1 + b[3] * d3;
        }
    }
    let (a1, a3) = (&mut a1[..span], &mut a3[..span]);
    for k in 0..W {
        a1[k * nx] = x[k];
        a3[k * nx] = z[k];
    }
}

/// W particles a.. of one class: the sums of
/// [`HighOrder::row_at`](super::HighOrder::row_at) (with
/// [`Precision::DIFFERENCES`] of the differences u(j) - u(a + k)).
#[inline(always)]
fn class_block<T: Precision, const W: usize>(
    st: &[(isize, [T; 4])],
    u1: &[T],
    u3: &[T],
    a: usize,
    a1: &mut [T],
    a3: &mut [T],
) {
    let (mut x, mut z) = ([T::default(); W], [T::default(); W]);
    let (c1, c3) = (&u1[a..a + W], &u3[a..a + W]);
    for &(o, b) in st {
        let lo = (a as isize + o) as usize;
        let (p1, p3) = (&u1[lo..lo + W], &u3[lo..lo + W]);
        for k in 0..W {
            let (d1, d3) = match T::DIFFERENCES {
                true => (p1[k] - c1[k], p3[k] - c3[k]),
                false => (p1[k], p3[k]),
            };
            x[k] += b[0] * d1 + b[1] * d3;
            z[k] += b[2] * d1 + b[3] * d3;
        }
    }
    a1[..W].copy_from_slice(&x);
    a3[..W].copy_from_slice(&z);
}
