//! Benchmark harness (not a test): for every formula of the families in a directory of
//! `*.ltl` files (one formula per line, e.g. `../shared/bench/ltl`), build the task
//! automaton (when the formula is a task) and the TGBA, and print one markdown row per
//! formula with states, transitions and construction time.
//!
//! `cargo run --release -p limp-automaton --example bench_families -- ../shared/bench/ltl [family...]`
//!
//! Times are the minimum over repeated runs (at least 3, and until 0.2 s is spent).
//! Options (before the directory): `--only task` or `--only tgba` builds one kind,
//! `--once` builds each automaton once (for profiling).
#![allow(
    clippy::print_stdout,
    clippy::print_stderr,
    clippy::disallowed_methods,
    clippy::unwrap_used,
    reason = "a benchmark harness reads files and the clock and prints a table"
)]

use limp_automaton::{TaskAutomaton, Tgba};
use std::time::{Duration, Instant};

static ONCE: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);

fn time<T>(mut f: impl FnMut() -> T) -> (T, Duration) {
    let once = ONCE.load(std::sync::atomic::Ordering::Relaxed);
    let mut best = Duration::MAX;
    let mut spent = Duration::ZERO;
    let mut runs = 0;
    let mut out = None;
    while runs < 3 || spent < Duration::from_millis(200) {
        let t0 = Instant::now();
        let r = f();
        let dt = t0.elapsed();
        best = best.min(dt);
        spent += dt;
        runs += 1;
        out = Some(r);
        if once || dt > Duration::from_secs(2) {
            break;
        }
    }
    (out.unwrap(), best)
}

fn ms(d: Duration) -> String {
    format!("{:.3}", d.as_secs_f64() * 1e3)
}

fn main() {
    let mut args: Vec<String> = std::env::args().skip(1).collect();
    let mut kind = String::new();
    if let Some(i) = args.iter().position(|a| a == "--only") {
        kind = args.get(i + 1).cloned().unwrap_or_default();
        args.drain(i..(i + 2).min(args.len()));
    }
    if let Some(i) = args.iter().position(|a| a == "--once") {
        args.remove(i);
        ONCE.store(true, std::sync::atomic::Ordering::Relaxed);
    }
    let mut args = args.into_iter();
    let dir = args
        .next()
        .unwrap_or_else(|| "../shared/bench/ltl".to_string());
    let only: Vec<String> = args.collect();
    let (do_task, do_tgba) = (kind != "tgba", kind != "task");
    let mut files: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    files.sort();
    println!(
        "| family | N | task states | task edges | task ms | TGBA states | TGBA edges | acc sets | TGBA ms |"
    );
    println!("|---|---:|---:|---:|---:|---:|---:|---:|---:|");
    for path in files {
        let family = path.file_stem().unwrap().to_string_lossy().to_string();
        if path.extension().is_none_or(|e| e != "ltl")
            || (!only.is_empty() && !only.contains(&family))
        {
            continue;
        }
        let text = std::fs::read_to_string(&path).unwrap();
        for (i, line) in text.lines().filter(|l| !l.trim().is_empty()).enumerate() {
            let f = match limp_ltl::parse(line) {
                Ok(f) => f,
                Err(e) => {
                    eprintln!("{family} {}: parse error {e}", i + 1);
                    continue;
                }
            };
            let task = match do_task.then(|| TaskAutomaton::new(&f)) {
                Some(Ok(_)) => {
                    let (t, d) = time(|| TaskAutomaton::new(&f).unwrap());
                    (
                        t.state_count().to_string(),
                        t.transition_count().to_string(),
                        ms(d),
                    )
                }
                _ => ("-".to_string(), "-".to_string(), "-".to_string()),
            };
            let tgba = if do_tgba {
                let (g, d) = time(|| Tgba::new(&f));
                (
                    g.state_count().to_string(),
                    g.edge_count().to_string(),
                    g.acceptance_sets().to_string(),
                    ms(d),
                )
            } else {
                let dash = || "-".to_string();
                (dash(), dash(), dash(), dash())
            };
            println!(
                "| {family} | {} | {} | {} | {} | {} | {} | {} | {} |",
                i + 1,
                task.0,
                task.1,
                task.2,
                tgba.0,
                tgba.1,
                tgba.2,
                tgba.3
            );
        }
    }
}
