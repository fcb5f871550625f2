//! Anisotropy: strongly anisotropic, isotropic and barely positive
//! definite stiffnesses, and the ones formulation 1 cannot carry.

use super::*;

// ---------------------------------------------------------------------------
// Anisotropy
// ---------------------------------------------------------------------------

/// Goal: strongly anisotropic, isotropic and barely positive definite
/// stiffnesses run stably; the ones formulation 1 cannot carry are refused
/// naming the field.
/// Setup: the paper's scene at l0 = 1 mm with the crack, 40 us (the wave
/// reaches the crack at ~20 us and the bottom at ~33 us).
/// Reference: formulation 1 needs C11 - 2 C55 >= 0, C33 - 2 C55 >= 0 and
/// (C11 - 2 C55)(C33 - 2 C55) >= C13^2 (else material.C55), and a positive
/// definite stiffness C13^2 < C11 C33 (else material.C13). The first
/// implies the second for C55 > 0, so a C13 just below sqrt(C11 C33) is
/// possible only with C55 -> 0: with C55 = 1e-3 C33 the closest is
/// C13 = 0.99888 sqrt(C11 C33) (used here); with the paper's C55 it is
/// 0.353 sqrt(C11 C33).
/// Tolerance: no blow-up; max |u| within (0.1, 5) A (measured 0.56-2.9 A);
/// the energy after the burst within 2e-3 of its first value (measured
/// within 2.8e-4; the penalty contact's bounded error).
#[test]
fn anisotropic_materials() {
    let cases: Vec<(&str, f64, f64, f64, f64)> = vec![
        // name, C11, C13, C33, C55 [GPa]
        ("C11/C33 = 50", 755.0, 8.0, 15.1, 6.5),
        ("C33/C11 = 50", 15.1, 8.0, 755.0, 6.5),
        ("C11 = C33", 125.5, 8.0, 125.5, 6.5),
        (
            "isotropic (formulation 1 at equality)",
            21.0,
            8.0,
            21.0,
            6.5,
        ),
        ("C13 < 0", 125.5, -8.0, 15.1, 6.5),
        ("barely positive definite", 125.5, f64::NAN, 15.1, 0.0151),
    ];
    for (name, c11, c13, c33, c55) in cases {
        let mut s = paper_1mm();
        let m = &mut s.material;
        m.C11 = c11 * 1e9;
        m.C33 = c33 * 1e9;
        m.C55 = c55 * 1e9;
        m.C13 = if c13.is_nan() {
            ((m.C11 - 2.0 * m.C55) * (m.C33 - 2.0 * m.C55)).sqrt() * (1.0 - 1e-12)
        } else {
            c13 * 1e9
        };
        let pd = m.C13 / (m.C11 * m.C33).sqrt();
        let st = measure(&s, 40e-6, 0.5e-6).unwrap_or_else(|e| panic!("{name}: {e}"));
        let a = s.drive.amplitude;
        println!(
            "{name}: C13 / sqrt(C11 C33) = {pd:.5}; max |u| = {:.2} A, drift [{:+.2e}, {:+.2e}]",
            st.max_u / a,
            st.drift.0,
            st.drift.1
        );
        assert!(st.max_u > 0.1 * a && st.max_u < 5.0 * a, "{name}: {st:?}");
        assert!(st.drift.0 > -2e-3 && st.drift.1 < 2e-3, "{name}: {st:?}");
    }
    // Just past formulation 1's condition: refused naming C55.
    let mut s = paper_1mm();
    s.material.C11 = 21e9;
    s.material.C33 = 21e9;
    s.material.C13 = 8e9 * (1.0 + 1e-9);
    assert_refused(&s, "material.C55", &["eq. (6) needs"]);
    let mut s = paper_1mm();
    s.material.C55 = 8e9;
    assert_refused(&s, "material.C55", &["C33 - 2 C55 >= 0"]);
    // Not positive definite: refused naming C13.
    let mut s = paper_1mm();
    s.material.C13 = 1.01 * (s.material.C11 * s.material.C33).sqrt();
    assert_refused(&s, "material.C13", &["not positive definite"]);
}
