//! The architecture as a test: the file-level dependency graph of `src/` has no cycle, and
//! no layer names one above it (ARCHITECTURE.md).
//!
//! Plain Rust over the source text, no parser crate: comments and string/char literals are
//! blanked, then every path that starts at `crate::`, `super::`, `self::` (and `wetjam::` in
//! the binary, a declared submodule's name, or at the crate root a top-level module's name)
//! is resolved, with `use` groups (`use crate::{a::B, c::{D, E}}`) expanded, to the file
//! that defines the longest prefix of it; the crate root's `pub use` re-exports
//! (`crate::System`) are followed to the file they name. Files are found as rustc finds
//! them, from `mod x;` declarations; a declaration is not a dependency. Items under
//! `#[cfg(test)]` (unit tests) are skipped: they may set up a case with any layer.

use std::collections::{BTreeMap, BTreeSet};
use std::fs;
use std::path::{Path, PathBuf};

/// The layers from the bottom up: a file may name files of its own layer and of the rows
/// below it; layers in one row must not name each other. A layer is the first segment of
/// a file's module path (`engine::parallel::tune` is in `engine`); every file of the binary
/// (`main.rs`, `cli.rs`) is in `cli`. `report` reads a run's tables and is called by the
/// protocol's last step, so it sits below `protocol`.
const LAYERS: &[&[&str]] = &[
    &["engine"],
    &["measure", "io"],
    &["scene"],
    &["report"],
    &["protocol"],
    &["bench"],
    &["cli"],
];

/// Inside the engine: files that name only files of the listed groups (by module path
/// prefix). The base is what the law needs; the parallel machinery lays out and times
/// sweeps over the neighbour list and never names the force loop or the system.
const ENGINE_GROUPS: &[(&str, &[&str], &[&str])] = &[
    (
        "base",
        &[
            "engine::params",
            "engine::rng",
            "engine::law",
            "engine::space",
            "engine::state",
        ],
        &[],
    ),
    (
        "parallel",
        &["engine::parallel"],
        &["base", "engine::neighbor"],
    ),
];

#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
enum Krate {
    Lib,
    Bin,
}

/// A source file: its crate and module path (`["engine", "system"]`).
#[derive(Debug, Clone, PartialEq, Eq, PartialOrd, Ord)]
struct Module {
    krate: Krate,
    path: Vec<String>,
}

impl Module {
    fn name(&self) -> String {
        match (self.krate, self.path.is_empty()) {
            (Krate::Lib, true) => "lib".into(),
            (Krate::Bin, true) => "main".into(),
            _ => self.path.join("::"),
        }
    }

    fn layer(&self) -> Option<&str> {
        match self.krate {
            Krate::Bin => Some("cli"),
            Krate::Lib => self.path.first().map(String::as_str),
        }
    }
}

#[derive(Debug, Clone, PartialEq)]
enum Tok {
    Ident(String),
    Punct(char),
    PathSep,
}

