//! The CLI's help surface: bare `armature` prints the usage (exit 0, stdout), every
//! subcommand's `--help` ends with examples that name it, and `armature completions`
//! writes scripts that the shells accept and that know every subcommand.

use std::process::{Command, Output, Stdio};

use armature_testdata::armature_cli;

fn armature(args: &[&str]) -> Output {
    armature_cli!().run(args)
}

fn stdout(out: &Output) -> String {
    String::from_utf8(out.stdout.clone()).expect("utf-8 stdout")
}

/// The subcommands a user can type (besides `help`).
const SUBCOMMANDS: [&str; 5] = ["inspect", "convert", "render", "view", "completions"];

#[test]
fn bare_armature_prints_the_usage_on_stdout_and_succeeds() {
    let out = armature(&[]);
    assert_eq!(
        out.status.code(),
        Some(0),
        "stderr: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        out.stderr.is_empty(),
        "nothing on stderr: {:?}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = stdout(&out);
    assert!(text.contains("Usage: armature <COMMAND>"), "{text}");
    for sub in SUBCOMMANDS {
        assert!(
            text.contains(&format!("\n  {sub} ")),
            "usage lists {sub}: {text}"
        );
    }
    // The same text as --help.
    assert_eq!(text, stdout(&armature(&["--help"])));
}

#[test]
fn every_subcommand_help_ends_with_examples_of_itself() {
    for sub in SUBCOMMANDS {
        let out = armature(&[sub, "--help"]);
        assert_eq!(out.status.code(), Some(0), "{sub} --help");
        let text = stdout(&out);
        let examples = text
            .split_once("\nExamples:\n")
            .unwrap_or_else(|| panic!("{sub} --help has an Examples section: {text}"))
            .1;
        let lines: Vec<&str> = examples.lines().filter(|l| !l.trim().is_empty()).collect();
        assert!(lines.len() >= 2, "{sub}: at least two examples: {examples}");
        for line in lines {
            assert!(
                line.trim_start().starts_with(&format!("armature {sub}")),
                "{sub}: every example runs `armature {sub}`: {line:?}"
            );
        }
    }
}

#[test]
fn completions_name_every_subcommand_and_pass_the_shells_syntax_check() {
    for shell in ["bash", "zsh", "fish", "elvish", "powershell"] {
        let out = armature(&["completions", shell]);
        assert_eq!(out.status.code(), Some(0), "completions {shell}");
        let script = stdout(&out);
        for sub in SUBCOMMANDS {
            assert!(script.contains(sub), "{shell} script completes {sub}");
        }
        // Flags of the subcommands are there too (fish writes them as `-l NAME`).
        for flag in ["json", "allow-outside-root", "orbit", "background"] {
            assert!(script.contains(flag), "{shell} script completes {flag}");
        }
    }
    assert!(stdout(&armature(&["completions", "zsh"])).starts_with("#compdef armature"));
    assert!(stdout(&armature(&["completions", "fish"])).contains("complete -c armature"));
    // The shells that are installed parse the script without running it.
    for (shell, check) in [
        ("bash", ["-n"]),
        ("zsh", ["-n"]),
        ("fish", ["--no-execute"]),
    ] {
        let Ok(mut child) = Command::new(shell)
            .args(check)
            .stdin(Stdio::piped())
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
        else {
            eprintln!("{shell} is not installed: its syntax check is skipped");
            continue;
        };
        let script = armature(&["completions", shell]).stdout;
        use std::io::Write;
        child.stdin.take().unwrap().write_all(&script).unwrap();
        let result = child.wait_with_output().unwrap();
        assert!(
            result.status.success(),
            "{shell} rejects its completion script: {}",
            String::from_utf8_lossy(&result.stderr)
        );
    }
}

#[test]
fn an_unknown_shell_is_one_error_line() {
    let out = armature(&["completions", "tcsh"]);
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.starts_with("error: ") && err.contains("tcsh"), "{err}");
}

/// The keys named in the keys column of the help's lines: `Up or +, Down or -` names
/// `Up`, `+`, `Down` and `-`; `Tab and shift + Tab` names `Tab` and `shift + Tab`;
/// `hold X, Y or Z` names `X`, `Y` and `Z`.
fn help_keys(help: &str) -> Vec<String> {
    let mut keys = Vec::new();
    for line in help.lines() {
        let column = line.trim_start().split("  ").next().unwrap_or("");
        for a in column.split(" and ") {
            for b in a.split(", ") {
                for c in b.split(" or ") {
                    keys.push(c.trim_start_matches("hold ").to_owned());
                }
            }
        }
    }
    keys
}

#[test]
fn view_help_lists_every_key_the_viewer_handles() {
    let out = armature(&["view", "--help"]);
    assert_eq!(out.status.code(), Some(0), "view --help");
    let text = stdout(&out);
    let keys = text
        .split_once("Mouse and keys:\n")
        .and_then(|(_, rest)| rest.split_once("\nExamples:\n"))
        .unwrap_or_else(|| panic!("view --help lists the keys before the examples: {text}"))
        .0;
    let listed = help_keys(keys);
    // Every key src/cli/view.rs handles: controls::action's keys (letters upper case),
    // and the joint keys.
    for key in [
        "Esc",
        "Q",
        "R",
        "N",
        "W",
        "P",
        "X",
        "Y",
        "Z",
        "space",
        "[",
        "]",
        ",",
        ".",
        "Tab",
        "shift + Tab",
        "Up",
        "Down",
        "+",
        "=",
        "-",
    ] {
        assert!(
            listed.iter().any(|k| k == key),
            "{key:?} is missing from view --help: {keys}"
        );
    }
    for gesture in ["left drag", "right/middle drag", "wheel"] {
        assert!(keys.contains(gesture), "{gesture}: {keys}");
    }
}
