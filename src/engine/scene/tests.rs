//! The scene's own checks: defaults, validation messages, placement.

use super::*;

#[test]
fn paper_scene_is_valid() {
    let w = Scene::paper().validate().unwrap();
    assert!(w.is_empty(), "{w:?}");
}

#[test]
fn get_set_round_trip_every_parameter() {
    let s = Scene::paper();
    for &name in PARAMETER_NAMES {
        let v = s.get(name).unwrap();
        let mut t = s.clone();
        t.set(name, v.clone()).unwrap();
        assert_eq!(t, s, "{name}");
    }
    assert!(s.get("material.C12").is_none());
}

#[test]
fn validation_names_each_bad_field() {
    let mut s = Scene::paper();
    s.material.density = -1.0;
    s.material.C13 = 50e9;
    s.probe.x3 = -0.01;
    s.crack.length = 1e-5;
    let e = s.validate().unwrap_err();
    let fields: Vec<_> = e.0.iter().map(|f| f.field).collect();
    assert!(fields.contains(&"material.density"), "{e}");
    assert!(fields.contains(&"material.C13"), "{e}");
    let mut s = Scene::paper();
    s.probe.x3 = -0.01;
    s.crack.length = 1e-5;
    let e = s.validate().unwrap_err();
    let fields: Vec<_> = e.0.iter().map(|f| f.field).collect();
    assert_eq!(fields, vec!["probe.x3"], "{e}");
    s.probe.x3 = 0.2;
    let e = s.validate().unwrap_err();
    let fields: Vec<_> = e.0.iter().map(|f| f.field).collect();
    assert_eq!(fields, vec!["probe.x3", "crack.length"], "{e}");
    let mut s = Scene::paper();
    s.material.C55 = f64::NAN;
    let e = s.validate().unwrap_err();
    assert_eq!(e.0[0].field, "material.C55");
    assert!(e.to_string().contains("not a finite number"));
}

#[test]
fn a_horizontal_crack_must_snap_inside_the_body() {
    // On the top face x3 = height the nearest midline is above the top
    // row (no interaction cut); just below the bottom face likewise.
    for x3 in [0.1, -1e-13] {
        let mut s = Scene::paper();
        s.mesh.spacing = 1e-3;
        s.crack.x3 = x3;
        let e = s.validate().unwrap_err();
        assert_eq!(e.0[0].field, "crack.x3", "{e}");
        assert!(e.to_string().contains("allowed range [0, 0.1) m"), "{e}");
    }
    // The bottom face itself and just below the top face snap inside.
    for x3 in [0.0, 0.0999] {
        let mut s = Scene::paper();
        s.mesh.spacing = 1e-3;
        s.crack.x3 = x3;
        assert!(s.validate().is_ok(), "{x3}");
    }
}

#[test]
fn coarse_spacing_gives_advice() {
    let mut s = Scene::paper();
    s.mesh.spacing = 1.0e-3;
    let w = s.validate().unwrap();
    assert!(w[0].contains("particles per wavelength"), "{w:?}");
}

#[test]
fn scene_files_merge_over_the_paper() {
    let s = Scene::from_str("[material]\nC11 = 100e9\n[crack]\nenabled = false\n", true).unwrap();
    assert_eq!(s.material.C11, 100e9);
    assert!(!s.crack.enabled);
    assert_eq!(s.probe2, Scene::paper().probe2);
    let s = Scene::from_str(r#"{"mesh": {"spacing": 5e-4}}"#, false).unwrap();
    assert_eq!(s.mesh.spacing, 5e-4);
    let e = Scene::from_str("[material]\nC12 = 1\n", true).unwrap_err();
    assert!(e.contains("C12"), "{e}");
}
