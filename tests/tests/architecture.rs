//! The shape of the workspace, checked on its sources: no module imports a
//! module that imports it back (directly or round a longer loop), and no
//! function outside tests is longer than [`MAX_FUNCTION_LINES`].
//!
//! Modules are files (`a/b.rs`, `a/b/mod.rs` → `a::b`) and inline `mod`
//! blocks are part of their file. An edge A → B is a `use` or a path
//! `crate::…`/`super::…` in A that names B or an item of B. A child module
//! that uses its parent's items and a parent that uses the child's items
//! form a loop like any other (`pub use child::X` counts); the `mod child;`
//! declaration itself does not. Test code (`tests.rs` files, anything
//! after a `#[cfg(test)]` line at the start of a line) is left out.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// The longest function allowed outside tests (lines, signature to closing
/// brace, as rustfmt lays it out).
const MAX_FUNCTION_LINES: usize = 80;

/// The crates' source folders, from the workspace root.
fn crate_sources() -> Vec<PathBuf> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let mut out = Vec::new();
    for entry in std::fs::read_dir(&root).unwrap() {
        let dir = entry.unwrap().path();
        if dir.join("Cargo.toml").is_file() && dir.join("src").is_dir() {
            out.push(dir.join("src"));
        }
    }
    out.sort();
    assert!(out.len() >= 5, "found only {out:?}");
    out
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let p = entry.unwrap().path();
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|e| e == "rs") {
            out.push(p);
        }
    }
}

/// The module path of a source file: `["a", "b"]` for `src/a/b.rs`.
fn module_of(src: &Path, file: &Path) -> Vec<String> {
    let rel = file.strip_prefix(src).unwrap().with_extension("");
    let mut parts: Vec<String> = rel
        .components()
        .map(|c| c.as_os_str().to_string_lossy().into_owned())
        .collect();
    // `main.rs` beside a `lib.rs` is a crate of its own: keep it apart.
    let binary_beside_library = parts == ["main"] && src.join("lib.rs").is_file();
    if !binary_beside_library
        && matches!(
            parts.last().map(String::as_str),
            Some("mod" | "lib" | "main")
        )
    {
        parts.pop();
    }
    parts
}

/// The source without test code and comments.
fn production_code(text: &str) -> String {
    let mut out = String::new();
    let mut lines = text.lines();
    while let Some(line) = lines.next() {
        if line.starts_with("#[cfg(test)]") {
            // A test module declared here is skipped; a test block at the
            // end of the file ends the production code.
            match lines.next() {
                Some(next) if next.trim_end().ends_with(';') => continue,
                _ => break,
            }
        }
        let code = match line.find("//") {
            Some(i) if !line[..i].contains('"') => &line[..i],
            _ => line,
        };
        out.push_str(code);
        out.push('\n');
    }
    out
}

/// Every path a `use` declaration names: `use a::{b, c::{d}}` → `a::b`,
/// `a::c::d`.
fn use_paths(tree: &str, prefix: &str, out: &mut Vec<String>) {
    let tree = tree.trim();
    if let Some(open) = tree.find('{') {
        let Some(close) = tree.rfind('}').filter(|&c| c > open) else {
            return;
        };
        let base = format!("{prefix}{}", &tree[..open]);
        let inner = &tree[open + 1..close];
        let mut depth = 0;
        let mut start = 0;
        for (i, ch) in inner.char_indices() {
            match ch {
                '{' => depth += 1,
                '}' => depth -= 1,
                ',' if depth == 0 => {
                    use_paths(&inner[start..i], &base, out);
                    start = i + 1;
                }
                _ => {}
            }
        }
        use_paths(&inner[start..], &base, out);
    } else if !tree.is_empty() {
        let path = tree.split(" as ").next().unwrap().trim();
        out.push(format!("{prefix}{path}"));
    }
}

