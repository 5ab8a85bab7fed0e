//! `cargo xtask layout`: the workspace's layout rules that a program can check, on cargo's own
//! dependency graph (`cargo metadata`) and on the tracked files (`git ls-files`):
//!
//! - every non-test source file is at most [`MAX_LINES`] lines (a trailing `#[cfg(test)]`
//!   module does not count; `tests/` and `benches/` are test code);
//! - no import circle between the files of a crate (`use crate::a::b` / `super::x` edges
//!   between files that are not parent and child module);
//! - dependencies run one way: the plant library carries physics dependencies only and knows no
//!   controller crate; FMU import knows no model; the simulation library meets the controller
//!   only through FMU variables; no crate links an FMU's binary (a `*-cdylib` crate, whose
//!   `fmi2*`/`fmi3*` exports are global symbols); the control method and the export layer know nothing of each other;
//!   the reference signals the host and the Reference FMU share depend on no workspace crate;
//! - the C functions of an FMU are in its `*-cdylib` crate alone: no other crate's non-test
//!   source invokes the export macros, so linking an FMU crate's table links no export;
//! - no tracked file refers to anything a clone does not have (a `shared/` folder beside the
//!   repository, a machine's paths, "this round" of a journal).
//!
//! A rule listed in [`PENDING`] is reported but does not fail the task: it names a rule the code
//! does not meet yet, so that the check is ready the day it does.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};
use std::process::Command;

use serde_json::Value;

/// Largest number of lines of a non-test source file.
pub const MAX_LINES: usize = 1000;

/// Rules the code does not meet yet, reported without failing (none: `plant-knows-no-controller`
/// holds since the vehicle parameters and rotor geometry live in `quadrotor-model`).
pub const PENDING: &[&str] = &[];

/// One broken rule: its name and what breaks it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Violation {
    /// The rule, e.g. `file-size`.
    pub rule: &'static str,
    /// What breaks it, naming the file or crate.
    pub what: String,
}

/// Workspace members and the resolved graph: package name → names of its direct normal and
/// build dependencies, and package name → its manifest folder.
pub struct Graph {
    /// Names of the workspace members.
    pub members: BTreeSet<String>,
    /// Direct dependencies of every package.
    pub deps: BTreeMap<String, Vec<String>>,
    /// Folder of every workspace member.
    pub dirs: BTreeMap<String, PathBuf>,
}

/// Reads `cargo metadata` of the workspace.
pub fn graph() -> Result<Graph, String> {
    let out = Command::new(crate::cargo())
        .current_dir(crate::root())
        .args(["metadata", "--format-version", "1", "--locked"])
        .output()
        .map_err(|e| format!("cannot run cargo metadata: {e}"))?;
    if !out.status.success() {
        return Err(String::from_utf8_lossy(&out.stderr).into_owned());
    }
    let meta: Value =
        serde_json::from_slice(&out.stdout).map_err(|e| format!("cargo metadata: {e}"))?;
    let packages = meta["packages"].as_array().cloned().unwrap_or_default();
    let name_of = |id: &str| -> String {
        packages
            .iter()
            .find(|p| p["id"] == id)
            .and_then(|p| p["name"].as_str())
            .unwrap_or(id)
            .to_string()
    };
    let ids: Vec<&str> = meta["workspace_members"]
        .as_array()
        .map(|a| a.iter().filter_map(Value::as_str).collect())
        .unwrap_or_default();
    let members: BTreeSet<String> = ids.iter().map(|id| name_of(id)).collect();
    let mut dirs = BTreeMap::new();
    for p in &packages {
        let name = p["name"].as_str().unwrap_or_default();
        if members.contains(name) {
            if let Some(dir) = p["manifest_path"]
                .as_str()
                .and_then(|m| Path::new(m).parent())
            {
                dirs.insert(name.to_string(), dir.to_path_buf());
            }
        }
    }
    let mut deps = BTreeMap::new();
    for node in meta["resolve"]["nodes"].as_array().into_iter().flatten() {
        let name = name_of(node["id"].as_str().unwrap_or_default());
        // Dev-dependencies (a test's or an example's) are not what a dependent links.
        let d: Vec<String> = node["deps"]
            .as_array()
            .into_iter()
            .flatten()
            .filter(|d| {
                d["dep_kinds"]
                    .as_array()
                    .is_none_or(|k| k.iter().any(|k| k["kind"] != "dev"))
            })
            .map(|d| name_of(d["pkg"].as_str().unwrap_or_default()))
            .collect();
        deps.entry(name).or_insert_with(Vec::new).extend(d);
    }
    Ok(Graph {
        members,
        deps,
        dirs,
    })
}

