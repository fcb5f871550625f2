//! `fmu header`: src/fmi2/MpsCrack.h with cbindgen, from the one list of
//! the exports, the `export_fmi2!` macro of fmi-export that src/fmi2/mod.rs
//! invokes for MpsCrack. cbindgen reads source text and does not expand
//! macros, so it is given the macro's body with `$crate` and `$model`
//! written out.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};

use crate::package::workspace_root;

/// The committed header, relative to the workspace root.
pub const HEADER: &str = "src/fmi2/MpsCrack.h";
/// The Rust file exporting the functions (it invokes [`INVOCATION`]).
pub const SOURCE: &str = "src/fmi2/mod.rs";
/// How [`SOURCE`] exports them.
pub const INVOCATION: &str = "fmi_export::export_fmi2!(MpsCrack);";
/// The file defining the `export_fmi2!` macro.
pub const MACRO: &str = "fmi-export/src/lib.rs";
/// The cbindgen configuration at the workspace root.
pub const CONFIG: &str = "cbindgen.toml";

/// The body of `macro_rules! export_fmi2` in `text` (its one arm), with
/// `$crate::` and `$model` written out for MpsCrack: the 34 functions as
/// they are compiled into MpsCrack.so.
pub fn expand_exports(text: &str) -> Result<String> {
    let arm = "($model:ty) => {";
    let start = text
        .find("macro_rules! export_fmi2")
        .and_then(|i| text[i..].find(arm).map(|j| i + j + arm.len()))
        .context("no `macro_rules! export_fmi2` with a `($model:ty) => {` arm")?;
    let mut depth = 1;
    let end = text[start..]
        .char_indices()
        .find_map(|(k, c)| {
            match c {
                '{' => depth += 1,
                '}' => depth -= 1,
                _ => {}
            }
            (depth == 0).then_some(start + k)
        })
        .context("the arm of export_fmi2 is not closed")?;
    Ok(text[start..end]
        .replace("$crate::", "fmi_export::")
        .replace("$model", "MpsCrack"))
}

/// Generates the header text for the workspace at `root`.
pub fn generate(root: &Path) -> Result<String> {
    let read = |rel: &str| {
        std::fs::read_to_string(root.join(rel))
            .with_context(|| format!("reading {}", root.join(rel).display()))
    };
    if !read(SOURCE)?.contains(INVOCATION) {
        anyhow::bail!("{SOURCE} does not export through `{INVOCATION}`");
    }
    let exports = tempfile::Builder::new()
        .prefix("mpscrack-exports-")
        .suffix(".rs")
        .tempfile()
        .context("creating a temporary file")?;
    std::fs::write(exports.path(), expand_exports(&read(MACRO)?)?)
        .with_context(|| format!("writing {}", exports.path().display()))?;
    let config = cbindgen::Config::from_file(root.join(CONFIG))
        .map_err(|e| anyhow::anyhow!("reading {}: {e}", root.join(CONFIG).display()))?;
    let bindings = cbindgen::Builder::new()
        .with_config(config)
        .with_src(exports.path())
        .generate()
        .with_context(|| format!("cbindgen on export_fmi2! of {MACRO}"))?;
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
    fn the_exports_are_the_macros_34() {
        let root = workspace_root();
        let text = std::fs::read_to_string(root.join(MACRO)).unwrap();
        let body = expand_exports(&text).unwrap();
        assert!(!body.contains('$'), "every macro variable written out");
        assert_eq!(body.matches("#[no_mangle]").count(), 34);
        for f in fmi_import::FMI2_FUNCTIONS {
            assert!(body.contains(&format!(" fn {f}(")), "{f}");
        }
        assert!(body.contains("fmi_export::shim::fmi2_do_step::<MpsCrack>("));
    }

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