/// The paths a file names: its `use` trees and its inline `crate::…` and
/// `super::…` paths.
fn named_paths(code: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut rest = code;
    while let Some(i) = rest.find("use ") {
        let before = rest[..i].chars().last();
        let after = &rest[i + 4..];
        rest = after;
        if before.is_some_and(|c| c.is_alphanumeric() || c == '_') {
            continue;
        }
        if let Some(end) = after.find(';') {
            let tree = after[..end]
                .split_whitespace()
                .collect::<Vec<_>>()
                .join(" ");
            let path_like = |c: char| c.is_alphanumeric() || "_:{},* ".contains(c);
            if tree.chars().all(path_like) {
                use_paths(&normalise_tree(&tree), "", &mut out);
            }
        }
    }
    // Inline paths: `crate::a::f()`, `super::b::X`, `self::c::g()`,
    // `child::h()` (which module they name is decided by the caller).
    let bytes = code.as_bytes();
    let is_ident = |c: u8| c.is_ascii_alphanumeric() || c == b'_';
    let mut i = 0;
    while let Some(k) = code[i..].find("::") {
        let end = i + k;
        let mut start = end;
        while start > 0 && is_ident(bytes[start - 1]) {
            start -= 1;
        }
        let preceded_by_path = start > 0 && bytes[start - 1] == b':';
        if start < end && !preceded_by_path {
            let tail = &code[start..];
            let len = tail
                .find(|c: char| !(c.is_alphanumeric() || c == '_' || c == ':'))
                .unwrap_or(tail.len());
            let path = tail[..len].trim_end_matches(':');
            if path.contains("::") {
                out.push(path.to_string());
            }
        }
        i = end + 2;
    }
    out
}

/// What each module re-exports: module → name → the path it re-exports.
type Reexports = BTreeMap<Vec<String>, BTreeMap<String, String>>;

/// The `pub use` re-exports of a file: (name, path).
fn reexports_of(code: &str) -> Vec<(String, String)> {
    let mut out = Vec::new();
    for start in ["pub use ", "pub(crate) use "] {
        let mut rest = code;
        while let Some(i) = rest.find(start) {
            let after = &rest[i + start.len()..];
            rest = after;
            let Some(end) = after.find(';') else { break };
            let mut paths = Vec::new();
            let tree: String = after[..end]
                .split_whitespace()
                .collect::<Vec<_>>()
                .join(" ");
            use_paths(&normalise_tree(&tree), "", &mut paths);
            for (path, alias) in paths.iter().zip(use_aliases(&tree)) {
                let name = alias.unwrap_or_else(|| path.rsplit("::").next().unwrap().to_string());
                out.push((name, path.clone()));
            }
        }
    }
    out
}

/// The alias of each path of a use tree, in order (`x as y` → `y`).
fn use_aliases(tree: &str) -> Vec<Option<String>> {
    tree.split([',', '{', '}'])
        .filter(|p| !p.trim().is_empty() && !p.trim().ends_with("::"))
        .map(|p| p.split(" as ").nth(1).map(|a| a.trim().to_string()))
        .collect()
}

/// A use tree without spaces but those of ` as `.
fn normalise_tree(tree: &str) -> String {
    tree.replace(" :", ":")
        .replace(": ", ":")
        .replace(", ", ",")
        .replace("{ ", "{")
        .replace(" }", "}")
}

/// The module that defines what a path from module `from` names: the
/// longest module prefix of the path, followed through re-exports.
fn target_module(
    path: &str,
    from: &[String],
    modules: &BTreeSet<Vec<String>>,
    reexports: &Reexports,
) -> Option<Vec<String>> {
    let mut parts = path.split("::").filter(|p| !p.is_empty());
    let mut base: Vec<String> = match parts.next()? {
        "crate" => Vec::new(),
        "self" => from.to_vec(),
        "super" => from[..from.len().checked_sub(1)?].to_vec(),
        first => {
            // A path relative to this module: a child module's name.
            let mut child = from.to_vec();
            child.push(first.to_string());
            if !modules.contains(&child) {
                return None;
            }
            child
        }
    };
    for p in parts {
        if p == "super" {
            base.pop();
            continue;
        }
        let mut next = base.clone();
        next.push(p.to_string());
        if modules.contains(&next) {
            base = next;
            continue;
        }
        if let Some(inner) = reexports.get(&base).and_then(|r| r.get(p)) {
            if inner != path {
                return target_module(inner, &base, modules, reexports);
            }
        }
        break;
    }
    Some(base)
}

