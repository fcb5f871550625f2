//! The operator's assembly against its stencil, symbol and moments.

use super::super::layout::RowCrack;
use super::*;

const CFRP: Material = Material {
    rho: 1560.0,
    c11: 125.5e9,
    c13: 8.0e9,
    c33: 15.1e9,
    c55: 6.5e9,
};

fn cracked(s: usize) -> HighOrder {
    let crack = RowCrack {
        row: 20,
        columns: (14, 25),
    };
    let lay = Layout::new(40, 40, [false, false], &[crack]).unwrap();
    HighOrder::new(lay, CFRP, 1e-3, s).unwrap()
}

/// K symmetric: row i's block at j is the transpose of row j's at i.
#[test]
fn the_stiffness_is_symmetric_with_faces_and_a_crack() {
    for s in [2, 3] {
        let op = cracked(s);
        let rows: Vec<_> = (0..op.len()).map(|i| op.assemble_row(i)).collect();
        let scale = CFRP.c11;
        for (i, row) in rows.iter().enumerate() {
            for &(j, b) in row {
                let back = rows[j as usize]
                    .iter()
                    .find(|e| e.0 as usize == i)
                    .map(|e| e.1)
                    .unwrap_or_default();
                let t = [
                    b[0] - back[0],
                    b[1] - back[2],
                    b[2] - back[1],
                    b[3] - back[3],
                ];
                assert!(
                    t.iter().all(|d| d.abs() < 1e-12 * scale),
                    "s {s} ({i}, {j})"
                );
            }
        }
    }
}

/// The stencil's arithmetic (the cross terms factored) applies the
/// assembled rows of the regular particles to round-off, on a random
/// field.
#[test]
fn the_stencil_applies_the_assembled_rows() {
    for s in [2, 3] {
        let op = cracked(s);
        let st = op.double.interior.as_ref().unwrap();
        let n = op.len();
        let mut seed = 0x2545F4914F6CDD1Du64;
        let mut rnd = || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        let u1: Vec<f64> = (0..n).map(|_| rnd()).collect();
        let u3: Vec<f64> = (0..n).map(|_| rnd()).collect();
        let scale = -1.0 / (CFRP.rho * op.l0 * op.l0);
        let big = CFRP.c11 / CFRP.rho / (op.l0 * op.l0);
        let mut checked = 0;
        for &(a, b) in &op.runs {
            for i in a..b {
                let (mut x, mut z) = (0.0, 0.0);
                for (j, k) in op.assemble_row(i) {
                    let j = j as usize;
                    x += scale * (k[0] * u1[j] + k[1] * u3[j]);
                    z += scale * (k[2] * u1[j] + k[3] * u3[j]);
                }
                let (sx, sz) = stencil_at(st, i, &u1, &u3);
                assert!(
                    (sx - x).abs() < 1e-12 * big,
                    "s {s} particle {i}: {sx} vs {x}"
                );
                assert!(
                    (sz - z).abs() < 1e-12 * big,
                    "s {s} particle {i}: {sz} vs {z}"
                );
                checked += 1;
            }
        }
        assert!(checked > 10, "s {s}: {checked} regular particles");
    }
}

/// The explicit rows of the regular particles are the stencil (its
/// pairs' means: to round-off).
#[test]
fn the_stencil_is_the_interior_row() {
    let op = cracked(3);
    let st = op.stencil.as_ref().unwrap();
    let scale = -1.0 / (CFRP.rho * op.l0 * op.l0);
    let big = CFRP.c11 / CFRP.rho / (op.l0 * op.l0);
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-13 * big;
    let mut checked = 0;
    for &(a, b) in &op.runs {
        for i in a..b {
            let row = op.assemble_row(i);
            assert_eq!(
                row.len(),
                1 + 2 * (st.axes.len() + st.mixed.len()),
                "particle {i}"
            );
            for (j, k) in row {
                let off = j as isize - i as isize;
                let b = k.map(|v| v * scale);
                let ok = if off == 0 {
                    close(b[0], st.centre.0) && close(b[3], st.centre.1) && b[1] == 0.0
                } else {
                    st.axes.iter().any(|e| {
                        e.0 == off.abs() && close(e.1, b[0]) && close(e.2, b[3]) && b[1] == 0.0
                    }) || st.mixed.iter().any(|e| {
                        e.0 == off.abs() && close(e.1, b[1]) && close(e.2, b[2]) && b[0] == 0.0
                    })
                };
                assert!(ok, "particle {i} offset {off}");
            }
            checked += 1;
        }
    }
    assert!(checked > 0);
}

