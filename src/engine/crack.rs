//! The crack: a straight segment that cuts the MPS interactions crossing it,
//! its face particles S+ / S-, and the contact pairs of eq. (9).
//!
//! **Placement.** A horizontal crack (angle 0 or +-pi) is moved to the nearest line
//! midway between two particle rows, so its faces S+ and S- are the rows just
//! above and below it and start at the distance l0 the paper assumes (the
//! shift is at most l0 / 2 and is reported). An inclined crack is used as
//! given; a particle exactly on its line counts as on the S+ side.
//!
//! **Cut rule.** An interaction i-j is cut when the segment between the two
//! initial positions crosses the closed crack segment.
//!
//! **Faces.** A particle is on a face when it lost an interaction with a
//! nearest or diagonal neighbour ([`FACE_BOND`]).
//!
//! **Contact pairing.** Each face particle is paired with the nearest
//! particle of the opposite face among those it lost an interaction with
//! (for a horizontal crack: the particle directly across, at distance l0);
//! the pair list is the union of these choices, each pair once. Pairing
//! across the shortest cut interaction is what eq. (9) describes (rest
//! length l0, force along r_ij) and keeps one spring per facing couple, so
//! the contact stiffness per unit crack length does not depend on how many
//! diagonal interactions the cut removed. Each pair's rest length is its
//! initial distance.

use super::kernel::lattice_offsets;
use super::lattice::Lattice;
use super::scene::{FieldError, Formulation, Scene};

/// The crack segment and its orientation.
#[derive(Debug, Clone, PartialEq)]
pub struct CrackLine {
    /// Centre as used (after snapping) [m].
    pub centre: [f64; 2],
    /// Unit tangent (along the crack).
    pub tangent: [f64; 2],
    /// Unit normal, pointing to the S+ side.
    pub normal: [f64; 2],
    /// Length [m].
    pub length: f64,
}

impl CrackLine {
    /// The crack of centre (x1, x3), length and angle on this lattice.
    pub fn new(lattice: &Lattice, x1: f64, x3: f64, length: f64, angle: f64) -> Self {
        let mut centre = [x1, x3];
        // Horizontal (0 or +-pi, the same line): exactly along x1, between rows.
        let horizontal = angle == 0.0 || angle.abs() == std::f64::consts::PI;
        if horizontal {
            let l0 = lattice.l0;
            centre[1] = ((x3 / l0).floor() + 0.5) * l0;
        }
        let tangent = if horizontal {
            [angle.cos().signum(), 0.0]
        } else {
            [angle.cos(), angle.sin()]
        };
        CrackLine {
            centre,
            tangent,
            normal: [-tangent[1], tangent[0]],
            length,
        }
    }

    /// Signed distance of a point from the crack line (positive on S+).
    #[inline]
    pub fn side(&self, p: [f64; 2]) -> f64 {
        (p[0] - self.centre[0]) * self.normal[0] + (p[1] - self.centre[1]) * self.normal[1]
    }

    fn plus(&self, p: [f64; 2]) -> bool {
        self.side(p) >= 0.0
    }

    /// Whether the segment a-b crosses the closed crack segment.
    pub fn cuts(&self, a: [f64; 2], b: [f64; 2]) -> bool {
        if self.plus(a) == self.plus(b) {
            return false;
        }
        let (sa, sb) = (self.side(a), self.side(b));
        let t = if sa == sb { 0.0 } else { sa / (sa - sb) };
        let x = [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])];
        let along =
            (x[0] - self.centre[0]) * self.tangent[0] + (x[1] - self.centre[1]) * self.tangent[1];
        along.abs() <= self.length / 2.0 * (1.0 + 1e-12) + 1e-12 * self.length
    }
}