/// The strongly connected components of more than one module.
fn loops(edges: &BTreeMap<Vec<String>, BTreeSet<Vec<String>>>) -> Vec<Vec<Vec<String>>> {
    let reach = |from: &Vec<String>| {
        let mut seen = BTreeSet::new();
        let mut stack = vec![from.clone()];
        while let Some(m) = stack.pop() {
            for n in edges.get(&m).into_iter().flatten() {
                if seen.insert(n.clone()) {
                    stack.push(n.clone());
                }
            }
        }
        seen
    };
    let reachable: BTreeMap<_, _> = edges.keys().map(|m| (m.clone(), reach(m))).collect();
    let mut found: Vec<Vec<Vec<String>>> = Vec::new();
    for (m, r) in &reachable {
        let mut scc: Vec<Vec<String>> = r
            .iter()
            .filter(|n| *n != m && reachable.get(*n).is_some_and(|rn| rn.contains(m)))
            .cloned()
            .chain(std::iter::once(m.clone()))
            .collect();
        scc.sort();
        if scc.len() > 1 && !found.contains(&scc) {
            found.push(scc);
        }
    }
    found
}

#[test]
fn no_module_imports_a_module_that_imports_it_back() {
    let mut problems = Vec::new();
    for src in crate_sources() {
        let mut files = Vec::new();
        rust_files(&src, &mut files);
        let modules: BTreeSet<Vec<String>> = files.iter().map(|f| module_of(&src, f)).collect();
        let code: Vec<(Vec<String>, String)> = files
            .iter()
            .filter(|f| f.file_name().is_none_or(|n| n != "tests.rs"))
            .map(|f| {
                let text = std::fs::read_to_string(f).unwrap();
                (module_of(&src, f), production_code(&text))
            })
            .collect();
        let reexports: Reexports = code
            .iter()
            .map(|(m, c)| (m.clone(), reexports_of(c).into_iter().collect()))
            .collect();
        let mut edges: BTreeMap<Vec<String>, BTreeSet<Vec<String>>> = BTreeMap::new();
        let mut why: BTreeMap<(Vec<String>, Vec<String>), String> = BTreeMap::new();
        for (from, c) in &code {
            let targets = edges.entry(from.clone()).or_default();
            for path in named_paths(c) {
                if let Some(to) = target_module(&path, from, &modules, &reexports) {
                    if &to != from {
                        targets.insert(to.clone());
                        why.entry((from.clone(), to)).or_insert(path);
                    }
                }
            }
        }
        for scc in loops(&edges) {
            let names: Vec<String> = scc
                .iter()
                .map(|m| format!("crate::{}", m.join("::")))
                .collect();
            problems.push(format!("{}: {}", src.display(), names.join(" ↔ ")));
            for ((a, b), path) in &why {
                if scc.contains(a) && scc.contains(b) {
                    problems.push(format!("    crate::{} uses `{path}`", a.join("::")));
                }
            }
        }
    }
    assert!(
        problems.is_empty(),
        "import loops:\n{}",
        problems.join("\n")
    );
}

/// The change of brace depth over a line, string and char literals left
/// out.
fn brace_balance(line: &str) -> i64 {
    let mut depth = 0;
    let mut in_string = false;
    let mut chars = line.chars().peekable();
    while let Some(c) = chars.next() {
        match c {
            '\\' if in_string => {
                chars.next();
            }
            '"' => in_string = !in_string,
            '\'' if !in_string => {
                // A char literal such as '{' (a lifetime has no closing quote).
                let lit: String = chars.clone().take(3).collect();
                if lit.chars().nth(1) == Some('\'') {
                    chars.nth(1);
                }
            }
            '{' if !in_string => depth += 1,
            '}' if !in_string => depth -= 1,
            _ => {}
        }
    }
    depth
}

/// What follows `fn ` if the line declares a function, past its
/// visibility (`pub`, `pub(crate)`, `pub(super)`, `pub(in …)`) and
/// qualifiers (`const`, `async`, `unsafe`, `extern "C"`).
fn fn_signature(line: &str) -> Option<&str> {
    let mut rest = line.trim_start();
    loop {
        if let Some(r) = rest.strip_prefix("pub(") {
            rest = r[r.find(')')? + 1..].trim_start();
        } else if let Some(r) = ["pub ", "const ", "async ", "unsafe ", "extern "]
            .iter()
            .find_map(|q| rest.strip_prefix(q))
        {
            rest = r.trim_start();
            if let Some(r) = rest.strip_prefix('"') {
                rest = r[r.find('"')? + 1..].trim_start();
            }
        } else {
            return rest.strip_prefix("fn ");
        }
    }
}

