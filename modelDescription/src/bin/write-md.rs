//! Writes modelDescription.xml (and, on request, the documentation) from the
//! interface definition.
//!
//! ```text
//! write-md [XML_PATH | -] [--html PATH] [--markdown PATH] [--readme PATH]
//! ```
//!
//! Without XML_PATH it rewrites the committed copies,
//! modelDescription/modelDescription.xml and transducer/modelDescription.xml
//! (Transducer.fmu's); `-` writes MpsCrack's XML to standard output. `--html` writes documentation/index.html, `--markdown` the
//! variable table, `--readme` refreshes the variable table inside a README
//! (between its markers).
#![forbid(unsafe_code)]

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

fn write(path: &Path, text: &str) -> Result<(), String> {
    std::fs::write(path, text).map_err(|e| format!("{}: {e}", path.display()))?;
    eprintln!("wrote {}", path.display());
    Ok(())
}

fn run() -> Result<(), String> {
    let mut xml_path: Option<String> = None;
    let mut html: Option<PathBuf> = None;
    let mut markdown: Option<PathBuf> = None;
    let mut readme: Option<PathBuf> = None;
    let mut args = std::env::args().skip(1);
    while let Some(arg) = args.next() {
        let mut value = |flag: &str| args.next().ok_or(format!("{flag} needs a path"));
        match arg.as_str() {
            "--html" => html = Some(value("--html")?.into()),
            "--markdown" => markdown = Some(value("--markdown")?.into()),
            "--readme" => readme = Some(value("--readme")?.into()),
            "-h" | "--help" => {
                eprintln!("usage: write-md [XML_PATH | -] [--html PATH] [--markdown PATH] [--readme PATH]");
                return Ok(());
            }
            _ if xml_path.is_none() => xml_path = Some(arg),
            _ => return Err(format!("unexpected argument {arg}")),
        }
    }

    let xml = model_description::model_description_xml();
    match xml_path.as_deref() {
        Some("-") => std::io::stdout()
            .write_all(xml.as_bytes())
            .map_err(|e| e.to_string())?,
        other => {
            let path = other.map(PathBuf::from).unwrap_or_else(|| {
                PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("modelDescription.xml")
            });
            write(&path, &xml)?;
            eprintln!("guid {}", model_description::guid());
            if other.is_none() {
                let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
                    .join("../transducer/modelDescription.xml");
                write(
                    &path,
                    &model_description::transducer::model_description_xml(),
                )?;
                eprintln!("guid {}", model_description::transducer::guid());
            }
        }
    }
    if let Some(path) = html {
        write(&path, &model_description::documentation_html())?;
    }
    if let Some(path) = markdown {
        write(&path, &model_description::variables_markdown())?;
    }
    if let Some(path) = readme {
        let text =
            std::fs::read_to_string(&path).map_err(|e| format!("{}: {e}", path.display()))?;
        let new = model_description::docs::readme_with_variables(&text)
            .ok_or(format!("{} has no variable-table markers", path.display()))?;
        write(&path, &new)?;
    }
    Ok(())
}

fn main() -> ExitCode {
    match run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("write-md: {e}");
            ExitCode::FAILURE
        }
    }
}
