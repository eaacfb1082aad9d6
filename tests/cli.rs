//! The command line itself: help texts, usage errors and exit codes.

use crate::{assert_no_panic, auv, outcome};

#[test]
fn top_level_help_lists_commands_and_exit_codes() {
    let (code, out, err) = outcome(&auv(&["--help"]));
    assert_eq!(code, Some(0), "{err}");
    assert!(out.contains("Usage: auv <COMMAND>"), "{out}");
    assert!(out.contains("check"), "{out}");
    assert!(out.contains("Gauss pseudospectral"), "{out}");
    for needle in [
        "0 success",
        "1 internal failure",
        "2 invalid input",
        "3 plan did not converge",
    ] {
        assert!(out.contains(needle), "--help lacks {needle:?}:\n{out}");
    }
}

#[test]
fn check_help_explains_the_command() {
    let (code, out, err) = outcome(&auv(&["check", "--help"]));
    assert_eq!(code, Some(0), "{err}");
    assert!(
        out.contains("Usage: auv check [OPTIONS] <SCENARIO.toml>..."),
        "{out}"
    );
    assert!(out.contains("error: <file>: <field>: <reason>"), "{out}");
    assert!(out.contains("--quiet"), "{out}");
    // `auv help check` is the same text
    let (code, out2, _) = outcome(&auv(&["help", "check"]));
    assert_eq!(code, Some(0));
    assert_eq!(out, out2);
}

#[test]
fn version_exits_zero() {
    let (code, out, _) = outcome(&auv(&["--version"]));
    assert_eq!(code, Some(0));
    assert!(out.starts_with("auv "), "{out}");
}

#[test]
fn usage_errors_exit_2_without_panic() {
    for args in [
        &[][..],
        &["frobnicate"],
        &["check"],
        &["check", "--no-such-flag", "x.toml"],
    ] {
        let (code, out, err) = outcome(&auv(args));
        assert_eq!(code, Some(2), "auv {args:?}: {err}");
        assert!(err.contains("Usage:"), "auv {args:?}: {err}");
        assert_no_panic(&out, &err);
    }
}

#[test]
fn unreadable_files_are_invalid_input() {
    let (code, out, err) = outcome(&auv(&["check", "scenarios/no_such_file.toml", "scenarios"]));
    assert_eq!(code, Some(2), "{err}");
    assert!(
        err.contains("error: scenarios/no_such_file.toml: cannot read:"),
        "{err}"
    );
    assert!(err.contains("error: scenarios: cannot read:"), "{err}");
    assert!(err.contains("2 of 2 scenario files are invalid"), "{err}");
    assert!(out.is_empty(), "{out}");
    assert_no_panic(&out, &err);
}

#[test]
fn non_utf8_file_is_invalid_input() {
    let dir = std::env::temp_dir().join(format!("auv-e2e-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let file = dir.join("latin1.toml");
    std::fs::write(&file, b"name = \"caf\xe9\"\n").expect("write temp file");
    let path = file.to_string_lossy().into_owned();
    let (code, out, err) = outcome(&auv(&["check", &path]));
    let _ = std::fs::remove_dir_all(&dir);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains(&format!("error: {path}: ")), "{err}");
    assert_no_panic(&out, &err);
}

#[test]
fn quiet_prints_nothing_for_valid_files() {
    let (code, out, err) = outcome(&auv(&["check", "--quiet", "scenarios/paper.toml"]));
    assert_eq!(code, Some(0), "{err}");
    assert!(out.is_empty() && err.is_empty(), "{out}{err}");
}