impl Graph {
    /// Every package `root` depends on, directly or not.
    pub fn closure(&self, root: &str) -> BTreeSet<String> {
        let mut seen = BTreeSet::new();
        let mut todo = vec![root.to_string()];
        while let Some(p) = todo.pop() {
            for d in self.deps.get(&p).into_iter().flatten() {
                if seen.insert(d.clone()) {
                    todo.push(d.clone());
                }
            }
        }
        seen
    }
}

/// Crates an application pulls in and a physics library must not.
const APPLICATION_CRATES: [&str; 8] = [
    "clap",
    "plotters",
    "rayon",
    "zip",
    "libloading",
    "cc",
    "fmi-schema",
    "indicatif",
];

/// The dependency-direction rules on the graph.
pub fn dependency_rules(g: &Graph) -> Vec<Violation> {
    let mut v = Vec::new();
    let mut must_not = |rule: &'static str, krate: &str, dep: &str, why: &str| {
        if g.members.contains(krate) && g.closure(krate).contains(dep) {
            v.push(Violation {
                rule,
                what: format!("`{krate}` depends on `{dep}`: {why}"),
            });
        }
    };
    for app in APPLICATION_CRATES {
        must_not(
            "plant-physics-only",
            "quadrotor-plant",
            app,
            "the plant library carries physics dependencies only",
        );
    }
    must_not(
        "plant-knows-no-controller",
        "quadrotor-plant",
        "ftsta-control",
        "the plant knows the controller only through the FMU's variables",
    );
    for host in ["fmi-import", "cosim"] {
        must_not(
            "host-meets-controller-through-fmu",
            host,
            "ftsta-control",
            "the simulation library meets the controller only through FMU variables",
        );
    }
    for m in &g.members {
        if m != "fmi-import" && g.closure("fmi-import").contains(m) {
            must_not(
                "import-knows-no-model",
                "fmi-import",
                m,
                "FMU import knows no model",
            );
        }
    }
    // The one reference-signal implementation serves the host and Reference.fmu alike only
    // while it stands on neither.
    for m in g.members.iter().filter(|m| *m != "reference-signal") {
        must_not(
            "signals-stand-alone",
            "reference-signal",
            m,
            "the reference signals the host and the Reference FMU share depend on no workspace crate",
        );
    }
    must_not(
        "method-apart-from-fmi",
        "ftsta-control",
        "fmi2-export",
        "the control method knows no FMI",
    );
    must_not(
        "method-apart-from-fmi",
        "fmi2-export",
        "ftsta-control",
        "the export layer knows no quadrotor",
    );
    // A crate that links an FMU's binary links its exports (global symbols): three FMUs in one
    // program would define every fmi2* function three times.
    let binaries: Vec<&String> = g.members.iter().filter(|m| is_fmu_binary(m)).collect();
    for m in &g.members {
        for f in &binaries {
            if g.deps.get(m).is_some_and(|d| d.contains(f)) {
                v.push(Violation {
                    rule: "no-crate-links-an-fmu-binary",
                    what: format!(
                        "`{m}` depends on the FMU binary `{f}`: it would link its fmi2*/fmi3* exports"
                    ),
                });
            }
        }
    }
    v
}

/// An FMU's binary crate: the cdylib with the C functions over an FMU crate's table.
fn is_fmu_binary(package: &str) -> bool {
    package.starts_with("fmu-") && package.ends_with("-cdylib")
}

/// The export macros, whose expansion is the `#[no_mangle]` C functions.
const EXPORT_MACROS: [&str; 2] = ["fmi2_export_cs!(", "fmi3_export_cs!("];

