//! The order of `dynasim-sim`'s modules that ARCHITECTURE.md states ("Module order"), checked
//! against the code: every `crate::` path outside comments (a `use` line or a path written
//! inline) must name a module of a lower rank than the module it is written in, and every
//! module of the crate must be ranked. A new import against the order, or a new module the
//! document does not place, fails here, so the document cannot drift from the code.
#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).to_path_buf()
}

/// Module → rank, from ARCHITECTURE.md's line starting "Module order": ranks separated by
/// `<`, modules within a rank by commas, each in backticks.
fn documented_order() -> BTreeMap<String, usize> {
    let doc = std::fs::read_to_string(root().join("../../ARCHITECTURE.md")).unwrap();
    let start = doc
        .find("Module order")
        .expect("ARCHITECTURE.md states the module order");
    let paragraph = doc[start..].split("\n\n").next().unwrap();
    let list = paragraph.split_once("):").map_or(paragraph, |(_, l)| l);
    let mut ranks = BTreeMap::new();
    for (rank, group) in list.split('<').enumerate() {
        for name in group.split('`').skip(1).step_by(2) {
            assert!(
                ranks.insert(name.to_string(), rank).is_none(),
                "`{name}` is ranked twice"
            );
        }
    }
    ranks
}

/// The crate's top-level modules, from `lib.rs`'s `pub mod` lines, and the names `lib.rs`
/// re-exports at the crate's root with the module each comes from.
fn modules_and_reexports() -> (Vec<String>, BTreeMap<String, String>) {
    let lib = std::fs::read_to_string(root().join("src/lib.rs")).unwrap();
    let mut modules = Vec::new();
    let mut reexports = BTreeMap::new();
    for line in lib.lines() {
        if let Some(m) = line.strip_prefix("pub mod ") {
            modules.push(m.trim_end_matches(';').to_string());
        }
        if let Some(u) = line.strip_prefix("pub use ") {
            let (module, names) = u.trim_end_matches(';').split_once("::").unwrap();
            for n in names.trim_matches(|c| c == '{' || c == '}').split(',') {
                reexports.insert(n.trim().to_string(), module.to_string());
            }
        }
    }
    (modules, reexports)
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

/// The modules named by the `crate::` paths in one line of code (comments dropped), with
/// the root's re-exports resolved to their modules: `crate::{a::X, b}` names `a` and `b`.
fn named(line: &str, reexports: &BTreeMap<String, String>) -> Vec<String> {
    let code = line.split("//").next().unwrap();
    let mut out = Vec::new();
    let mut rest = code;
    while let Some(i) = rest.find("crate::") {
        rest = &rest[i + "crate::".len()..];
        let names: Vec<&str> = match rest.strip_prefix('{') {
            Some(group) => group
                .split('}')
                .next()
                .unwrap()
                .split(',')
                .map(|n| n.trim().split("::").next().unwrap())
                .collect(),
            None => vec![rest
                .split(|c: char| !(c.is_alphanumeric() || c == '_'))
                .next()
                .unwrap()],
        };
        for n in names.into_iter().filter(|n| !n.is_empty()) {
            out.push(reexports.get(n).cloned().unwrap_or_else(|| n.to_string()));
        }
    }
    out
}

/// Every `crate::` path as (module written in, module named, where).
fn imports() -> Vec<(String, String, String)> {
    let (_, reexports) = modules_and_reexports();
    let src = root().join("src");
    let mut files = Vec::new();
    rust_files(&src, &mut files);
    let mut out = Vec::new();
    for f in files {
        let rel = f.strip_prefix(&src).unwrap().to_string_lossy().into_owned();
        let module = rel
            .split('/')
            .next()
            .unwrap()
            .trim_end_matches(".rs")
            .to_string();
        if module == "lib" {
            continue;
        }
        let text = std::fs::read_to_string(&f).unwrap();
        // A `use crate::{...}` group over several lines is read as one line.
        let mut pending = String::new();
        for (n, line) in text.lines().enumerate() {
            pending.push_str(line.split("//").next().unwrap());
            if pending.contains("crate::{") && !pending.contains('}') {
                continue;
            }
            for to in named(&pending, &reexports) {
                if to != module {
                    out.push((module.clone(), to, format!("src/{rel}:{}", n + 1)));
                }
            }
            pending.clear();
        }
    }
    out
}

#[test]
fn every_module_is_ranked_in_architecture_md() {
    let order = documented_order();
    let (modules, _) = modules_and_reexports();
    let unranked: Vec<&String> = modules.iter().filter(|m| !order.contains_key(*m)).collect();
    assert!(
        unranked.is_empty(),
        "not in ARCHITECTURE.md's module order: {unranked:?}"
    );
    let gone: Vec<&String> = order.keys().filter(|m| !modules.contains(m)).collect();
    assert!(gone.is_empty(), "ranked but not a module: {gone:?}");
}

#[test]
fn every_import_follows_the_documented_module_order() {
    let order = documented_order();
    let found = imports();
    assert!(
        found.len() > 100,
        "only {} crate:: paths found",
        found.len()
    );
    let against: Vec<String> = found
        .iter()
        .filter(|(from, to, _)| match (order.get(from), order.get(to)) {
            (Some(a), Some(b)) => b >= a,
            _ => true,
        })
        .map(|(from, to, at)| format!("{at}: `{from}` uses `{to}`"))
        .collect();
    assert!(
        against.is_empty(),
        "imports against ARCHITECTURE.md's module order (a module may use only modules of a \
         lower rank):\n{}",
        against.join("\n")
    );
}

#[test]
fn the_checker_reads_groups_reexports_and_skips_comments() {
    let mut re = BTreeMap::new();
    re.insert("Simulation".to_string(), "simulation".to_string());
    assert_eq!(
        named("use crate::{error::Fields, Simulation};", &re),
        ["error", "simulation"]
    );
    assert_eq!(
        named("let m = crate::limits::MAX_START_M;", &re),
        ["limits"]
    );
    assert!(named("// see [`crate::scenario::is_due`]", &re).is_empty());
    assert!(named("/// see [`crate::scenario::is_due`]", &re).is_empty());
}
