//! `fmu header`: src/fmi2/MpsCrack.h from src/fmi2/mod.rs with cbindgen.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};

use crate::package::workspace_root;

/// The committed header, relative to the workspace root.
pub const HEADER: &str = "src/fmi2/MpsCrack.h";
/// The Rust file declaring the exported functions.
pub const SOURCE: &str = "src/fmi2/mod.rs";
/// The cbindgen configuration at the workspace root.
pub const CONFIG: &str = "cbindgen.toml";

/// Generates the header text for the workspace at `root`.
pub fn generate(root: &Path) -> Result<String> {
    let config = cbindgen::Config::from_file(root.join(CONFIG))
        .map_err(|e| anyhow::anyhow!("reading {}: {e}", root.join(CONFIG).display()))?;
    let bindings = cbindgen::Builder::new()
        .with_config(config)
        .with_src(root.join(SOURCE))
        .generate()
        .with_context(|| format!("cbindgen on {}", root.join(SOURCE).display()))?;
    let mut out = Vec::new();
    bindings.write(&mut out);
    Ok(String::from_utf8(out).expect("cbindgen writes UTF-8"))
}

/// The first line where `a` and `b` differ (1-based), with both lines.
pub fn first_difference(a: &str, b: &str) -> Option<(usize, String, String)> {
    let (mut la, mut lb) = (a.lines(), b.lines());
    for n in 1.. {
        match (la.next(), lb.next()) {
            (None, None) => return None,
            (x, y) if x == y => continue,
            (x, y) => {
                let show = |l: Option<&str>| l.map_or("<end of file>".into(), |l| l.to_string());
                return Some((n, show(x), show(y)));
            }
        }
    }
    unreachable!()
}

/// `fmu header [--check]`: Ok(true) when the committed header is current
/// (or was written).
pub fn header(check: bool) -> Result<bool> {
    let root = workspace_root();
    let text = generate(&root)?;
    let path: PathBuf = root.join(HEADER);
    if check {
        let committed = std::fs::read_to_string(&path).unwrap_or_default();
        return Ok(match first_difference(&committed, &text) {
            None if committed == text => {
                println!("{} is up to date", path.display());
                true
            }
            diff => {
                let (n, old, new) = diff.unwrap_or((0, "<line ending>".into(), String::new()));
                eprintln!(
                    "{} is out of date (first difference at line {n}:\n  committed: {old}\n  generated: {new})\n\
                     run `cargo run -p fmu -- header` and commit the result",
                    path.display()
                );
                false
            }
        });
    }
    std::fs::write(&path, &text).with_context(|| format!("writing {}", path.display()))?;
    println!("wrote {}", path.display());
    Ok(true)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn differences_are_located() {
        assert_eq!(first_difference("a\nb\n", "a\nb\n"), None);
        assert_eq!(
            first_difference("a\nb\n", "a\nc\n"),
            Some((2, "b".into(), "c".into()))
        );
        assert_eq!(
            first_difference("a\n", "a\nb\n"),
            Some((2, "<end of file>".into(), "b".into()))
        );
    }

    /// The committed header is what cbindgen generates now.
    #[test]
    fn committed_header_is_current() {
        let root = workspace_root();
        let committed = std::fs::read_to_string(root.join(HEADER)).unwrap();
        assert!(
            committed == generate(&root).unwrap(),
            "{HEADER} is out of date: run `cargo run -p fmu -- header`"
        );
    }
}
