//! Structure-aware mutation of text inputs for the fuzz tests: a valid file (a seed) changed by
//! a few edits that keep it mostly well-formed (a number replaced by an awkward value, a line
//! dropped, doubled, moved, or taken from another seed, a quoted word swapped for another
//! known word) or that break it at the byte level (a byte changed, the file cut short). The
//! well-formed edits reach deep into validation; the byte edits test the parsers.
//!
//! Shared by `app/world/tests/fuzz.rs`, `tests/fuzz_cli.rs` and `app/ui/tests/fuzz_script.rs`
//! (by path). The number of cases comes from `DYNASIM_FUZZ_CASES` (a CI-sized default
//! otherwise), and every runner is seeded: the same cases on every run.
#![allow(dead_code, clippy::unwrap_used, missing_docs)]

use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};

/// Cases per format: `DYNASIM_FUZZ_CASES`, or `default`.
pub fn cases(default: u32) -> u32 {
    match std::env::var("DYNASIM_FUZZ_CASES") {
        Ok(v) => v
            .trim()
            .parse()
            .unwrap_or_else(|_| panic!("DYNASIM_FUZZ_CASES = {v:?}: expected a count")),
        Err(_) => default,
    }
}

/// A seeded runner for `cases` cases (no failure file: a failure is printed with its
/// minimal input instead).
pub fn runner(cases: u32, seed: u8) -> TestRunner {
    let config = Config {
        cases,
        failure_persistence: None,
        max_shrink_iters: 2000,
        ..Config::default()
    };
    TestRunner::new_with_rng(
        config,
        TestRng::from_seed(RngAlgorithm::ChaCha, &[seed; 32]),
    )
}

/// Values that break validators: zeros, signs, extremes, non-finite numbers, huge counts.
pub const AWKWARD: &[&str] = &[
    "0",
    "-0.0",
    "1",
    "-1",
    "0.5",
    "2",
    "7",
    "1e-300",
    "1e300",
    "-1e300",
    "1.7976931348623157e308",
    "nan",
    "inf",
    "-inf",
    "31536000",
    "-31536000",
    "1e10",
    "4294967296",
    "9223372036854775807",
    "-9223372036854775808",
    "100000",
    "0.01",
    "360",
    "-720",
    "true",
    "\"\"",
    "[]",
    "{}",
];

/// One edit of a text.
#[derive(Debug, Clone)]
pub enum Edit {
    /// The `k`-th number (modulo their count) replaced by this text.
    Number(usize, String),
    /// Line `k` dropped.
    DropLine(usize),
    /// Line `k` written twice.
    DoubleLine(usize),
    /// Line `a` moved to before line `b`.
    MoveLine(usize, usize),
    /// This line (from the dictionary) put before line `k`.
    Insert(usize, String),
    /// The `k`-th quoted word replaced by this word.
    Word(usize, String),
    /// Byte `k` set to `b`.
    Byte(usize, u8),
    /// The text cut at byte `k`.
    Cut(usize),
}

/// A number: an awkward one, or any in a wide range, or any bit pattern written out.
pub fn number() -> impl Strategy<Value = String> {
    prop_oneof![
        4 => proptest::sample::select(AWKWARD).prop_map(str::to_string),
        3 => (-1.0e6f64..1.0e6).prop_map(|x| format!("{x}")),
        2 => (-100i64..100).prop_map(|x| x.to_string()),
        1 => any::<u64>().prop_map(|b| {
            let x = f64::from_bits(b);
            if x.is_finite() { format!("{x:e}") } else { "nan".to_string() }
        }),
    ]
}

/// Edits drawn against a dictionary of lines and of words.
pub fn edit(lines: &'static [String], words: &'static [String]) -> impl Strategy<Value = Edit> {
    let k = any::<usize>();
    prop_oneof![
        8 => (k, number()).prop_map(|(k, v)| Edit::Number(k, v)),
        2 => k.prop_map(Edit::DropLine),
        1 => k.prop_map(Edit::DoubleLine),
        1 => (k, k).prop_map(|(a, b)| Edit::MoveLine(a, b)),
        3 => (k, proptest::sample::select(lines), number())
            .prop_map(|(k, l, v)| Edit::Insert(k, with_number(&l, &v))),
        2 => (k, proptest::sample::select(words)).prop_map(|(k, w)| Edit::Word(k, w)),
        1 => (k, any::<u8>()).prop_map(|(k, b)| Edit::Byte(k, b)),
        1 => k.prop_map(Edit::Cut),
    ]
}

