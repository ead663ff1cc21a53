//! Numeric flags out of their documented range are exit 2 with a message naming the flag
//! and the range, never a panic (exit 101) or an allocation the machine cannot make.
#![allow(clippy::unwrap_used, reason = "tests")]

mod common;
use common::limp_text;

fn scene() -> String {
    format!(
        "{}/../../fixtures/scenes/home.json",
        env!("CARGO_MANIFEST_DIR")
    )
}

fn problem() -> String {
    format!(
        "{}/../../../shared/bench/problems/2d_boxes10_seed1.json",
        env!("CARGO_MANIFEST_DIR")
    )
}

/// Runs `limp args` (values as `--flag=value`, so that negative ones are values) and checks it is refused with exit 2, naming `flag` and `range`.
fn refused(args: &[&str], flag: &str, range: &str) {
    let (code, _, err) = limp_text(args);
    assert_eq!(code, 2, "{args:?}: {err}");
    assert!(err.contains(flag), "{args:?} should name {flag}: {err}");
    assert!(err.contains(range), "{args:?} should give {range}: {err}");
    assert!(!err.contains("panicked"), "{args:?}: {err}");
}

#[test]
fn sample_budgets_are_bounded() {
    let map = scene();
    for n in ["0", "100000000", "2305843009213693952", "-3", "1e3"] {
        let plan = [
            "plan",
            "--map",
            &map,
            "--ltl",
            "F near[fridge]",
            &format!("--fmt-samples={n}"),
        ];
        refused(&plan, "--fmt-samples", "100000");
        let execute = [
            "execute",
            "--sim",
            "--plan",
            "p.json",
            "--map",
            &map,
            &format!("--fmt-samples={n}"),
        ];
        refused(&execute, "--fmt-samples", "100000");
    }
    let p = problem();
    for n in ["0", "2305843009213693952"] {
        refused(
            &["fmt", "--problem", &p, &format!("--samples={n}")],
            "--samples",
            "at most 1000000",
        );
    }
}

#[test]
fn durations_are_bounded() {
    for s in ["1e20", "0", "-1", "NaN", "inf"] {
        refused(
            &[
                "translate",
                "--translator",
                "llm",
                "--instruction",
                "go",
                &format!("--llm-timeout={s}"),
            ],
            "--llm-timeout",
            "at most 3600",
        );
        refused(
            &["fmt", "--problem", &problem(), &format!("--time-limit={s}")],
            "--time-limit",
            "at most 86400",
        );
    }
}

#[test]
fn lengths_and_multipliers_are_bounded() {
    let map = scene();
    for near in ["1e300", "0", "NaN"] {
        refused(
            &[
                "plan",
                "--map",
                &map,
                "--ltl",
                "F near[fridge]",
                &format!("--near={near}"),
            ],
            "--near",
            "at most 1000",
        );
    }
    refused(
        &[
            "fmt",
            "--problem",
            &problem(),
            "--radius-multiplier",
            "1e300",
        ],
        "--radius-multiplier",
        "at most 10",
    );
}

#[test]
fn neighbour_lists_too_large_for_memory_are_refused() {
    // Each flag is in range, but k grows as (2η)^d: 7511 neighbours for a million samples.
    let args = [
        "fmt",
        "--problem",
        &problem(),
        "--samples",
        "1000000",
        "--radius-multiplier",
        "10",
    ];
    refused(&args, "--radius-multiplier 10", "at most 268435456");
}
