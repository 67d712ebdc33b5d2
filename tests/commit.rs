//! Multi-file outputs are committed all or nothing: an error the process sees leaves the
//! directory as it was (no temporary file, nothing of the new set), an interrupted commit is
//! completed by the next reader, and two runs into one directory never interleave.
//!
//! Every case runs the binary; `GLINT_BIN=PATH` runs them against another build.

mod common;
use common::{cmd, root};
use std::path::Path;
use std::process::Output;

fn glint(args: &[&str]) -> Output {
    cmd().args(args).output().expect("run glint")
}

/// Every name under `dir` (recursively, relative), sorted, with each file's bytes.
fn tree(dir: &Path) -> Vec<(String, Option<Vec<u8>>)> {
    let mut out = vec![];
    let mut todo = vec![dir.to_path_buf()];
    while let Some(d) = todo.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            let rel = p.strip_prefix(dir).unwrap().to_string_lossy().into_owned();
            if p.is_dir() {
                out.push((rel, None));
                todo.push(p);
            } else {
                out.push((rel, Some(std::fs::read(&p).unwrap())));
            }
        }
    }
    out.sort();
    out
}

fn names(dir: &Path) -> Vec<String> {
    tree(dir).into_iter().map(|(n, _)| n).collect()
}

/// Exit 2, one line on stderr, and `dir` exactly as `before`.
fn refused_unchanged(o: &Output, dir: &Path, before: &[(String, Option<Vec<u8>>)], case: &str) {
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{case}: {err}");
    assert_eq!(err.trim_end().lines().count(), 1, "{case}: {err}");
    let after = tree(dir);
    assert!(
        after == before,
        "{case}: the output directory changed: {:?} -> {:?}",
        before.iter().map(|t| &t.0).collect::<Vec<_>>(),
        after.iter().map(|t| &t.0).collect::<Vec<_>>()
    );
    assert!(
        err.to_lowercase().contains("is a directory"),
        "{case}: {err}"
    );
}

#[test]
fn an_output_name_that_is_a_directory_writes_nothing_of_the_set() {
    let t = tempfile::tempdir().unwrap();
    let scene = root().join("examples/scenes/four.json");
    // render: the last image's name is a directory
    let out = t.path().join("render");
    std::fs::create_dir_all(out.join("error.png")).unwrap();
    let before = tree(&out);
    let o = glint(&[
        "render",
        scene.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    refused_unchanged(&o, &out, &before, "render");
    // vectors: the manifest's name is a directory (the data file comes first)
    let out = t.path().join("vec");
    std::fs::create_dir_all(out.join("q12.json")).unwrap();
    let before = tree(&out);
    let o = glint(
        &["vectors", "--config", "q12", "--count", "5000", "--out"]
            .iter()
            .copied()
            .chain([out.to_str().unwrap()])
            .collect::<Vec<_>>(),
    );
    refused_unchanged(&o, &out, &before, "vectors");
    // sweep over an earlier sweep: the state's name is a directory; the old report stays
    let out = t.path().join("sweep");
    let sweep = |o: &Path| {
        glint(&[
            "sweep",
            "--config",
            "q8",
            "--widths",
            "6..=8",
            "--out",
            o.to_str().unwrap(),
            "--quiet",
        ])
    };
    assert!(sweep(&out).status.success());
    std::fs::remove_file(out.join("sweep-state.json")).unwrap();
    std::fs::create_dir(out.join("sweep-state.json")).unwrap();
    let before = tree(&out);
    refused_unchanged(&sweep(&out), &out, &before, "sweep");
    // paper: its markdown's name is a directory
    let out = t.path().join("paper");
    std::fs::create_dir_all(out.join("paper.md")).unwrap();
    let before = tree(&out);
    let o = glint(&["paper", "--out", out.to_str().unwrap()]);
    refused_unchanged(&o, &out, &before, "paper");
}

#[test]
fn a_commit_interrupted_between_renames_is_completed_by_the_next_reader() {
    let t = tempfile::tempdir().unwrap();
    let cfg = root().join("vectors/mixed.config.json");
    let gen = |dir: &Path, seed: &str, crash: Option<&str>| {
        let mut c = cmd();
        c.args(["vectors", "--config", cfg.to_str().unwrap(), "--count"])
            .args(["3000", "--seed", seed, "--out", dir.to_str().unwrap()]);
        if let Some(k) = crash {
            c.env("GLINT_TEST_CRASH_IN_COMMIT", k);
        }
        c.output().unwrap()
    };
    let want = t.path().join("want");
    assert!(gen(&want, "2", None).status.success());
    let want = tree(&want);
    assert_eq!(
        names_of(&want),
        ["mixed.coef.hex", "mixed.hex", "mixed.json"]
    );
    // the set has three files: abort after 0, 1 and 2 of the renames
    for k in ["0", "1", "2"] {
        let dir = t.path().join(format!("k{k}"));
        assert!(gen(&dir, "1", None).status.success());
        let o = gen(&dir, "2", Some(k));
        assert!(
            !o.status.success(),
            "the commit was to be aborted after {k} renames"
        );
        let c = glint(&["check", dir.to_str().unwrap()]);
        assert!(c.status.success(), "after {k} renames: {c:?}");
        assert_eq!(tree(&dir), want, "after {k} renames");
    }
}

fn names_of(t: &[(String, Option<Vec<u8>>)]) -> Vec<&str> {
    t.iter().map(|(n, _)| n.as_str()).collect()
}

#[test]
fn two_runs_into_one_directory_leave_one_complete_set() {
    let t = tempfile::tempdir().unwrap();
    let dir = t.path().join("v");
    let refs: Vec<_> = ["1", "2"]
        .iter()
        .map(|seed| {
            let d = t.path().join(format!("ref{seed}"));
            let o = glint(
                &["vectors", "--config", "q16", "--count", "60000"]
                    .iter()
                    .copied()
                    .chain(["--seed", seed, "--out", d.to_str().unwrap()])
                    .collect::<Vec<_>>(),
            );
            assert!(o.status.success());
            tree(&d)
        })
        .collect();
    for round in 0..4 {
        let kids: Vec<_> = ["1", "2"]
            .iter()
            .map(|seed| {
                cmd()
                    .args(["vectors", "--config", "q16", "--count", "60000"])
                    .args(["--seed", seed, "--out", dir.to_str().unwrap()])
                    .stdout(std::process::Stdio::null())
                    .spawn()
                    .unwrap()
            })
            .collect();
        for mut k in kids {
            assert!(k.wait().unwrap().success());
        }
        let now = tree(&dir);
        assert!(
            refs.contains(&now),
            "round {round}: a mix of two sets: {:?}",
            names(&dir)
        );
    }
}