/// `line` with its first number (if any) replaced by `v`.
fn with_number(line: &str, v: &str) -> String {
    match numbers(line).first() {
        Some(&(a, b)) => format!("{}{v}{}", &line[..a], &line[b..]),
        None => line.to_string(),
    }
}

/// Byte ranges of the numbers in `text` (outside quotes and comments).
pub fn numbers(text: &str) -> Vec<(usize, usize)> {
    let b = text.as_bytes();
    let mut out = Vec::new();
    let (mut i, mut quoted, mut comment) = (0, false, false);
    while i < b.len() {
        let c = b[i];
        if c == b'\n' {
            comment = false;
            quoted = false;
        } else if comment {
        } else if c == b'"' || c == b'\'' {
            quoted = !quoted;
        } else if c == b'#' && !quoted {
            comment = true;
        } else if !quoted
            && (c.is_ascii_digit() || (c == b'-' && b.get(i + 1).is_some_and(u8::is_ascii_digit)))
            && (i == 0 || !(b[i - 1].is_ascii_alphanumeric() || b[i - 1] == b'_'))
        {
            let start = i;
            i += 1;
            while i < b.len()
                && (b[i].is_ascii_alphanumeric() || matches!(b[i], b'.' | b'-' | b'+' | b'_'))
            {
                i += 1;
            }
            out.push((start, i));
            continue;
        }
        i += 1;
    }
    out
}

/// Byte ranges of the double-quoted words in `text` (the quotes excluded).
fn quoted_words(text: &str) -> Vec<(usize, usize)> {
    let mut out = Vec::new();
    let mut start = None;
    for (i, c) in text.char_indices() {
        match (c, start) {
            ('\n', _) => start = None,
            ('"', None) => start = Some(i + 1),
            ('"', Some(s)) => {
                out.push((s, i));
                start = None;
            }
            _ => {}
        }
    }
    out
}

/// A byte edit made on `b` (any other edit leaves it as it is).
fn byte_edit(b: &mut Vec<u8>, e: &Edit) {
    match *e {
        Edit::Byte(k, v) if !b.is_empty() => {
            let n = b.len();
            b[k % n] = v;
        }
        Edit::Cut(k) => {
            let n = b.len().max(1);
            b.truncate(k % n);
        }
        _ => {}
    }
}

/// `text` with `edits` made in order.
pub fn apply(text: &str, edits: &[Edit]) -> Vec<u8> {
    let mut t = text.to_string();
    let mut bytes: Option<Vec<u8>> = None;
    for e in edits {
        if let Some(b) = bytes.as_mut() {
            // Past a byte edit the text may not be UTF-8: only byte edits go on.
            byte_edit(b, e);
            continue;
        }
        let mut lines: Vec<&str> = t.lines().collect();
        let n = lines.len().max(1);
        t = match e {
            Edit::Number(k, v) => {
                let nums = numbers(&t);
                if nums.is_empty() {
                    continue;
                }
                let (a, b) = nums[k % nums.len()];
                format!("{}{v}{}", &t[..a], &t[b..])
            }
            Edit::Word(k, w) => {
                let words = quoted_words(&t);
                if words.is_empty() {
                    continue;
                }
                let (a, b) = words[k % words.len()];
                format!("{}{w}{}", &t[..a], &t[b..])
            }
            Edit::DropLine(k) => {
                if !lines.is_empty() {
                    lines.remove(k % n);
                }
                lines.join("\n") + "\n"
            }
            Edit::DoubleLine(k) => {
                if !lines.is_empty() {
                    let l = lines[k % n];
                    lines.insert(k % n, l);
                }
                lines.join("\n") + "\n"
            }
            Edit::MoveLine(a, b) => {
                if !lines.is_empty() {
                    let l = lines.remove(a % n);
                    let m = lines.len() + 1;
                    lines.insert(b % m, l);
                }
                lines.join("\n") + "\n"
            }
            Edit::Insert(k, l) => {
                lines.insert(k % (lines.len() + 1), l);
                lines.join("\n") + "\n"
            }
            Edit::Byte(..) | Edit::Cut(_) => {
                let mut b = t.clone().into_bytes();
                byte_edit(&mut b, e);
                bytes = Some(b);
                continue;
            }
        };
    }
    bytes.unwrap_or_else(|| t.into_bytes())
}