/// The interactions (i, j), i < j, that each crack line cuts among the
/// lattice `offsets` (the neighbour lists' offsets, in their order), per
/// line in particle order then offset order (the order the neighbour lists
/// meet them). Only the particles within the offsets' reach of a line are
/// visited: every cut interaction has both ends there.
pub fn cut_interactions(
    lattice: &Lattice,
    lines: &[CrackLine],
    offsets: &[(i32, i32)],
) -> Vec<Vec<(u32, u32)>> {
    let l0 = lattice.l0;
    let reach = offsets
        .iter()
        .map(|&(dx, dz)| dx.abs().max(dz.abs()))
        .max()
        .unwrap_or(0) as f64
        + 1.0;
    lines
        .iter()
        .map(|line| {
            let h = line.length / 2.0;
            let ends = [
                [
                    line.centre[0] - h * line.tangent[0],
                    line.centre[1] - h * line.tangent[1],
                ],
                [
                    line.centre[0] + h * line.tangent[0],
                    line.centre[1] + h * line.tangent[1],
                ],
            ];
            let span = |k: usize, n: usize| {
                let lo = (ends[0][k].min(ends[1][k]) / l0 - reach).floor().max(0.0);
                let hi = (ends[0][k].max(ends[1][k]) / l0 + reach)
                    .ceil()
                    .min(n as f64 - 1.0);
                (lo as usize, hi.max(lo) as usize)
            };
            let ((x0, x1), (z0, z1)) = (span(0, lattice.nx), span(1, lattice.nz));
            let mut cut = Vec::new();
            for iz in z0..=z1.min(lattice.nz.saturating_sub(1)) {
                for ix in x0..=x1.min(lattice.nx.saturating_sub(1)) {
                    let i = iz * lattice.nx + ix;
                    let pi = lattice.position(i);
                    for &(dx, dz) in offsets {
                        let Some(j) = lattice.index(ix as i64 + dx as i64, iz as i64 + dz as i64)
                        else {
                            continue;
                        };
                        let pj = [pi[0] + dx as f64 * l0, pi[1] + dz as f64 * l0];
                        if i < j && line.cuts(pi, pj) {
                            cut.push((i as u32, j as u32));
                        }
                    }
                }
            }
            cut
        })
        .collect()
}

/// The contact pairs of a scene's enabled cracks on `lattice` (the length
/// of a state's friction anchors), from the lattice and the crack lines
/// alone: no operator is built.
pub fn pair_count(s: &Scene, lattice: &Lattice) -> Result<usize, FieldError> {
    if s.solver.formulation == Formulation::HighOrder {
        // One pair per twin.
        let (nx, nz) = (lattice.nx, lattice.nz);
        return Ok(crate::engine::high_order::particle_count(s, nx, nz, lattice.l0)? - nx * nz);
    }
    let lines = crack_lines(s, lattice);
    let cut = cut_interactions(lattice, &lines, &lattice_offsets(s.mesh.radius));
    let faces = crack_faces(lattice, lines, &cut);
    Ok(CrackFaces::merge(faces).map_or(0, |f| f.pairs.len()))
}

/// The lines of the scene's enabled cracks on `lattice`, in order.
pub fn crack_lines(s: &Scene, lattice: &Lattice) -> Vec<CrackLine> {
    s.enabled_cracks()
        .iter()
        .map(|c| CrackLine::new(lattice, c.x1, c.x3, c.length, c.angle))
        .collect()
}

/// Each crack's faces and contact pairs from its line and its cut
/// interactions ([`cut_interactions`]), their contact laws not yet set.
pub fn crack_faces(
    lattice: &Lattice,
    lines: Vec<CrackLine>,
    cut: &[Vec<(u32, u32)>],
) -> Vec<CrackFaces> {
    lines
        .into_iter()
        .zip(cut)
        .map(|(line, cut)| CrackFaces::new(line, lattice, cut))
        .collect()
}

/// Only interactions up to this length (in l0) define the faces: the
/// nearest and diagonal neighbours. A particle whose only cut interaction is
/// a longer one (two rows away) is not on a face.
pub const FACE_BOND: f64 = 1.5;