/// No non-test source file outside an FMU binary crate (`fmu-*/cdylib/`) invokes an export
/// macro; the export layer's own documentation and tests may (and this check names them).
pub fn exports_rule(files: &[(String, String)]) -> Vec<Violation> {
    files
        .iter()
        .filter(|(p, _)| {
            p.ends_with(".rs")
                && !is_test_path(p)
                && !p.starts_with("fmi2-export/")
                && p != "xtask/src/layout.rs"
                && !(p.starts_with("fmu-") && p.contains("/cdylib/"))
        })
        .flat_map(|(p, text)| {
            text.lines()
                .enumerate()
                .filter(|(_, l)| {
                    let code = l.split("//").next().unwrap_or("");
                    EXPORT_MACROS.iter().any(|m| code.contains(m))
                })
                .map(move |(i, _)| Violation {
                    rule: "exports-in-the-cdylib-alone",
                    what: format!(
                        "{p}:{}: invokes an export macro outside an FMU's cdylib crate",
                        i + 1
                    ),
                })
        })
        .collect()
}

/// Lines of `text` that count: all of them, less a trailing `#[cfg(test)]` module.
pub fn counted_lines(text: &str) -> usize {
    let lines: Vec<&str> = text.lines().collect();
    let test_start = lines.windows(2).position(|w| {
        w[0].trim() == "#[cfg(test)]" && w[1].starts_with("mod ") && w[1].trim_end().ends_with('{')
    });
    test_start.unwrap_or(lines.len())
}

/// Whether a tracked path is test code (integration tests, benches, fuzz corpora).
fn is_test_path(path: &str) -> bool {
    path.split('/')
        .any(|part| part == "tests" || part == "benches")
}

/// Non-test `.rs` files over [`MAX_LINES`].
pub fn file_size_rule(files: &[(String, String)]) -> Vec<Violation> {
    files
        .iter()
        .filter(|(p, _)| p.ends_with(".rs") && !is_test_path(p))
        .filter_map(|(p, text)| {
            let n = counted_lines(text);
            (n > MAX_LINES).then(|| Violation {
                rule: "file-size",
                what: format!("{p}: {n} lines of non-test code (at most {MAX_LINES})"),
            })
        })
        .collect()
}

/// The module path of a source file below `src/` (`a/b.rs` and `a/b/mod.rs` → `[a, b]`;
/// `lib.rs`, `main.rs` → `[]`).
fn module_of(rel: &str) -> Vec<String> {
    let mut parts: Vec<String> = rel.split('/').map(str::to_string).collect();
    let last = parts.pop().unwrap_or_default();
    let stem = last.trim_end_matches(".rs");
    if !matches!(stem, "mod" | "lib" | "main") {
        parts.push(stem.to_string());
    }
    parts
}

/// The modules a file names through `crate::a::b` and `super::x` paths, each cut to the longest
/// prefix that is a file of the crate.
fn referenced_modules(
    text: &str,
    here: &[String],
    files: &BTreeSet<Vec<String>>,
) -> BTreeSet<Vec<String>> {
    let mut out = BTreeSet::new();
    let ident = |c: char| c.is_ascii_alphanumeric() || c == '_';
    let mut resolve = |mut path: Vec<String>, rest: &str| {
        for seg in rest.split("::") {
            let seg: String = seg.chars().take_while(|&c| ident(c)).collect();
            if seg.is_empty() {
                break;
            }
            path.push(seg);
        }
        while !path.is_empty() && !files.contains(&path) {
            path.pop();
        }
        out.insert(path);
    };
    for code in text.lines().map(|l| l.split("//").next().unwrap_or("")) {
        let mut rest = code;
        while let Some(i) = rest.find("crate::") {
            let before = rest[..i].chars().last();
            let tail = &rest[i + "crate::".len()..];
            if !before.is_some_and(ident) {
                resolve(Vec::new(), tail);
            }
            rest = tail;
        }
        let mut rest = code;
        while let Some(i) = rest.find("super::") {
            let before = rest[..i].chars().last();
            let mut tail = &rest[i + "super::".len()..];
            if !before.is_some_and(ident) {
                let mut base = here.to_vec();
                base.pop();
                while let Some(t) = tail.strip_prefix("super::") {
                    base.pop();
                    tail = t;
                }
                resolve(base, tail);
            }
            rest = tail;
        }
    }
    out
}