/// Blank comments, string, byte-string, raw-string and char literals (lifetimes kept).
fn strip(src: &str) -> String {
    let c: Vec<char> = src.chars().collect();
    let mut out = String::with_capacity(src.len());
    let mut i = 0;
    while i < c.len() {
        let at = |k: usize| c.get(k).copied().unwrap_or('\0');
        if c[i] == '/' && at(i + 1) == '/' {
            while i < c.len() && c[i] != '\n' {
                i += 1;
            }
        } else if c[i] == '/' && at(i + 1) == '*' {
            let mut depth = 0;
            while i < c.len() {
                if c[i] == '/' && at(i + 1) == '*' {
                    depth += 1;
                    i += 2;
                } else if c[i] == '*' && at(i + 1) == '/' {
                    depth -= 1;
                    i += 2;
                    if depth == 0 {
                        break;
                    }
                } else {
                    i += 1;
                }
            }
            out.push(' ');
        } else if (c[i] == 'r' || (c[i] == 'b' && at(i + 1) == 'r'))
            && !ident_char(if i > 0 { c[i - 1] } else { ' ' })
            && {
                let mut k = i + if c[i] == 'b' { 2 } else { 1 };
                while at(k) == '#' {
                    k += 1;
                }
                at(k) == '"'
            }
        {
            let mut k = i + if c[i] == 'b' { 2 } else { 1 };
            let mut hashes = 0;
            while at(k) == '#' {
                hashes += 1;
                k += 1;
            }
            k += 1;
            loop {
                if k >= c.len() {
                    break;
                }
                if c[k] == '"' && (1..=hashes).all(|h| at(k + h) == '#') {
                    k += 1 + hashes;
                    break;
                }
                k += 1;
            }
            i = k;
            out.push_str("\"\"");
        } else if c[i] == '"' {
            i += 1;
            while i < c.len() && c[i] != '"' {
                i += if c[i] == '\\' { 2 } else { 1 };
            }
            i += 1;
            out.push_str("\"\"");
        } else if c[i] == '\'' {
            // a char literal ('a', '\n', '\u{..}') or a lifetime ('a, 'static)
            if at(i + 1) == '\\' {
                let mut k = i + 3;
                while k < c.len() && c[k] != '\'' {
                    k += 1;
                }
                i = k + 1;
                out.push_str("' '");
            } else if at(i + 2) == '\'' {
                i += 3;
                out.push_str("' '");
            } else {
                out.push(c[i]);
                i += 1;
            }
        } else {
            out.push(c[i]);
            i += 1;
        }
    }
    out
}

fn ident_char(c: char) -> bool {
    c.is_alphanumeric() || c == '_'
}

fn tokens(src: &str) -> Vec<Tok> {
    let c: Vec<char> = strip(src).chars().collect();
    let mut out = Vec::new();
    let mut i = 0;
    while i < c.len() {
        if ident_char(c[i]) {
            let s = i;
            while i < c.len() && ident_char(c[i]) {
                i += 1;
            }
            let word: String = c[s..i].iter().collect();
            out.push(Tok::Ident(word.trim_start_matches("r#").to_string()));
        } else if c[i] == ':' && c.get(i + 1) == Some(&':') {
            out.push(Tok::PathSep);
            i += 2;
        } else {
            if !c[i].is_whitespace() {
                out.push(Tok::Punct(c[i]));
            }
            i += 1;
        }
    }
    out
}

/// What one file declares and names.
#[derive(Default)]
struct Parsed {
    /// `mod x;` of the file itself (not of inline modules in it).
    children: Vec<String>,
    /// `#[cfg(test)] mod x;` of the file itself: unit tests in a file of their own.
    test_children: Vec<String>,
    /// Every absolute path named, with the name it binds (`use a::B as C` binds `C`).
    paths: Vec<(Vec<String>, Option<String>)>,
    /// `true` for paths inside a `use` item at the file's top level.
    top_use: Vec<bool>,
}

struct Scanner<'a> {
    t: &'a [Tok],
    krate: Krate,
    /// Names that start a relative path, with the absolute path each stands for: the
    /// file's declared submodules and the names its `use` items bind.
    roots: BTreeMap<String, Vec<String>>,
}

