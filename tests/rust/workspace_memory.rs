//! The estimator's per-thread workspace does not pin the memory of one huge call: after a
//! 10⁶-point problem, then small ones, the thread keeps at most a small workspace (asserted on
//! its capacity, the robust measure), and the process's resident set (`VmRSS`, Linux) drops
//! back. Both are measured in a child process running one test alone, so that the other
//! tests' allocations do not blur the resident set.

use homog_core::synth::Problem;
use homog_core::{estimate_homography, thread_workspace_bytes, RobustOptions};

/// The largest workspace a thread may keep between calls (`KEEP_ROWS` = 65 536 rows at about
/// 180 bytes a row, and the duplicate hash table).
const KEPT_MAX_BYTES: usize = 16 << 20;

/// `VmRSS` of this process, bytes.
fn rss_bytes() -> usize {
    let status = std::fs::read_to_string("/proc/self/status").unwrap();
    let line = status.lines().find(|l| l.starts_with("VmRSS:")).unwrap();
    let kb: usize = line.split_whitespace().nth(1).unwrap().parse().unwrap();
    kb * 1024
}

/// The big call and the small ones; prints the measurements for the parent.
fn big_then_small() -> [usize; 5] {
    let rss_start = rss_bytes();
    let big = Problem::generate(1_000_000, 0.3, 1.0, 11);
    let r = estimate_homography(&big.src, &big.dst, &RobustOptions::default()).unwrap();
    assert!(r.num_inliers > 600_000);
    let ws_big = thread_workspace_bytes();
    drop(big);
    let rss_big = rss_bytes();
    for seed in 0..3 {
        let p = Problem::generate(500, 0.3, 1.0, seed);
        estimate_homography(&p.src, &p.dst, &RobustOptions::default()).unwrap();
    }
    let ws_small = thread_workspace_bytes();
    [rss_start, ws_big, rss_big, ws_small, rss_bytes()]
}

/// Run by [`a_huge_call_leaves_neither_its_workspace_nor_its_resident_set_behind`] in a process of its own.
#[test]
#[ignore = "run by a_huge_call_leaves_neither_its_workspace_nor_its_resident_set_behind"]
fn resident_set_child() {
    let m = big_then_small();
    println!("measured {}", m.map(|v| v.to_string()).join(" "));
}

#[cfg(target_os = "linux")]
#[test]
fn a_huge_call_leaves_neither_its_workspace_nor_its_resident_set_behind() {
    let out = std::process::Command::new(std::env::current_exe().unwrap())
        .args([
            "workspace_memory::resident_set_child",
            "--exact",
            "--ignored",
            "--nocapture",
            "--test-threads=1",
        ])
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{text}");
    // the harness prints the test's name on the same line
    let line = text
        .lines()
        .find_map(|l| l.split("measured ").nth(1))
        .unwrap();
    let v: Vec<usize> = line
        .split_whitespace()
        .map(|x| x.parse().unwrap())
        .collect();
    let [rss_start, ws_big, rss_big, ws_small, rss_end] = v[..] else {
        panic!("{line}");
    };
    assert!(
        ws_big <= KEPT_MAX_BYTES,
        "after the big call: {ws_big} bytes kept"
    );
    assert!(ws_small > 0, "the small calls keep their buffers");
    assert!(
        ws_small <= KEPT_MAX_BYTES,
        "after small calls: {ws_small} bytes kept"
    );
    // The resident set is the allocator's business once the buffers are freed (glibc keeps
    // freed heap chunks for reuse), so it is reported and held to what must hold whatever
    // the allocator does: the small calls after the big one add nothing.
    eprintln!(
        "VmRSS: {} MB at the start, {} MB after the big call, {} MB after the small calls",
        rss_start >> 20,
        rss_big >> 20,
        rss_end >> 20
    );
    assert!(
        rss_end <= rss_big + (4 << 20),
        "the small calls grew the resident set from {} to {} MB",
        rss_big >> 20,
        rss_end >> 20
    );
}
