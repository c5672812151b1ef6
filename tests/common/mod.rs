//! Helpers shared by the end-to-end tests of the `tribospread` binary: run it, read its JSON,
//! check its one-line errors, and give each test file a scratch folder.
//!
//! Each test file is its own crate and uses only part of this module.
#![allow(dead_code)]

pub mod peer;

use std::path::PathBuf;
use std::process::{Command, Output};

/// The binary under test.
pub fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_tribospread"))
}

/// Runs the binary with `args`.
pub fn run(args: &[&str]) -> Output {
    bin()
        .args(args)
        .output()
        .expect("the tribospread binary runs")
}

/// Runs the binary, asserts success, returns stdout.
pub fn stdout_ok(args: &[&str]) -> Vec<u8> {
    let out = run(args);
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    out.stdout
}

/// Runs the binary, asserts success, parses stdout as one JSON value.
pub fn json(args: &[&str]) -> serde_json::Value {
    let out = stdout_ok(args);
    serde_json::from_slice(&out)
        .unwrap_or_else(|e| panic!("{args:?}: stdout is not one JSON value: {e}"))
}

/// Runs the binary, asserts success, parses every non-empty line of stdout as JSON.
pub fn json_lines(args: &[&str]) -> Vec<serde_json::Value> {
    let out = stdout_ok(args);
    String::from_utf8(out)
        .expect("stdout is UTF-8")
        .lines()
        .filter(|l| !l.trim().is_empty())
        .map(|l| serde_json::from_str(l).unwrap_or_else(|e| panic!("{args:?}: {e}: {l}")))
        .collect()
}

/// Exit code and stderr of a run.
pub fn code_and_stderr(args: &[&str]) -> (i32, String) {
    let out = run(args);
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stderr).to_string(),
    )
}

/// Asserts the bad-input contract: exit code 2, a one-line message on stderr containing every
/// one of `needles`.
pub fn fails_with(args: &[&str], needles: &[&str]) {
    let (code, err) = code_and_stderr(args);
    assert_eq!(code, 2, "{args:?}: exit code {code}, stderr {err}");
    assert_eq!(
        err.trim().lines().count(),
        1,
        "{args:?}: not one line: {err}"
    );
    for n in needles {
        assert!(err.contains(n), "{args:?}: '{}' lacks '{n}'", err.trim());
    }
}

/// A scratch folder for one test file (`tag`) in this process, created if missing.
pub fn scratch(tag: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("tribospread-{tag}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("scratch folder");
    dir
}

/// A fresh, empty scratch folder (removed first if it exists).
pub fn fresh_scratch(tag: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("tribospread-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("scratch folder");
    dir
}

/// A file of `../shared/` (the brief's data beside the repository), without checking it.
pub fn shared(path: &str) -> PathBuf {
    PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/")).join(path)
}

/// A file or folder of `../shared/` that must exist: panics naming the path when it does not, so
/// a test that needs the brief's data fails instead of passing without them.
pub fn shared_or_panic(path: &str) -> PathBuf {
    let p = shared(path);
    assert!(
        p.exists(),
        "{} is missing: the tests read the brief's data beside the repository (../shared/{path})",
        p.display()
    );
    p
}

/// The number under `key` of a JSON object (panics naming the key when it is missing).
pub fn num(v: &serde_json::Value, key: &str) -> f64 {
    v.get(key)
        .and_then(serde_json::Value::as_f64)
        .unwrap_or_else(|| panic!("{key} missing or not a number: {:?}", v.get(key)))
}

/// The entry of `effect` in a `tribospread loop --json` report's candidate list.
pub fn loop_candidate<'a>(report: &'a serde_json::Value, effect: &str) -> &'a serde_json::Value {
    report["candidates"]
        .as_array()
        .expect("a candidates array")
        .iter()
        .find(|c| c["effect"] == effect)
        .unwrap_or_else(|| panic!("candidate {effect} not listed"))
}