impl Scanner<'_> {
    fn ident(&self, i: usize) -> Option<&str> {
        match self.t.get(i) {
            Some(Tok::Ident(s)) => Some(s),
            _ => None,
        }
    }

    fn is(&self, i: usize, p: char) -> bool {
        self.t.get(i) == Some(&Tok::Punct(p))
    }

    fn sep(&self, i: usize) -> bool {
        self.t.get(i) == Some(&Tok::PathSep)
    }

    /// The index past the balanced group opening at `i` (`{`, `(` or `[`).
    fn skip_group(&self, mut i: usize) -> usize {
        let mut depth = 0i32;
        while i < self.t.len() {
            match self.t[i] {
                Tok::Punct('{' | '(' | '[') => depth += 1,
                Tok::Punct('}' | ')' | ']') => {
                    depth -= 1;
                    if depth == 0 {
                        return i + 1;
                    }
                }
                _ => {}
            }
            i += 1;
        }
        i
    }

    /// The index past the item starting at `i`: up to its `;` or its body's closing brace.
    fn skip_item(&self, mut i: usize) -> usize {
        while i < self.t.len() {
            match self.t[i] {
                Tok::Punct(';') => return i + 1,
                Tok::Punct('{') => return self.skip_group(i),
                Tok::Punct('(' | '[') => i = self.skip_group(i),
                _ => i += 1,
            }
        }
        i
    }

    /// Parse the use tree at `i` under `prefix`, pushing every leaf path; the index past it.
    fn tree(
        &self,
        mut i: usize,
        mut prefix: Vec<String>,
        out: &mut Vec<(Vec<String>, Option<String>)>,
    ) -> usize {
        loop {
            match self.t.get(i) {
                Some(Tok::Punct('{')) => {
                    i += 1;
                    while !self.is(i, '}') && i < self.t.len() {
                        i = self.tree(i, prefix.clone(), out);
                        if self.is(i, ',') {
                            i += 1;
                        }
                    }
                    return i + 1;
                }
                Some(Tok::Punct('*')) => {
                    out.push((prefix, None));
                    return i + 1;
                }
                Some(Tok::Ident(s)) => {
                    match s.as_str() {
                        "super" => {
                            prefix.pop();
                        }
                        "self" if !self.sep(i + 1) => {} // `use a::{self, b}`
                        _ => prefix.push(s.clone()),
                    }
                    i += 1;
                    if self.sep(i) {
                        i += 1;
                        continue;
                    }
                    let mut bind = prefix.last().cloned();
                    if self.ident(i) == Some("as") {
                        bind = self.ident(i + 1).map(str::to_string);
                        i += 2;
                    }
                    out.push((prefix, bind));
                    return i;
                }
                _ => {
                    out.push((prefix, None));
                    return i;
                }
            }
        }
    }

    /// The absolute module path a path starting at `i` is relative to, if it is one.
    fn start(&self, i: usize, here: &[String]) -> Option<(Vec<String>, usize)> {
        if i > 0 && self.sep(i - 1) {
            return None;
        }
        let word = self.ident(i)?;
        if !self.sep(i + 1) {
            return None;
        }
        match word {
            "crate" => Some((vec![], i + 2)),
            "wetjam" if self.krate == Krate::Bin => Some((vec!["<lib>".into()], i + 2)),
            "self" => Some((here.to_vec(), i + 2)),
            "super" => {
                let mut p = here.to_vec();
                p.pop();
                Some((p, i + 2))
            }
            w => self.roots.get(w).map(|p| (p.clone(), i + 2)),
        }
    }

    fn scan(&self, file_module: &[String]) -> Parsed {
        let mut p = Parsed::default();
        // inline modules: (name, brace depth at which it closes)
        let mut stack: Vec<(String, i32)> = Vec::new();
        let mut depth = 0i32;
        let mut i = 0;
        while i < self.t.len() {
            let here: Vec<String> = file_module
                .iter()
                .cloned()
                .chain(stack.iter().map(|(n, _)| n.clone()))
                .collect();
            // #[cfg(test)] item: skipped whole
            if self.is(i, '#')
                && self.is(i + 1, '[')
                && self.ident(i + 2) == Some("cfg")
                && self.is(i + 3, '(')
                && self.ident(i + 4) == Some("test")
                && self.is(i + 5, ')')
                && self.is(i + 6, ']')
            {
                if stack.is_empty() && self.ident(i + 7) == Some("mod") && self.is(i + 9, ';') {
                    if let Some(name) = self.ident(i + 8) {
                        p.test_children.push(name.to_string());
                    }
                }
                i = self.skip_item(i + 7);
                continue;
            }
            match &self.t[i] {
                Tok::Punct('{') => {
                    depth += 1;
                    i += 1;
                    continue;
                }
                Tok::Punct('}') => {
                    depth -= 1;
                    if stack.last().is_some_and(|&(_, d)| d == depth) {
                        stack.pop();
                    }
                    i += 1;
                    continue;
                }
                Tok::Ident(w) if w == "mod" && (i == 0 || !self.sep(i - 1)) => {
                    if let Some(name) = self.ident(i + 1) {
                        if self.is(i + 2, ';') {
                            if stack.is_empty() {
                                p.children.push(name.to_string());
                            }
                            i += 3;
                            continue;
                        }
                        if self.is(i + 2, '{') {
                            stack.push((name.to_string(), depth));
                            depth += 1;
                            i += 3;
                            continue;
                        }
                    }
                }
                Tok::Ident(w) if w == "use" => {
                    let at_top = stack.is_empty() && depth == 0;
                    let mut j = i + 1;
                    if self.sep(j) {
                        j += 1; // `use ::std::…`: external
                        i = self.skip_item(j);
                        continue;
                    }
                    let before = p.paths.len();
                    if let Some((base, k)) = self.start(j, &here) {
                        let end = self.tree(k, base, &mut p.paths);
                        p.top_use.resize(before, false);
                        p.top_use.resize(p.paths.len(), at_top);
                        i = end;
                        continue;
                    }
                    if self.is(j, '{') {
                        // `use {crate::a, super::b}` is not written here; skip
                        j = self.skip_group(j);
                    }
                    i = j;
                    continue;
                }
                _ => {}
            }
            if let Some((mut path, mut k)) = self.start(i, &here) {
                while let Some(w) = self.ident(k) {
                    if w == "super" {
                        path.pop();
                    } else if w != "self" {
                        path.push(w.to_string());
                    }
                    k += 1;
                    if !self.sep(k) {
                        break;
                    }
                    k += 1;
                }
                p.paths.push((path, None));
                p.top_use.push(false);
                i = k;
                continue;
            }
            i += 1;
        }
        p
    }
}