/// Import circles between the files of each crate: a cycle of `crate::`/`super::` references
/// among files none of which is the parent module of the next.
pub fn import_circle_rule(files: &[(String, String)], crate_dirs: &[String]) -> Vec<Violation> {
    let mut v = Vec::new();
    for dir in crate_dirs {
        let prefix = format!("{dir}/src/");
        let sources: Vec<(Vec<String>, &String, &String)> = files
            .iter()
            .filter_map(|(p, t)| {
                let rel = p.strip_prefix(&prefix)?;
                (rel.ends_with(".rs") && !rel.starts_with("bin/")).then(|| (module_of(rel), p, t))
            })
            .collect();
        let modules: BTreeSet<Vec<String>> = sources.iter().map(|s| s.0.clone()).collect();
        let mut edges: BTreeMap<Vec<String>, BTreeSet<Vec<String>>> = BTreeMap::new();
        for (m, _, text) in &sources {
            for r in referenced_modules(text, m, &modules) {
                // A module and its ancestors see each other's items by design (`super::*`,
                // `pub use child::*`): only edges between files apart count.
                if r != *m && !r.starts_with(m) && !m.starts_with(&r) {
                    edges.entry(m.clone()).or_default().insert(r);
                }
            }
        }
        let path_of = |m: &Vec<String>| {
            sources
                .iter()
                .find(|s| &s.0 == m)
                .map(|s| s.1.clone())
                .unwrap_or_default()
        };
        let mut reported = BTreeSet::new();
        for (a, outs) in &edges {
            for b in outs {
                if a < b && edges.get(b).is_some_and(|o| o.contains(a)) && reported.insert((a, b)) {
                    v.push(Violation {
                        rule: "no-import-circle",
                        what: format!("{} and {} import each other", path_of(a), path_of(b)),
                    });
                }
            }
        }
    }
    v
}

/// Tracked files that name what a clone does not have.
pub fn stands_alone_rule(files: &[(String, String)]) -> Vec<Violation> {
    // Spelled from parts so that this file does not itself match what it looks for.
    let folder = "shared";
    let shared = [format!("../{folder}"), format!("/work/{folder}")];
    let shared = &shared;
    files
        .iter()
        .filter(|(p, _)| p != "xtask/src/layout.rs")
        .flat_map(|(p, text)| {
            text.lines().enumerate().filter_map(move |(i, line)| {
                shared
                    .iter()
                    .find(|s| line.contains(*s))
                    .map(|s| Violation {
                        rule: "stands-alone",
                        what: format!("{p}:{}: refers to `{s}`", i + 1),
                    })
            })
        })
        .collect()
}

/// The tracked text files of the work tree, with their contents.
pub fn tracked_files() -> Result<Vec<(String, String)>, String> {
    let root = crate::root();
    let out = Command::new("git")
        .current_dir(&root)
        .args(["ls-files", "-z"])
        .output()
        .map_err(|e| format!("cannot run git ls-files: {e}"))?;
    if !out.status.success() {
        return Err(String::from_utf8_lossy(&out.stderr).into_owned());
    }
    Ok(out
        .stdout
        .split(|&b| b == 0)
        .filter(|p| !p.is_empty())
        .filter_map(|p| {
            let p = String::from_utf8_lossy(p).into_owned();
            // Binary and deleted files are not text to check.
            let text = std::fs::read_to_string(root.join(&p)).ok()?;
            Some((p, text))
        })
        .collect())
}

/// Every rule over the work tree.
pub fn check() -> Result<Vec<Violation>, String> {
    let g = graph()?;
    let files = tracked_files()?;
    let root = crate::root();
    let crate_dirs: Vec<String> = g
        .dirs
        .values()
        .filter_map(|d| d.strip_prefix(&root).ok())
        .map(|d| d.to_string_lossy().into_owned())
        .collect();
    let mut v = dependency_rules(&g);
    v.extend(file_size_rule(&files));
    v.extend(import_circle_rule(&files, &crate_dirs));
    v.extend(stands_alone_rule(&files));
    v.extend(exports_rule(&files));
    Ok(v)
}

