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

use super::lattice::Lattice;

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