struct Graph {
    files: BTreeMap<Module, PathBuf>,
    edges: BTreeMap<Module, BTreeSet<Module>>,
    /// Files of unit tests (`#[cfg(test)] mod x;`): skipped as their items are.
    test_files: BTreeSet<PathBuf>,
}

fn module_file(src: &Path, dir: &Path, name: &str) -> Option<PathBuf> {
    [
        dir.join(format!("{name}.rs")),
        dir.join(name).join("mod.rs"),
    ]
    .into_iter()
    .find(|p| src.join(p).is_file())
}

fn build(src: &Path) -> Graph {
    // (module, file relative to src, directory its `mod x;` resolve in)
    let mut todo = vec![
        (
            Module {
                krate: Krate::Lib,
                path: vec![],
            },
            PathBuf::from("lib.rs"),
            PathBuf::new(),
        ),
        (
            Module {
                krate: Krate::Bin,
                path: vec![],
            },
            PathBuf::from("main.rs"),
            PathBuf::new(),
        ),
    ];
    let mut files = BTreeMap::new();
    let mut test_files = BTreeSet::new();
    let mut parsed = BTreeMap::new();
    // top-level module names of the library, for its root's re-exports
    let lib_src = fs::read_to_string(src.join("lib.rs")).expect("src/lib.rs");
    let lib_top: BTreeSet<String> = {
        let t = tokens(&lib_src);
        let s = Scanner {
            t: &t,
            krate: Krate::Lib,
            roots: BTreeMap::new(),
        };
        s.scan(&[]).children.into_iter().collect()
    };
    while let Some((m, rel, dir)) = todo.pop() {
        let text = fs::read_to_string(src.join(&rel))
            .unwrap_or_else(|e| panic!("src/{}: {e}", rel.display()));
        let t = tokens(&text);
        let scan = |roots| {
            Scanner {
                t: &t,
                krate: m.krate,
                roots,
            }
            .scan(&m.path)
        };
        // three passes: the submodules; the names `use` binds; every path
        let children = scan(BTreeMap::new()).children;
        let mut roots: BTreeMap<String, Vec<String>> = children
            .iter()
            .map(|c| (c.clone(), m.path.iter().chain([c]).cloned().collect()))
            .collect();
        for (path, bind) in scan(roots.clone()).paths {
            if let Some(b) = bind {
                roots.entry(b).or_insert(path);
            }
        }
        let p = scan(roots);
        for child in &p.children {
            let f = module_file(src, &dir, child)
                .unwrap_or_else(|| panic!("src/{}: `mod {child};` has no file", rel.display()));
            let mut cm = m.clone();
            cm.path.push(child.clone());
            let cdir = dir.join(child);
            todo.push((cm, f, cdir));
        }
        for child in &p.test_children {
            let f = module_file(src, &dir, child)
                .unwrap_or_else(|| panic!("src/{}: `mod {child};` has no file", rel.display()));
            test_files.insert(f);
        }
        files.insert(m.clone(), rel);
        parsed.insert(m, p);
    }
    // the library root's re-exports: bound name -> absolute path
    let lib = Module {
        krate: Krate::Lib,
        path: vec![],
    };
    let reexports: BTreeMap<String, Vec<String>> = {
        let p = &parsed[&lib];
        p.paths
            .iter()
            .zip(&p.top_use)
            .filter(|(_, &top)| top)
            .filter_map(|((path, bind), _)| Some((bind.clone()?, path.clone())))
            .filter(|(b, _)| !lib_top.contains(b))
            .collect()
    };
    let resolve = |from: Krate, path: &[String]| -> Option<Module> {
        let (krate, mut path) = match path.first().map(String::as_str) {
            Some("<lib>") => (Krate::Lib, path[1..].to_vec()),
            _ => (from, path.to_vec()),
        };
        for _ in 0..4 {
            if krate == Krate::Lib {
                if let Some(first) = path.first() {
                    if !lib_top.contains(first) {
                        if let Some(target) = reexports.get(first) {
                            path = target.iter().chain(&path[1..]).cloned().collect();
                            continue;
                        }
                    }
                }
            }
            break;
        }
        (0..=path.len())
            .rev()
            .map(|n| Module {
                krate,
                path: path[..n].to_vec(),
            })
            .find(|m| files.contains_key(m))
    };
    let mut edges: BTreeMap<Module, BTreeSet<Module>> = BTreeMap::new();
    for (m, p) in &parsed {
        let e = edges.entry(m.clone()).or_default();
        for (path, _) in &p.paths {
            if let Some(to) = resolve(m.krate, path) {
                // the library root is only a facade: naming it means naming what it re-exports
                if &to != m && !(to.krate == Krate::Lib && to.path.is_empty()) {
                    e.insert(to);
                }
            }
        }
    }
    Graph {
        files,
        edges,
        test_files,
    }
}

