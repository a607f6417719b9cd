//! The README's command table against the binary: every verb it lists answers `--help`,
//! every option it shows is one that verb takes, and every verb the binary has is listed.

use std::collections::BTreeSet;
use std::process::Command;

fn sacpid(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_sacpid"))
        .args(args)
        .output()
        .unwrap()
}

/// (verb words, options) of each `sacpid ...` command in the table's first column.
fn table_commands() -> Vec<(Vec<String>, Vec<String>)> {
    let readme =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/README.md")).unwrap();
    let start = readme
        .find("| command | what it does |")
        .expect("the README has a command table");
    let mut out = Vec::new();
    for line in readme[start..]
        .lines()
        .skip(2)
        .take_while(|l| l.starts_with('|'))
    {
        let first = line.split(" | ").next().unwrap();
        for code in first.split('`').skip(1).step_by(2) {
            let Some(rest) = code.strip_prefix("sacpid ") else {
                continue;
            };
            let words: Vec<&str> = rest.split_whitespace().collect();
            let mut verb = vec![words[0].to_string()];
            if words[0] == "bench" && words.get(1) == Some(&"compare-torch") {
                verb.push("compare-torch".into());
            }
            if words[0] == "sweep" && words.get(1) == Some(&"report") {
                verb.push("report".into());
            }
            let opts = words
                .iter()
                .flat_map(|w| w.split(['[', ']', '|', '\\']))
                .filter(|w| w.starts_with("--") || (w.len() == 2 && w.starts_with('-')))
                .map(|w| w.split('=').next().unwrap().to_string())
                .collect();
            out.push((verb, opts));
        }
    }
    out
}

#[test]
fn every_command_in_the_readme_table_answers_help_and_takes_its_options() {
    let cmds = table_commands();
    assert!(cmds.len() >= 15, "parsed only {} commands", cmds.len());
    for (verb, opts) in &cmds {
        let mut args: Vec<&str> = verb.iter().map(String::as_str).collect();
        if args.get(1) == Some(&"compare-torch") {
            args.truncate(1); // a value of bench's WHAT, not a subcommand
        }
        args.push("--help");
        let o = sacpid(&args);
        let help = String::from_utf8_lossy(&o.stdout);
        assert!(
            o.status.success(),
            "sacpid {} --help failed",
            verb.join(" ")
        );
        for opt in opts {
            assert!(
                help.contains(&format!("{opt} "))
                    || help.contains(&format!("{opt},"))
                    || help.contains(&format!("{opt}\n"))
                    || help.contains(&format!("{opt}="))
                    || help.contains(&format!("{opt} <")),
                "README shows `sacpid {} ... {opt}`, which `sacpid {} --help` does not list",
                verb.join(" "),
                args[..args.len() - 1].join(" ")
            );
        }
    }
}

#[test]
fn every_verb_of_the_binary_is_in_the_readme_table() {
    let listed: BTreeSet<String> = table_commands()
        .into_iter()
        .map(|(v, _)| v[0].clone())
        .collect();
    let help = String::from_utf8_lossy(&sacpid(&["--help"]).stdout).into_owned();
    let verbs: Vec<String> = help
        .lines()
        .skip_while(|l| !l.starts_with("Commands:"))
        .skip(1)
        .take_while(|l| l.starts_with("  "))
        .filter_map(|l| l.split_whitespace().next().map(str::to_string))
        .filter(|v| v != "help")
        .collect();
    assert!(verbs.len() >= 10, "{help}");
    for v in verbs {
        assert!(
            listed.contains(&v),
            "`sacpid {v}` is missing from the README's command table"
        );
    }
}

#[test]
fn a_closed_stdout_ends_quietly_with_success() {
    let mut child = Command::new(env!("CARGO_BIN_EXE_sacpid"))
        .arg("paths")
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take()); // the reader goes away, as `| head -0` does
    let o = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(0), "{err}");
    assert!(!err.contains("panicked"), "{err}");
}