/// Every line of `seeds` that holds something (for insertion), leaked for `'static`.
pub fn dictionary(seeds: &[&str]) -> &'static [String] {
    let mut lines: Vec<String> = seeds
        .iter()
        .flat_map(|s| s.lines())
        .map(str::trim)
        .filter(|l| !l.is_empty() && !l.starts_with('#'))
        .map(str::to_string)
        .collect();
    lines.sort();
    lines.dedup();
    Box::leak(lines.into_boxed_slice())
}

/// Every double-quoted word of `seeds`, plus `extra`, leaked for `'static`.
pub fn words(seeds: &[&str], extra: &[&str]) -> &'static [String] {
    let mut w: Vec<String> = seeds
        .iter()
        .flat_map(|s| {
            quoted_words(s)
                .into_iter()
                .map(move |(a, b)| s[a..b].to_string())
        })
        .chain(extra.iter().map(|s| s.to_string()))
        .collect();
    w.sort();
    w.dedup();
    Box::leak(w.into_boxed_slice())
}

/// Threads a fuzz test spreads its cases over: `DYNASIM_FUZZ_THREADS`, or 1.
pub fn threads() -> u32 {
    std::env::var("DYNASIM_FUZZ_THREADS")
        .ok()
        .and_then(|v| v.trim().parse().ok())
        .filter(|&n| n >= 1)
        .unwrap_or(1)
}

/// Runs `cases(default_cases)` cases of `strategy` through `case` (given the thread's index,
/// for its scratch files, and its tally), spread over [`threads`] threads each with its own
/// seeded runner; prints the format's line and returns the summed tally. A failing case
/// panics with the smallest input proptest finds.
pub fn fuzz<S, F>(format: &str, seed: u8, default_cases: u32, strategy: S, case: F) -> Tally
where
    S: Strategy + Sync,
    S::Value: std::fmt::Debug,
    F: Fn(usize, S::Value, &mut Tally) -> Result<(), TestCaseError> + Sync,
{
    let started = std::time::Instant::now();
    let (total, n) = (cases(default_cases), threads());
    let results: Vec<(Tally, Result<(), String>)> = std::thread::scope(|scope| {
        let handles: Vec<_> = (0..n)
            .map(|t| {
                let (strategy, case) = (&strategy, &case);
                let share = total / n + u32::from(t < total % n);
                scope.spawn(move || {
                    let tally = std::cell::RefCell::new(Tally::default());
                    let mut r = runner(share, seed.wrapping_add(t as u8 * 16));
                    let result = r
                        .run(strategy, |v| case(t as usize, v, &mut tally.borrow_mut()))
                        .map_err(|e| format!("{e:?}"));
                    (tally.into_inner(), result)
                })
            })
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    let mut sum = Tally::default();
    for (t, _) in &results {
        sum.cases += t.cases;
        sum.accepted += t.accepted;
        sum.refused += t.refused;
    }
    sum.report(format, started);
    for (_, r) in results {
        if let Err(e) = r {
            panic!("fuzz {format}: {e}");
        }
    }
    sum
}

/// What a fuzzed input must end in: the outcome counted, and the rules for an error checked
/// (one line, naming `file`).
#[derive(Debug, Default)]
pub struct Tally {
    pub cases: u64,
    pub accepted: u64,
    pub refused: u64,
}

impl Tally {
    /// Counts an outcome; an error must be one line that names `file`.
    pub fn check<T>(&mut self, r: &Result<T, String>, file: &str) -> Result<(), TestCaseError> {
        self.cases += 1;
        match r {
            Ok(_) => self.accepted += 1,
            Err(e) => {
                self.refused += 1;
                prop_assert!(!e.contains('\n'), "error on more than one line: {e}");
                prop_assert!(e.contains(file), "error does not name {file}: {e}");
            }
        }
        Ok(())
    }

    /// The line a fuzz test prints: cases, accepted, refused, time.
    pub fn report(&self, format: &str, started: std::time::Instant) {
        let s = started.elapsed().as_secs_f64();
        println!(
            "fuzz {format}: {} cases ({} accepted, {} refused) in {s:.1} s, {:.0} cases/s",
            self.cases,
            self.accepted,
            self.refused,
            self.cases as f64 / s.max(1e-9)
        );
    }
}
