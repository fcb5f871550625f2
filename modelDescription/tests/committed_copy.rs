//! The committed modelDescription/modelDescription.xml must be exactly what
//! the interface definition renders: it is what reviewers read and what
//! tools outside cargo pick up.

use std::path::PathBuf;

#[test]
fn committed_model_description_is_in_sync() {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("modelDescription.xml");
    check_committed(path, model_description::model_description_xml());
}

/// Transducer.fmu's copy, next to its crate.
#[test]
fn committed_transducer_model_description_is_in_sync() {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../transducer/modelDescription.xml");
    check_committed(path, model_description::transducer::model_description_xml());
}

fn check_committed(path: PathBuf, expected: String) {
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

/// The variable table in README.md is the one generated from the interface
/// (written once, in the table).
#[test]
fn readme_variable_table_is_in_sync() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../README.md");
    let text = std::fs::read_to_string(&path).expect("README.md");
    let want = model_description::docs::readme_with_variables(&text)
        .expect("README.md has the variable-table markers");
    assert!(
        text == want,
        "README.md's variable table is stale: run `cargo run -p model-description --bin write-md -- --readme README.md`"
    );
}
