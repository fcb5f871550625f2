//! Writes modelDescription.xml from the interface definition.
//!
//! `cargo run -p model-description --bin write-md` rewrites the committed
//! copy, modelDescription/modelDescription.xml; with a path argument it
//! writes there instead (`-` for standard output).
#![forbid(unsafe_code)]

use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;

fn main() -> ExitCode {
    let xml = model_description::model_description_xml();
    let target = std::env::args_os().nth(1);
    let result = match target.as_deref() {
        Some(dash) if dash == "-" => std::io::stdout().write_all(xml.as_bytes()),
        other => {
            let path = other.map(PathBuf::from).unwrap_or_else(|| {
                PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("modelDescription.xml")
            });
            std::fs::write(&path, &xml).map(|()| {
                eprintln!(
                    "wrote {} (guid {})",
                    path.display(),
                    model_description::guid()
                )
            })
        }
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("write-md: {e}");
            ExitCode::FAILURE
        }
    }
}