/// One cycle of the graph, if there is one (depth-first search).
fn find_cycle(edges: &BTreeMap<Module, BTreeSet<Module>>) -> Option<Vec<Module>> {
    #[derive(Clone, Copy, PartialEq)]
    enum Mark {
        New,
        Open,
        Done,
    }
    let mut mark: BTreeMap<&Module, Mark> = edges.keys().map(|k| (k, Mark::New)).collect();
    fn visit<'a>(
        m: &'a Module,
        edges: &'a BTreeMap<Module, BTreeSet<Module>>,
        mark: &mut BTreeMap<&'a Module, Mark>,
        stack: &mut Vec<&'a Module>,
    ) -> Option<Vec<Module>> {
        mark.insert(m, Mark::Open);
        stack.push(m);
        for to in edges.get(m).into_iter().flatten() {
            match mark.get(to).copied().unwrap_or(Mark::Done) {
                Mark::Open => {
                    let at = stack.iter().position(|s| *s == to).unwrap();
                    let mut cyc: Vec<Module> = stack[at..].iter().map(|m| (*m).clone()).collect();
                    cyc.push(to.clone());
                    return Some(cyc);
                }
                Mark::New => {
                    if let Some(c) = visit(to, edges, mark, stack) {
                        return Some(c);
                    }
                }
                Mark::Done => {}
            }
        }
        stack.pop();
        mark.insert(m, Mark::Done);
        None
    }
    let keys: Vec<&Module> = edges.keys().collect();
    for k in keys {
        if mark[k] == Mark::New {
            if let Some(c) = visit(k, edges, &mut mark, &mut Vec::new()) {
                return Some(c);
            }
        }
    }
    None
}