/// A contact pair of eq. (9): particle `i` on S+, `j` on S-.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactPair {
    pub i: u32,
    pub j: u32,
    /// Unit vector from i to j on the initial lattice.
    pub n: [f64; 2],
    /// Rest length |r0_j - r0_i| [m].
    pub rest: f64,
    /// Initial gap s [m] of the pair's contact law: it pushes when delta + s
    /// < 0 (delta = |r_ij| - rest); s > 0 an open gap, s < 0 faces pressed
    /// together by a closure pressure (see `solver`); 0 for the paper's.
    pub offset: f64,
    /// The pair's contact spring per unit mass, k / m [1/s^2] (eq. 9: k' /
    /// dt^2, scaled for an inclined crack; see `solver`).
    pub gain: f64,
    /// Coulomb friction coefficient [1] of the pair's crack.
    pub mu: f64,
}

/// Faces and contact pairs of a crack on a lattice.
#[derive(Debug, Clone, PartialEq)]
pub struct CrackFaces {
    pub line: CrackLine,
    /// Face particles on the S+ side.
    pub plus: Vec<u32>,
    /// Face particles on the S- side.
    pub minus: Vec<u32>,
    pub pairs: Vec<ContactPair>,
}

impl CrackFaces {
    /// The faces of several cracks as one: the first's line, the union of
    /// the face particles, every pair once (a pair two cracks share keeps
    /// the first crack's law).
    pub fn merge(mut all: Vec<CrackFaces>) -> Option<CrackFaces> {
        let mut first = if all.is_empty() {
            return None;
        } else {
            all.remove(0)
        };
        for f in all {
            first.plus.extend(f.plus);
            first.minus.extend(f.minus);
            for p in f.pairs {
                if !first.pairs.iter().any(|q| (q.i, q.j) == (p.i, p.j)) {
                    first.pairs.push(p);
                }
            }
        }
        first.plus.sort_unstable();
        first.plus.dedup();
        first.minus.sort_unstable();
        first.minus.dedup();
        Some(first)
    }

