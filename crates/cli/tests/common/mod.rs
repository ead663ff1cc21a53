//! What the CLI's end-to-end tests share: running the `limp` binary and reading its output.
#![allow(dead_code, reason = "each test binary uses a part of this module")]

use std::process::{Command, Output};

/// Runs `limp` with `args` and waits for it.
pub fn limp(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_limp"))
        .args(args)
        .output()
        .unwrap()
}

/// Runs `limp` with `args`: its exit code, stdout and stderr.
pub fn limp_text(args: &[&str]) -> (i32, String, String) {
    let out = limp(args);
    (
        out.status.code().unwrap(),
        text(&out.stdout),
        text(&out.stderr),
    )
}

/// Output bytes as text.
pub fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

/// The fixture scene spec `name` (`fixtures/scenes/<name>.json`).
pub fn fixture(name: &str) -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join(format!("../../fixtures/scenes/{name}.json"))
}

/// Runs `limp plan` on the fixture scene `scene` with `--ltl formula` and `extra`
/// arguments (the outputs to write).
pub fn plan_fixture(scene: &str, formula: &str, extra: &[&str]) -> Output {
    let map = fixture(scene);
    let mut args = vec!["plan", "--map", map.to_str().unwrap(), "--ltl", formula];
    args.extend_from_slice(extra);
    limp(&args)
}
