//! Benchmark harness (not a test): for every formula of the families in a directory of
//! `*.ltl` files (one formula per line, e.g. `../shared/bench/ltl`), build the task
//! automaton (when the formula is a task) and the TGBA, and print one markdown row per
//! formula with states, transitions and construction time.
//!
//! `cargo run --release -p limp-automaton --example bench_families -- ../shared/bench/ltl [family...]`
//!
//! Times are CPU time of the measuring thread (from `/proc/thread-self/schedstat`, so
//! that other processes on a loaded machine do not count), the mean over repeated
//! runs (at least 3, and until 0.1 s of CPU time is spent; a build over 2 s is run
//! once).
//! Options (before the directory): `--only task` or `--only tgba` builds one kind,
//! `--once` builds each automaton once (for profiling), `--limit FAMILY=N` stops a
//! family after its first N formulas, and `--random COUNT` instead translates COUNT
//! random formulas (randltl-style: 1–5 atoms, size up to 15, fixed seed) and compares
//! the reduced TGBA with the bare tableau.
#![allow(
    clippy::print_stdout,
    clippy::print_stderr,
    clippy::disallowed_methods,
    clippy::unwrap_used,
    reason = "a benchmark harness reads files and the clock and prints a table"
)]

use limp_automaton::{TaskAutomaton, Tgba};
use std::time::Duration;

static ONCE: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);

/// CPU time consumed by this thread so far.
fn cpu() -> Duration {
    let text = std::fs::read_to_string("/proc/thread-self/schedstat").unwrap_or_default();
    let ns: u64 = text
        .split_whitespace()
        .next()
        .and_then(|t| t.parse().ok())
        .unwrap_or(0);
    Duration::from_nanos(ns)
}

fn time<T>(mut f: impl FnMut() -> T) -> (T, Duration) {
    let once = ONCE.load(std::sync::atomic::Ordering::Relaxed);
    // The kernel updates the thread's CPU time at scheduler ticks, so short builds are
    // timed in batches: the mean over runs until 100 ms of CPU time is spent.
    let start = cpu();
    let wall = std::time::Instant::now();
    let mut runs: u32 = 0;
    let mut out;
    loop {
        out = f();
        runs += 1;
        let spent = cpu().saturating_sub(start);
        if once
            || (runs >= 3 && spent >= Duration::from_millis(100))
            || wall.elapsed() > Duration::from_secs(2)
        {
            return (out, spent / runs);
        }
    }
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
    let mut limits: Vec<(String, usize)> = Vec::new();
    while let Some(i) = args.iter().position(|a| a == "--limit") {
        let spec = args.get(i + 1).cloned().unwrap_or_default();
        args.drain(i..(i + 2).min(args.len()));
        if let Some((fam, n)) = spec.split_once('=') {
            limits.push((fam.to_string(), n.parse().unwrap()));
        }
    }
    if let Some(i) = args.iter().position(|a| a == "--random") {
        let count: usize = args.get(i + 1).and_then(|c| c.parse().ok()).unwrap_or(500);
        random_comparison(count);
        return;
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
        let cap = limits
            .iter()
            .find(|(f, _)| *f == family)
            .map_or(usize::MAX, |&(_, n)| n);
        for (i, line) in text
            .lines()
            .filter(|l| !l.trim().is_empty())
            .enumerate()
            .take(cap)
        {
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

/// Random formulas over 1–5 atoms of size up to 15 (the ltl crate's randltl-style
/// generator, fixed seed): the reduced TGBA against the bare tableau.
fn random_comparison(count: usize) {
    use proptest::strategy::{Strategy, ValueTree};
    use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};
    let rng = TestRng::from_seed(RngAlgorithm::ChaCha, &[7; 32]);
    let mut runner = TestRunner::new_with_rng(Config::default(), rng);
    let strategy = (1usize..=5).prop_flat_map(|n| limp_ltl::strategy::plain_formula(n, 5, 15));
    let (mut sum_t, mut sum_r, mut smaller, mut equal, mut larger) = (0, 0, 0, 0, 0);
    let (mut time_t, mut time_r) = (Duration::ZERO, Duration::ZERO);
    let mut worst: (f64, String) = (0.0, String::new());
    for _ in 0..count {
        let f = strategy.new_tree(&mut runner).unwrap().current();
        let (t, dt) = time(|| Tgba::tableau(&f));
        let (r, dr) = time(|| Tgba::new(&f));
        time_t += dt;
        time_r += dr;
        let (a, b) = (t.state_count(), r.state_count());
        sum_t += a;
        sum_r += b;
        match b.cmp(&a) {
            std::cmp::Ordering::Less => smaller += 1,
            std::cmp::Ordering::Equal => equal += 1,
            std::cmp::Ordering::Greater => larger += 1,
        }
        #[allow(clippy::cast_precision_loss, reason = "small counts")]
        let ratio = b as f64 / a.max(1) as f64;
        if ratio > worst.0 {
            worst = (ratio, f.to_string());
        }
    }
    println!(
        "| formulas | tableau states (sum) | reduced states (sum) | reduced smaller | equal | larger | tableau ms (sum) | reduced ms (sum) |"
    );
    println!("|---:|---:|---:|---:|---:|---:|---:|---:|");
    println!(
        "| {count} | {sum_t} | {sum_r} | {smaller} | {equal} | {larger} | {} | {} |",
        ms(time_t),
        ms(time_r)
    );
    println!(
        "largest reduced/tableau ratio {:.2} on `{}`",
        worst.0, worst.1
    );
}