/// Rigid motions have no energy; quadratic fields give the exact
/// divergence of the stress in the interior (a = div sigma / rho).
#[test]
fn rigid_motions_are_free_and_quadratics_exact_inside() {
    let op = cracked(3);
    let n = op.len();
    let lay = &op.layout;
    let pos = |i: usize| {
        let site = lay.site(i);
        (
            (site % lay.nx) as f64 * op.l0,
            (site / lay.nx) as f64 * op.l0,
        )
    };
    let (mut a1, mut a3) = (vec![0.0; n], vec![0.0; n]);
    // Translation plus rotation.
    let u1: Vec<f64> = (0..n).map(|i| 1e-6 + 1e-3 * pos(i).1).collect();
    let u3: Vec<f64> = (0..n).map(|i| -2e-6 - 1e-3 * pos(i).0).collect();
    op.apply(&u1, &u3, &mut a1, &mut a3);
    let amax = a1.iter().chain(&a3).fold(0.0f64, |m, a| m.max(a.abs()));
    // Against the scale of one strain unit's acceleration C11 / rho / l0.
    assert!(amax < 1e-9 * CFRP.c11 / CFRP.rho / op.l0, "{amax}");
    // u1 = x z, u3 = x^2: div sigma = (C13 + C55) * 1 + ..., exactly:
    // rho a1 = C11 u1,11 + C55 u1,33 + (C13 + C55) u3,13 = 0
    // rho a3 = C55 u3,11 + C33 u3,33 + (C13 + C55) u1,13
    //        = 2 C55 + C13 + C55.
    let u1: Vec<f64> = (0..n).map(|i| pos(i).0 * pos(i).1).collect();
    let u3: Vec<f64> = (0..n).map(|i| pos(i).0.powi(2)).collect();
    op.apply(&u1, &u3, &mut a1, &mut a3);
    let want3 = (3.0 * CFRP.c55 + CFRP.c13) / CFRP.rho;
    for &(a, b) in &op.runs {
        for i in a..b {
            assert!(a1[i].abs() < 1e-6 * want3, "{i}: {}", a1[i]);
            assert!((a3[i] - want3).abs() < 1e-6 * want3, "{i}: {}", a3[i]);
        }
    }
}

/// Positive semi-definite: u.Ku >= 0 for random fields, and the
/// checkerboard has energy.
#[test]
fn random_fields_and_the_checkerboard_have_positive_energy() {
    let op = cracked(3);
    let n = op.len();
    let mut seed = 12345u64;
    let mut rnd = || {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    };
    let (mut a1, mut a3) = (vec![0.0; n], vec![0.0; n]);
    let energy = |u1: &[f64], u3: &[f64], a1: &[f64], a3: &[f64]| -> f64 {
        (0..n)
            .map(|i| -op.weight[i] * (u1[i] * a1[i] + u3[i] * a3[i]))
            .sum()
    };
    for _ in 0..20 {
        let u1: Vec<f64> = (0..n).map(|_| rnd()).collect();
        let u3: Vec<f64> = (0..n).map(|_| rnd()).collect();
        op.apply(&u1, &u3, &mut a1, &mut a3);
        assert!(energy(&u1, &u3, &a1, &a3) > 0.0);
    }
    let lay = &op.layout;
    let check: Vec<f64> = (0..n)
        .map(|i| {
            let s = lay.site(i);
            if (s % lay.nx + s / lay.nx).is_multiple_of(2) {
                1.0
            } else {
                -1.0
            }
        })
        .collect();
    let zero = vec![0.0; n];
    op.apply(&check, &zero, &mut a1, &mut a3);
    let e = energy(&check, &zero, &a1, &a3) / n as f64;
    // Per particle, against C55 / rho / l0^2 (the softest modulus).
    assert!(e > 1.0 * CFRP.c55 / CFRP.rho / op.l0 / op.l0, "{e}");
}

/// The interior symbol against the exact one, k = 2 pi / 10 (ten
/// particles per wavelength): the phase speed error along x1, x3 and
/// at 45 degrees.
#[test]
fn ten_particles_per_wavelength_along_the_axes_and_diagonal() {
    let op = cracked(3);
    let k = 2.0 * std::f64::consts::PI / 10.0;
    for (kx, kz) in [(k, 0.0), (0.0, k), (k / 2f64.sqrt(), k / 2f64.sqrt())] {
        let [d11, d13, d33] = op.symbol(kx, kz).unwrap();
        let m = &CFRP;
        let l2 = op.l0 * op.l0;
        let e11 = (m.c11 * kx * kx + m.c55 * kz * kz) / m.rho / l2;
        let e13 = (m.c13 + m.c55) * kx * kz / m.rho / l2;
        let e33 = (m.c55 * kx * kx + m.c33 * kz * kz) / m.rho / l2;
        let eig = |a: f64, b: f64, d: f64| {
            let h = ((a - d) / 2.0).hypot(b);
            [(a + d) / 2.0 - h, (a + d) / 2.0 + h]
        };
        let num = eig(d11, d13, d33);
        let ex = eig(e11, e13, e33);
        for w in 0..2 {
            let err = (num[w] / ex[w]).sqrt() - 1.0;
            assert!(err.abs() < 1e-3, "k ({kx:.3}, {kz:.3}) wave {w}: {err:.2e}");
        }
    }
}
