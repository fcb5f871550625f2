//! The committed modelDescription/modelDescription.xml must be exactly what
//! the interface definition renders: it is what reviewers read and what
//! tools outside cargo pick up.

use std::path::PathBuf;

#[test]
fn committed_model_description_is_in_sync() {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("modelDescription.xml");
    let expected = model_description::model_description_xml();
    if std::env::var_os("UPDATE_MD").is_some_and(|v| v == "1") {
        std::fs::write(&path, &expected).expect("rewrite modelDescription.xml");
        return;
    }
    let committed = std::fs::read_to_string(&path).unwrap_or_default();
    if committed != expected {
        let first_diff = committed
            .lines()
            .zip(expected.lines())
            .position(|(a, b)| a != b)
            .map_or_else(
                || "one file is a prefix of the other".to_string(),
                |i| {
                    format!(
                        "first difference at line {}:\n  committed: {}\n  generated: {}",
                        i + 1,
                        committed.lines().nth(i).unwrap_or(""),
                        expected.lines().nth(i).unwrap_or("")
                    )
                },
            );
        panic!(
            "{} is out of date with the interface definition ({first_diff}).\n\
             Regenerate it with `cargo run -p model-description --bin write-md` \
             (or run this test with UPDATE_MD=1) and commit the result.",
            path.display()
        );
    }
}