/// `cargo xtask layout`: prints every violation; fails on any rule not in [`PENDING`].
pub fn run_layout(args: &[String]) -> Result<(), String> {
    if let Some(a) = args.first() {
        return Err(format!(
            "unexpected argument `{a}` (usage: cargo xtask layout)"
        ));
    }
    let violations = check()?;
    let (pending, failing): (Vec<_>, Vec<_>) =
        violations.iter().partition(|v| PENDING.contains(&v.rule));
    for v in &pending {
        println!("pending  {}: {}", v.rule, v.what);
    }
    for v in &failing {
        println!("FAIL     {}: {}", v.rule, v.what);
    }
    if failing.is_empty() {
        println!(
            "layout: every rule holds ({} pending: {})",
            pending.len(),
            PENDING.join(", ")
        );
        Ok(())
    } else {
        Err(format!("{} layout rule(s) broken", failing.len()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn file(p: &str, t: &str) -> (String, String) {
        (p.to_string(), t.to_string())
    }

    #[test]
    fn the_dependency_rules_hold_or_are_pending() {
        let g = graph().expect("cargo metadata runs");
        assert!(
            g.closure("quadrotor-plant").contains("rapier3d-f64"),
            "the graph was read: {:?}",
            g.members
        );
        let broken: Vec<_> = dependency_rules(&g)
            .into_iter()
            .filter(|v| !PENDING.contains(&v.rule))
            .collect();
        assert!(broken.is_empty(), "{broken:#?}");
    }

    #[test]
    fn a_trailing_test_module_does_not_count() {
        let text = "fn a() {}\nfn b() {}\n#[cfg(test)]\nmod tests {\n    fn c() {}\n}\n";
        assert_eq!(counted_lines(text), 2);
        assert_eq!(counted_lines("fn a() {}\n"), 1);
        let long = "x\n".repeat(MAX_LINES + 1);
        let v = file_size_rule(&[file("k/src/big.rs", &long), file("k/tests/big.rs", &long)]);
        assert_eq!(v.len(), 1, "{v:?}");
        assert!(v[0].what.starts_with("k/src/big.rs: 1001 lines"), "{v:?}");
    }

    #[test]
    fn an_import_circle_between_siblings_is_found_and_parent_child_is_not() {
        let files = [
            file("k/src/lib.rs", "mod a;\nmod b;\npub use a::*;\n"),
            file("k/src/a.rs", "use crate::b::thing;\n"),
            file("k/src/b.rs", "use crate::a::other;\nuse super::x;\n"),
            file("k/src/c/mod.rs", "mod d;\npub use d::*;\n"),
            file("k/src/c/d.rs", "use super::*;\n"),
        ];
        let v = import_circle_rule(&files, &["k".to_string()]);
        assert_eq!(v.len(), 1, "{v:?}");
        assert_eq!(v[0].what, "k/src/a.rs and k/src/b.rs import each other");
    }

    #[test]
    fn an_export_macro_outside_a_cdylib_crate_is_found() {
        let call = "fmi2_export::fmi2_export_cs!(M);\n";
        let v = exports_rule(&[
            file("fmu-a/src/lib.rs", &format!("// {call}pub mod m;\n{call}")),
            file("fmu-a/cdylib/src/lib.rs", call),
            file("fmu-a/tests/t.rs", call),
        ]);
        assert_eq!(v.len(), 1, "{v:?}");
        assert_eq!(
            v[0].what,
            "fmu-a/src/lib.rs:3: invokes an export macro outside an FMU's cdylib crate"
        );
    }

    #[test]
    fn references_outside_the_repository_are_found() {
        let v = stands_alone_rule(&[
            file(
                "docs/a.md",
                &format!("see ../{}/paper.md\nfine\n", "shared"),
            ),
            file("docs/b.md", "nothing here\n"),
        ]);
        assert_eq!(v.len(), 1);
        assert_eq!(
            v[0].what,
            format!("docs/a.md:1: refers to `../{}`", "shared")
        );
    }

    #[test]
    fn the_work_tree_keeps_every_rule_not_pending() {
        let broken: Vec<_> = check()
            .expect("the checks run")
            .into_iter()
            .filter(|v| !PENDING.contains(&v.rule))
            .collect();
        assert!(broken.is_empty(), "{broken:#?}");
    }
}
