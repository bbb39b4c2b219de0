//! Finds the machine variants: every folder `NAME/` of the models crate
//! with a model file `NAME/NAME.rs` is one, its model the struct its
//! `model!` declares. Used by the build script and by its tests.

use std::path::{Path, PathBuf};

/// One machine variant found.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Variant {
    /// The folder's (and the module's) name.
    pub module: String,
    /// The model file.
    pub file: PathBuf,
    /// The model struct's name, or why it could not be found.
    pub model: Result<String, String>,
}

/// The crate's own folders, never machines.
const CRATE_FOLDERS: &[&str] = &["src", "build", "tests", "benches", "examples", "target"];

/// Names a machine's folder cannot have: Rust's keywords and the crate's
/// own modules.
const RESERVED: &[&str] = &[
    "as", "async", "await", "box", "break", "const", "continue", "crate", "do", "dyn", "else",
    "enum", "extern", "false", "final", "fn", "for", "gen", "if", "impl", "in", "let", "loop",
    "macro", "match", "mod", "move", "mut", "override", "priv", "pub", "ref", "return", "self",
    "static", "struct", "super", "trait", "true", "try", "type", "typeof", "union", "unsafe",
    "unsized", "use", "virtual", "where", "while", "yield", "registry", "_",
];

/// The variants under `root`, sorted by name.
pub fn variants(root: &Path) -> std::io::Result<Vec<Variant>> {
    let mut found = Vec::new();
    for entry in std::fs::read_dir(root)? {
        let dir = entry?.path();
        if !dir.is_dir() {
            continue;
        }
        let Some(module) = dir.file_name().and_then(|n| n.to_str()).map(String::from) else {
            found.push(Variant {
                module: dir.display().to_string(),
                file: dir.clone(),
                model: Err(format!(
                    "{}: a machine's folder name is its module's: lower case letters, digits and `_`",
                    dir.display()
                )),
            });
            continue;
        };
        let file = dir.join(format!("{module}.rs"));
        if CRATE_FOLDERS.contains(&module.as_str()) || !file.is_file() {
            continue;
        }
        let model = match std::fs::read_to_string(&file) {
            Ok(text) => model_struct(&text).ok_or_else(|| {
                format!(
                    "{}: no `model! {{ … struct Name; … }}` found: a machine's folder holds its model file, named as the folder",
                    file.display()
                )
            }),
            Err(e) => Err(format!("{}: cannot read it: {e}", file.display())),
        };
        found.push(Variant {
            model,
            module,
            file,
        });
    }
    found.sort_by(|a, b| a.module.cmp(&b.module));
    Ok(found)
}

/// The text without its comments (`//` to the end of the line, `/* … */`),
/// strings kept as they are.
fn without_comments(text: &str) -> String {
    let (mut out, mut rest) = (String::new(), text);
    while !rest.is_empty() {
        if let Some(r) = rest.strip_prefix("//") {
            rest = r.find('\n').map_or("", |k| &r[k..]);
        } else if let Some(r) = rest.strip_prefix("/*") {
            rest = r.find("*/").map_or("", |k| &r[k + 2..]);
            out.push(' ');
        } else {
            let c = rest.chars().next().expect("not empty");
            out.push(c);
            rest = &rest[c.len_utf8()..];
        }
    }
    out
}

/// The struct a model file's `model!` declares: the first `struct Name;`
/// after `model!`, comments left out.
fn model_struct(text: &str) -> Option<String> {
    let text = without_comments(text);
    let after = &text[text.find("model!")?..];
    let mut words = after.split(|c: char| !(c.is_alphanumeric() || c == '_'));
    words.find(|w| *w == "struct")?;
    let name = words.find(|w| !w.is_empty())?;
    Some(name.to_string())
}

/// Whether a name can be a machine's module: a Rust identifier in lower
/// case, no keyword and none of the crate's own modules.
fn is_module_name(name: &str) -> bool {
    let mut chars = name.chars();
    matches!(chars.next(), Some(c) if c.is_ascii_lowercase() || c == '_')
        && chars.all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '_')
        && !RESERVED.contains(&name)
}

/// The Rust source of the modules and of the registry's `visit_all`.
pub fn generate(variants: &[Variant]) -> String {
    let mut modules = String::new();
    let mut visits = String::new();
    for v in variants {
        if !is_module_name(&v.module) {
            modules.push_str(&format!(
                "compile_error!({:?});\n",
                format!(
                    "models/{}: a machine's folder name is its module's: lower case letters, digits and `_`, not a Rust keyword nor `registry`",
                    v.module
                )
            ));
            continue;
        }
        match &v.model {
            Ok(model) => {
                let Some(file) = v.file.to_str() else {
                    let e = format!("{}: the path is not UTF-8", v.file.display());
                    modules.push_str(&format!("compile_error!({e:?});\n"));
                    continue;
                };
                let m = &v.module;
                let mismatch = format!(
                    "models/{m}: the model's name (its struct `{model}` in snake case, or its `name \"…\";`) must be the folder's name, `{m}`"
                );
                modules.push_str(&format!(
                    "#[path = {file:?}]\npub mod {m};\nconst _: () = assert!(crate::registry::same_name(<crate::{m}::{model} as ::awp_runtime::Model<{{ crate::{m}::{model}::N }}>>::NAME, {m:?}), {mismatch:?});\n"
                ));
                visits.push_str(&format!(
                    "    visitor.visit::<crate::{m}::{model}, {{ crate::{m}::{model}::N }}>();\n"
                ));
            }
            Err(e) => modules.push_str(&format!("compile_error!({e:?});\n")),
        }
    }
    let folders: Vec<String> = variants.iter().map(|v| format!("{:?}", v.module)).collect();
    format!(
        "// Generated by models/build.rs from the machines' folders.\n{modules}\n/// Calls `visitor` for every machine, in the order of their names.\npub fn visit_all(visitor: &mut impl crate::registry::MachineVisitor) {{\n{visits}}}\n\n/// The machines' folders, in the same order.\npub const MACHINE_FOLDERS: &[&str] = &[{}];\n",
        folders.join(", ")
    )
}