fn graph() -> Graph {
    build(&Path::new(env!("CARGO_MANIFEST_DIR")).join("src"))
}

fn rank(layer: &str) -> Option<usize> {
    LAYERS.iter().position(|row| row.contains(&layer))
}

/// A cycle of `g`, named by its files.
fn cycle(g: &Graph) -> Option<String> {
    let c = find_cycle(&g.edges)?;
    let names: Vec<String> = c
        .iter()
        .map(|m| format!("src/{}", g.files[m].display()))
        .collect();
    Some(names.join(" -> "))
}

/// Every edge from a layer to one above it (or beside it in its row).
fn layer_breaches(g: &Graph) -> Vec<String> {
    let mut bad = Vec::new();
    for (from, tos) in &g.edges {
        let Some(lf) = from.layer() else { continue }; // the library root
        let Some(rf) = rank(lf) else {
            bad.push(format!(
                "src/{}: layer `{lf}` is not in LAYERS",
                g.files[from].display()
            ));
            continue;
        };
        for to in tos {
            let Some(lt) = to.layer() else { continue };
            let rt = rank(lt).unwrap_or(usize::MAX);
            if rt > rf || (rt == rf && lt != lf) {
                bad.push(format!(
                    "src/{} ({lf}) names src/{} ({lt})",
                    g.files[from].display(),
                    g.files[to].display()
                ));
            }
        }
    }
    bad
}

/// Every edge from a group of [`ENGINE_GROUPS`] to a file it may not name.
fn engine_breaches(g: &Graph) -> Vec<String> {
    let within = |m: &Module, prefix: &str| {
        let p = m.path.join("::");
        m.krate == Krate::Lib && (p == prefix || p.starts_with(&format!("{prefix}::")))
    };
    let in_group = |m: &Module, name: &str| {
        ENGINE_GROUPS
            .iter()
            .filter(|(n, _, _)| *n == name)
            .any(|(_, members, _)| members.iter().any(|p| within(m, p)))
    };
    let mut bad = Vec::new();
    for (name, _, allowed) in ENGINE_GROUPS {
        for (from, tos) in g.edges.iter().filter(|(m, _)| in_group(m, name)) {
            for to in tos {
                let ok = in_group(to, name)
                    || allowed
                        .iter()
                        .any(|a| in_group(to, a) || (a.contains("::") && within(to, a)));
                if !ok {
                    bad.push(format!(
                        "src/{} ({name}) names src/{}",
                        g.files[from].display(),
                        g.files[to].display()
                    ));
                }
            }
        }
    }
    bad
}

#[test]
fn no_cycle_between_files() {
    if let Some(c) = cycle(&graph()) {
        panic!("dependency cycle between files: {c}");
    }
}

#[test]
fn no_layer_names_one_above_it() {
    let bad = layer_breaches(&graph());
    assert!(bad.is_empty(), "layering broken:\n  {}", bad.join("\n  "));
}

#[test]
fn engine_groups_name_only_what_they_may() {
    let bad = engine_breaches(&graph());
    assert!(
        bad.is_empty(),
        "engine layering broken:\n  {}",
        bad.join("\n  ")
    );
}

