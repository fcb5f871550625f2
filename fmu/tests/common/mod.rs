//! What the tool's integration tests share: the MpsCrack library they
//! package.

use std::ffi::OsString;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

/// The newest of target/<profile>/deps/libmpscrack.so (the cdylib `cargo
/// test -p fmu` builds along with the rlib) and target/<profile>/
/// libmpscrack.so (what `cargo build` uplifts), found from this test binary
/// in target/<profile>/deps/; built with `cargo build -p mpscrack --lib`
/// if there is neither.
pub fn cdylib() -> &'static Path {
    static LIB: OnceLock<PathBuf> = OnceLock::new();
    LIB.get_or_init(|| {
        let exe = std::env::current_exe().expect("current_exe");
        let deps = exe.parent().expect("target/<profile>/deps/<test>");
        let profile = deps.parent().expect("target/<profile>/deps");
        let name = format!(
            "{}mpscrack{}",
            std::env::consts::DLL_PREFIX,
            std::env::consts::DLL_SUFFIX
        );
        let newest = || {
            let modified = |p: &PathBuf| std::fs::metadata(p).and_then(|m| m.modified()).ok();
            [deps.join(&name), profile.join(&name)]
                .into_iter()
                .filter(|p| p.is_file())
                .max_by_key(modified)
        };
        if let Some(lib) = newest() {
            return lib;
        }
        let target = profile.parent().expect("target/<profile>");
        let cargo = std::env::var_os("CARGO").unwrap_or_else(|| OsString::from(env!("CARGO")));
        let mut cmd = Command::new(&cargo);
        cmd.args(["build", "-p", "mpscrack", "--lib", "--manifest-path"])
            .arg(fmu::package::workspace_root().join("Cargo.toml"))
            .arg("--target-dir")
            .arg(target);
        match profile.file_name().and_then(|p| p.to_str()) {
            Some("debug") => {}
            Some("release") => {
                cmd.arg("--release");
            }
            Some(other) => {
                cmd.args(["--profile", other]);
            }
            None => panic!("no profile directory in {}", profile.display()),
        }
        eprintln!("no {name} next to the test binary; running {cmd:?}");
        let status = cmd.status().expect("running cargo");
        assert!(status.success(), "{cmd:?}: {status}");
        newest().unwrap_or_else(|| panic!("cargo built no {name} in {}", profile.display()))
    })
}
