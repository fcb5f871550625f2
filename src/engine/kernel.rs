//! The MPS weight function and the particle number density n0.

/// The MPS weight w(r) = r_e / r - 1 for 0 < r < r_e, else 0.
#[inline]
pub fn weight(r: f64, re: f64) -> f64 {
    if r > 0.0 && r < re {
        re / r - 1.0
    } else {
        0.0
    }
}

/// Integer lattice offsets (dx, dz) of the neighbours of a particle on a
/// square lattice: 0 < |(dx, dz)| < r_e / l0, in a fixed order (row by row,
/// dz then dx ascending) so every sum over neighbours is deterministic.
pub fn lattice_offsets(radius: f64) -> Vec<(i32, i32)> {
    let m = radius.ceil() as i32;
    let mut out = Vec::new();
    for dz in -m..=m {
        for dx in -m..=m {
            let r2 = (dx * dx + dz * dz) as f64;
            if r2 > 0.0 && r2.sqrt() < radius {
                out.push((dx, dz));
            }
        }
    }
    out
}

/// n0: the sum of w over an interior particle's neighbours on the initial
/// lattice (the normalisation of eq. 1-3).
pub fn n0(radius: f64, l0: f64) -> f64 {
    lattice_offsets(radius)
        .iter()
        .map(|&(dx, dz)| weight(l0 * ((dx * dx + dz * dz) as f64).sqrt(), radius * l0))
        .sum()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn twelve_neighbours_at_2_1() {
        // r_e = 2.1 l0 reaches the 4 nearest, the 4 diagonal and the 4
        // second-nearest along the axes; (2, 1) at sqrt(5) = 2.236 is out.
        let o = lattice_offsets(2.1);
        assert_eq!(o.len(), 12);
        // n0 = 4 (2.1 - 1) + 4 (2.1 / sqrt 2 - 1) + 4 (2.1 / 2 - 1)
        let expect = 4.0 * 1.1 + 4.0 * (2.1 / 2f64.sqrt() - 1.0) + 4.0 * 0.05;
        assert!((n0(2.1, 1e-3) - expect).abs() < 1e-12);
        assert_eq!(weight(2.1, 2.1), 0.0);
    }
}
