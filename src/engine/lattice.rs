//! The particle lattice: a square grid of spacing l0 filling the body.
//!
//! Particle `i = iz * nx + ix` sits at (ix l0, iz l0); row iz = 0 is the
//! bottom face x3 = 0, row nz - 1 the top face x3 = height (the drive).

/// A square particle lattice.
#[derive(Debug, Clone, PartialEq)]
pub struct Lattice {
    /// Particles along x1.
    pub nx: usize,
    /// Particles along x3.
    pub nz: usize,
    /// Spacing l0 [m].
    pub l0: f64,
    /// Periodic along x1 / x3 (neighbour indices wrap).
    pub periodic: [bool; 2],
}

impl Lattice {
    /// The lattice for a width x height body: nx = round(width / l0) + 1
    /// particles across (both faces carry particles).
    pub fn new(width: f64, height: f64, l0: f64) -> Self {
        Lattice::with_periodicity(width, height, l0, [false, false])
    }

    /// As [`Lattice::new`]; along a periodic direction the period is the
    /// side length and holds round(side / l0) particles.
    pub fn with_periodicity(width: f64, height: f64, l0: f64, periodic: [bool; 2]) -> Self {
        let [nx, nz] = Lattice::counts(width, height, l0, periodic);
        Lattice {
            nx: nx as usize,
            nz: nz as usize,
            l0,
            periodic,
        }
    }

    /// The particles along x1 and x3 of [`Lattice::with_periodicity`], in
    /// f64 (for checking a size before it is built: nothing overflows).
    pub fn counts(width: f64, height: f64, l0: f64, periodic: [bool; 2]) -> [f64; 2] {
        let count = |side: f64, p: bool| (side / l0).round() + if p { 0.0 } else { 1.0 };
        [count(width, periodic[0]), count(height, periodic[1])]
    }

    pub fn len(&self) -> usize {
        self.nx * self.nz
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Initial position of particle i [m].
    #[inline]
    pub fn position(&self, i: usize) -> [f64; 2] {
        [
            (i % self.nx) as f64 * self.l0,
            (i / self.nx) as f64 * self.l0,
        ]
    }

    /// All initial positions.
    pub fn positions(&self) -> Vec<[f64; 2]> {
        (0..self.len()).map(|i| self.position(i)).collect()
    }

    /// Index of the particle at column ix, row iz (wrapped along periodic
    /// directions), if it exists.
    #[inline]
    pub fn index(&self, ix: i64, iz: i64) -> Option<usize> {
        let wrap = |i: i64, n: usize, p: bool| {
            if p {
                Some(i.rem_euclid(n as i64) as usize)
            } else if i >= 0 && (i as usize) < n {
                Some(i as usize)
            } else {
                None
            }
        };
        Some(wrap(iz, self.nz, self.periodic[1])? * self.nx + wrap(ix, self.nx, self.periodic[0])?)
    }
}
