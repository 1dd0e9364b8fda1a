//! Replays every stored fuzz input on stable: the minimised corpus of each target
//! (`fuzz/corpus/<target>/`) and every crash found so far (`fuzz/regressions/<target>/`),
//! through the same functions the libFuzzer targets call. A panic here is a regression.
#![allow(clippy::expect_used, clippy::panic, clippy::unwrap_used)]

use std::path::{Path, PathBuf};

/// The `fuzz/` directory of the repository.
fn fuzz_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fuzz")
}

/// The files directly under `dir` (none when it does not exist), sorted.
fn inputs(dir: &Path) -> Vec<PathBuf> {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return Vec::new();
    };
    let mut files: Vec<PathBuf> = entries
        .map(|e| e.expect("cannot list a fuzz input directory").path())
        .filter(|p| p.is_file())
        .collect();
    files.sort();
    files
}

/// Run `target` on its corpus and its regressions; the corpus must not be empty.
fn replay(target: &str) {
    let corpus = inputs(&fuzz_dir().join("corpus").join(target));
    assert!(
        !corpus.is_empty(),
        "no corpus for fuzz target {target} in fuzz/corpus/{target}/"
    );
    let regressions = inputs(&fuzz_dir().join("regressions").join(target));
    for path in corpus.iter().chain(&regressions) {
        let data = std::fs::read(path).expect("cannot read a fuzz input");
        // Printed only when the test fails: names the input that broke it.
        println!("{target}: {}", path.display());
        homog_fuzz::run(target, &data);
    }
}

#[test]
fn every_target_has_a_replay_test() {
    let mut listed: Vec<&str> = homog_fuzz::TARGETS.to_vec();
    let mut bins: Vec<String> = inputs(&fuzz_dir().join("fuzz_targets"))
        .iter()
        .filter_map(|p| p.file_stem().and_then(|s| s.to_str()).map(str::to_string))
        .collect();
    listed.sort_unstable();
    bins.sort();
    assert_eq!(
        listed, bins,
        "homog_fuzz::TARGETS and fuzz/fuzz_targets/ differ"
    );
    let tested = [
        "h_file",
        "point_file",
        "scene",
        "robot",
        "image",
        "estimators",
    ];
    for t in listed {
        assert!(tested.contains(&t), "no replay test for target {t}");
    }
}

#[test]
fn h_file() {
    replay("h_file");
}

#[test]
fn point_file() {
    replay("point_file");
}

#[test]
fn scene() {
    replay("scene");
}

#[test]
fn robot() {
    replay("robot");
}

#[test]
fn image() {
    replay("image");
}

#[test]
fn estimators() {
    replay("estimators");
}