/// The scanner itself: a graph it cannot see would pass the tests above vacuously.
#[test]
fn scanner_sees_paths_groups_and_ignores_comments() {
    let src = r##"
        //! [`crate::z`] in a doc comment
        use crate::{a::B, c::{d::E, F as G}};
        use super::h;
        mod inner { use super::super::k; }
        /* crate::y */
        fn f() { let s = "crate::x"; let r = r#"crate::w"#; let c = '"'; crate::m::n(); }
        #[cfg(test)]
        mod tests { use crate::t; }
    "##;
    let t = tokens(src);
    let s = Scanner {
        t: &t,
        krate: Krate::Lib,
        roots: BTreeMap::new(),
    };
    let p = s.scan(&["p".to_string(), "q".to_string()]);
    let paths: BTreeSet<String> = p.paths.iter().map(|(p, _)| p.join("::")).collect();
    let want: BTreeSet<String> = ["a::B", "c::d::E", "c::F", "p::h", "p::k", "m::n"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    assert_eq!(paths, want);
    let g = graph();
    assert!(
        !g.edges.values().flatten().any(|m| m.name() == "lib"),
        "the library root is a facade, never a dependency"
    );
    assert!(g.edges.values().map(BTreeSet::len).sum::<usize>() > 50);
}

/// The checks on a small crate written for them: a cycle through a `use`d module and a
/// parent's child, an engine file naming the protocol, a root re-export followed.
#[test]
fn checks_fail_on_a_crate_that_breaks_them() {
    let dir = std::env::temp_dir().join(format!("wetjam-layers-{}", std::process::id()));
    let files = [
        (
            "lib.rs",
            "pub mod engine;\npub mod protocol;\npub use engine::law::Law;\n",
        ),
        ("main.rs", "fn main() { wetjam::protocol::run(); }\n"),
        ("engine/mod.rs", "pub mod law;\npub mod system;\n"),
        ("engine/law.rs", "pub struct Law;\n"),
        (
            "engine/system.rs",
            "use crate::protocol;\npub fn f() { protocol::run(); }\n",
        ),
        (
            "protocol/mod.rs",
            "mod step;\npub fn run() { step::go(crate::Law); }\n",
        ),
        (
            "protocol/step.rs",
            "pub fn go(_: crate::Law) { crate::engine::system::f(); }\n",
        ),
    ];
    for (f, text) in files {
        let p = dir.join(f);
        fs::create_dir_all(p.parent().unwrap()).unwrap();
        fs::write(p, text).unwrap();
    }
    let g = build(&dir);
    fs::remove_dir_all(&dir).unwrap();
    let c = cycle(&g).expect("a cycle");
    for f in ["engine/system.rs", "protocol/mod.rs", "protocol/step.rs"] {
        assert!(c.contains(f), "{c}");
    }
    let bad = layer_breaches(&g);
    assert_eq!(
        bad,
        ["src/engine/system.rs (engine) names src/protocol/mod.rs (protocol)"],
        "{bad:?}"
    );
    let step = Module {
        krate: Krate::Lib,
        path: vec!["protocol".into(), "step".into()],
    };
    let law = Module {
        krate: Krate::Lib,
        path: vec!["engine".into(), "law".into()],
    };
    assert!(
        g.edges[&step].contains(&law),
        "a root re-export is followed"
    );
}

/// Every source file is a node of the graph, so none escapes the checks above (a file no
/// `mod` reaches, or one the scanner resolves wrongly, would); a file of unit tests
/// (`#[cfg(test)] mod tests;`) is reached and skipped, as unit tests inline are. With `WETJAM_PRINT_GRAPH=1`
/// (`cargo test --test layers every_file -- --nocapture`) it also prints the graph.
#[test]
fn every_file_is_in_the_graph() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let g = graph();
    let seen: BTreeSet<&PathBuf> = g.files.values().chain(&g.test_files).collect();
    let mut stack = vec![src.clone()];
    let mut missing = Vec::new();
    while let Some(dir) = stack.pop() {
        for e in fs::read_dir(&dir).expect("read src/") {
            let p = e.expect("dir entry").path();
            if p.is_dir() {
                stack.push(p);
            } else if p.extension().is_some_and(|x| x == "rs") {
                let rel = p.strip_prefix(&src).expect("under src/").to_path_buf();
                if !seen.contains(&rel) {
                    missing.push(rel.display().to_string());
                }
            }
        }
    }
    assert!(missing.is_empty(), "files outside the graph: {missing:?}");
    if std::env::var_os("WETJAM_PRINT_GRAPH").is_some() {
        for (m, tos) in &g.edges {
            let t: Vec<String> = tos.iter().map(Module::name).collect();
            println!("{} -> {}", m.name(), t.join(" "));
        }
    }
}