    /// Identify the faces and pairs from the list of cut interactions
    /// (each undirected interaction once).
    pub fn new(line: CrackLine, lattice: &Lattice, cut: &[(u32, u32)]) -> Self {
        let n = lattice.len();
        let mut best: Vec<Option<(f64, u32)>> = vec![None; n];
        let mut consider = |from: u32, to: u32, d: f64| {
            let slot = &mut best[from as usize];
            match *slot {
                Some((bd, bj)) if bd < d || (bd == d && bj < to) => {}
                _ => *slot = Some((d, to)),
            }
        };
        for &(a, b) in cut {
            let (pa, pb) = (lattice.position(a as usize), lattice.position(b as usize));
            let d = ((pa[0] - pb[0]).powi(2) + (pa[1] - pb[1]).powi(2)).sqrt();
            if d > FACE_BOND * lattice.l0 {
                continue;
            }
            consider(a, b, d);
            consider(b, a, d);
        }
        let mut plus = Vec::new();
        let mut minus = Vec::new();
        let mut pairs: Vec<(u32, u32)> = Vec::new();
        for (k, slot) in best.iter().enumerate() {
            if let Some((_, j)) = *slot {
                let k = k as u32;
                if line.plus(lattice.position(k as usize)) {
                    plus.push(k);
                    pairs.push((k, j));
                } else {
                    minus.push(k);
                    pairs.push((j, k));
                }
            }
        }
        pairs.sort_unstable();
        pairs.dedup();
        let pairs = pairs
            .into_iter()
            .map(|(i, j)| {
                let (pi, pj) = (lattice.position(i as usize), lattice.position(j as usize));
                let d = [pj[0] - pi[0], pj[1] - pi[1]];
                let rest = (d[0] * d[0] + d[1] * d[1]).sqrt();
                ContactPair {
                    i,
                    j,
                    n: [d[0] / rest, d[1] / rest],
                    rest,
                    offset: 0.0,
                    gain: 0.0,
                    mu: 0.0,
                }
            })
            .collect();
        CrackFaces {
            line,
            plus,
            minus,
            pairs,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The interactions cut, from the particles near each line only, are
    /// those of a scan of every particle: horizontal, inclined, steep,
    /// touching a face, on a periodic strip.
    #[test]
    fn cut_interactions_near_the_lines_are_those_of_every_particle() {
        for periodic in [[false, false], [true, false]] {
            let lat = Lattice::with_periodicity(0.02, 0.015, 0.5e-3, periodic);
            let lines = [
                CrackLine::new(&lat, 0.01, 0.0075, 0.004, 0.0),
                CrackLine::new(&lat, 0.006, 0.005, 0.003, 0.5),
                CrackLine::new(&lat, 0.014, 0.009, 0.005, 1.3),
                CrackLine::new(&lat, 0.0005, 0.012, 0.004, -0.2),
            ];
            for radius in [2.1, 3.1] {
                let offs = super::super::kernel::lattice_offsets(radius);
                let near = cut_interactions(&lat, &lines, &offs);
                for (line, near) in lines.iter().zip(&near) {
                    let mut all = Vec::new();
                    for i in 0..lat.len() {
                        let [ix, iz] = [(i % lat.nx) as i64, (i / lat.nx) as i64];
                        let pi = lat.position(i);
                        for &(dx, dz) in &offs {
                            let Some(j) = lat.index(ix + dx as i64, iz + dz as i64) else {
                                continue;
                            };
                            let pj = [pi[0] + dx as f64 * lat.l0, pi[1] + dz as f64 * lat.l0];
                            if i < j && line.cuts(pi, pj) {
                                all.push((i as u32, j as u32));
                            }
                        }
                    }
                    assert!(!all.is_empty());
                    assert_eq!(near, &all, "{line:?} radius {radius} periodic {periodic:?}");
                }
            }
        }
    }

    #[test]
    fn horizontal_crack_sits_between_rows_and_pairs_face_to_face() {
        let lat = Lattice::new(0.01, 0.01, 1e-3);
        let line = CrackLine::new(&lat, 0.005, 0.005, 0.002, 0.0);
        assert!((line.centre[1] - 0.0055).abs() < 1e-15);
        let mut cut = Vec::new();
        let offs = super::super::kernel::lattice_offsets(2.1);
        for i in 0..lat.len() {
            let [ix, iz] = [(i % lat.nx) as i64, (i / lat.nx) as i64];
            for &(dx, dz) in &offs {
                if let Some(j) = lat.index(ix + dx as i64, iz + dz as i64) {
                    if i < j && line.cuts(lat.position(i), lat.position(j)) {
                        cut.push((i as u32, j as u32));
                    }
                }
            }
        }
        let faces = CrackFaces::new(line, &lat, &cut);
        // Columns 4, 5, 6 (x = 4, 5, 6 mm) are inside the closed segment
        // [4, 6] mm: three facing pairs, each straight down at distance l0.
        assert_eq!(faces.pairs.len(), 3);
        for p in &faces.pairs {
            assert!((p.rest - 1e-3).abs() < 1e-15);
            assert_eq!(p.n, [0.0, -1.0]);
        }
        assert_eq!(faces.plus.len(), faces.minus.len());
        // The same line at angle pi: the same pairs, faces swapped.
        let line = CrackLine::new(&lat, 0.005, 0.005, 0.002, std::f64::consts::PI);
        assert!((line.centre[1] - 0.0055).abs() < 1e-15);
        let flipped = CrackFaces::new(line, &lat, &cut);
        assert_eq!(flipped.pairs.len(), 3);
        assert_eq!(flipped.plus, faces.minus);
    }
}
