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
}

impl Lattice {
    /// The lattice for a width x height body: nx = round(width / l0) + 1.
    pub fn new(width: f64, height: f64, l0: f64) -> Self {
        Lattice {
            nx: (width / l0).round() as usize + 1,
            nz: (height / l0).round() as usize + 1,
            l0,
        }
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
        [(i % self.nx) as f64 * self.l0, (i / self.nx) as f64 * self.l0]
    }

    /// All initial positions.
    pub fn positions(&self) -> Vec<[f64; 2]> {
        (0..self.len()).map(|i| self.position(i)).collect()
    }

    /// Index of the particle at column ix, row iz, if it exists.
    #[inline]
    pub fn index(&self, ix: i64, iz: i64) -> Option<usize> {
        if ix >= 0 && iz >= 0 && (ix as usize) < self.nx && (iz as usize) < self.nz {
            Some(iz as usize * self.nx + ix as usize)
        } else {
            None
        }
    }
}