/// Functions of `code` longer than the limit: (line, name, length).
fn long_functions(code: &str) -> Vec<(usize, String, usize)> {
    let lines: Vec<&str> = code.lines().collect();
    let mut out = Vec::new();
    for (i, line) in lines.iter().enumerate() {
        let Some(rest) = fn_signature(line) else {
            continue;
        };
        let name: String = rest
            .chars()
            .take_while(|c| c.is_alphanumeric() || *c == '_')
            .collect();
        // From the signature to where its braces balance again.
        let mut depth = 0;
        let mut opened = false;
        for (j, l) in lines[i..].iter().enumerate() {
            if !opened && l.trim_end().ends_with(';') && !l.contains('{') {
                break; // a declaration without a body
            }
            depth += brace_balance(l);
            opened |= l.contains('{');
            if opened && depth <= 0 {
                if j + 1 > MAX_FUNCTION_LINES {
                    out.push((i + 1, name, j + 1));
                }
                break;
            }
        }
    }
    out
}

#[test]
fn no_function_is_longer_than_the_limit() {
    let mut problems = Vec::new();
    for src in crate_sources() {
        let mut files = Vec::new();
        rust_files(&src, &mut files);
        for f in files {
            if f.file_name().is_some_and(|n| n == "tests.rs") {
                continue;
            }
            let code = production_code(&std::fs::read_to_string(&f).unwrap());
            for (line, name, len) in long_functions(&code) {
                problems.push(format!("{}:{line}: fn {name}: {len} lines", f.display()));
            }
        }
    }
    assert!(
        problems.is_empty(),
        "functions over {MAX_FUNCTION_LINES} lines:\n{}",
        problems.join("\n")
    );
}

#[test]
fn the_checks_find_what_they_look_for() {
    // A loop a → b → a is found; a one-way import is not.
    let modules: BTreeSet<Vec<String>> = [vec![], vec!["a".into()], vec!["b".into()]]
        .into_iter()
        .collect();
    let a = vec!["a".to_string()];
    let b = vec!["b".to_string()];
    let mut edges = BTreeMap::new();
    let none = Reexports::new();
    let to = |p: &str, from: &Vec<String>| target_module(p, from, &modules, &none).unwrap();
    edges.insert(a.clone(), BTreeSet::from([to("crate::b::X", &a)]));
    edges.insert(b.clone(), BTreeSet::new());
    assert!(loops(&edges).is_empty());
    edges.insert(b.clone(), BTreeSet::from([to("super::a::Y", &b)]));
    assert_eq!(loops(&edges), vec![vec![a.clone(), b.clone()]]);
    // Inline paths are seen, whatever they start with.
    let paths = named_paths("fn f() { child::g(); self::b::h(); crate::a::X::new() }");
    assert_eq!(paths, ["child::g", "self::b::h", "crate::a::X::new"]);
    // Use trees are expanded, aliases dropped.
    let mut paths = Vec::new();
    use_paths("crate::x::{y,z::{w as v},q}", "", &mut paths);
    assert_eq!(paths, ["crate::x::y", "crate::x::z::w", "crate::x::q"]);
    // A function of 82 lines is too long; one of 80 is not.
    let body = |n: usize| format!("fn f() {{\n{}}}\n", "    x();\n".repeat(n - 2));
    assert_eq!(long_functions(&body(82)), vec![(1, "f".to_string(), 82)]);
    assert!(long_functions(&body(80)).is_empty());
    // Whatever its visibility and qualifiers.
    for head in [
        "pub(super) fn",
        "pub(in crate::a) const fn",
        "pub async unsafe fn",
        "extern \"C\" fn",
    ] {
        let long = body(82).replacen("fn", head, 1);
        assert_eq!(long_functions(&long).len(), 1, "{head}");
    }
    // Braces in strings and char literals do not count.
    let tricky = body(80).replacen("x();", "let s = \"{{{\"; let c = '{';", 1);
    assert!(long_functions(&tricky).is_empty());
}
