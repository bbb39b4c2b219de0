//! Random and mutated inputs to every parser: scenario, parameter and
//! sweep files, result series and road files. Whatever the bytes, the
//! answer is a value or an error that names the file; never a panic.

use std::path::{Path, PathBuf};

use awp_cli::files::read_series;
use awp_cli::runner;
use awp_cli::scenario::{load_input, load_scenario};
use awp_cli::sweep;
use proptest::prelude::*;
use proptest::sample::Index;

fn models() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../models/medium_awp")
}

/// A scratch folder per test with the reference files.
fn folder(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("awp-fuzz-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    for f in ["medium_awp.json", "curb.json", "sweep_tyre_speed.json"] {
        std::fs::copy(models().join(f), d.join(f)).unwrap();
    }
    std::fs::write(d.join("road.csv"), "x,h\n0,0\n1,0.01\n2,0.0\n3,-0.02\n").unwrap();
    d
}

/// Tokens a hostile or careless edit puts into a file.
const TOKENS: &[&str] = &[
    "\"",
    "{",
    "}",
    "[",
    "]",
    ",",
    ":",
    "null",
    "true",
    "-",
    "1e400",
    "-1e400",
    "NaN",
    "inf",
    "\u{feff}",
    "\\",
    "\"a\": 1,",
    "0",
    "-0",
    "1e-400",
    "18446744073709551616",
    "1e308",
    "-1",
    "0.5",
    "\u{0}",
    "é",
    "\"\"",
    "\n",
    "#",
    "\"iso8608\"",
    "\"measured\"",
    "\"road.csv\"",
    "\"compact_awp\"",
    "2.5e-7",
    "1e9",
    "\"parameters\": {}",
];

/// One edit of a text: delete a span, insert a token, or replace a
/// number with another.
#[derive(Clone, Debug)]
enum Edit {
    Delete(Index, usize),
    Insert(Index, Index),
    Number(Index, Index),
}

fn edit() -> impl Strategy<Value = Edit> {
    prop_oneof![
        (any::<Index>(), 1..12usize).prop_map(|(at, n)| Edit::Delete(at, n)),
        (any::<Index>(), any::<Index>()).prop_map(|(at, t)| Edit::Insert(at, t)),
        (any::<Index>(), any::<Index>()).prop_map(|(at, t)| Edit::Number(at, t)),
    ]
}

/// The text with the edits applied (at character boundaries).
fn mutate(text: &str, edits: &[Edit]) -> String {
    let mut chars: Vec<char> = text.chars().collect();
    for e in edits {
        match e {
            Edit::Delete(at, n) => {
                let k = at.index(chars.len().max(1)).min(chars.len());
                let end = (k + n).min(chars.len());
                chars.drain(k..end);
            }
            Edit::Insert(at, t) => {
                let k = at.index(chars.len() + 1);
                let token = TOKENS[t.index(TOKENS.len())];
                chars.splice(k..k, token.chars());
            }
            Edit::Number(at, t) => {
                let starts: Vec<usize> = (0..chars.len())
                    .filter(|&i| {
                        chars[i].is_ascii_digit() && (i == 0 || !chars[i - 1].is_ascii_digit())
                    })
                    .collect();
                if starts.is_empty() {
                    continue;
                }
                let k = starts[at.index(starts.len())];
                let mut end = k;
                while end < chars.len()
                    && (chars[end].is_ascii_digit() || ".eE-+".contains(chars[end]))
                {
                    end += 1;
                }
                let token = TOKENS[t.index(TOKENS.len())];
                chars.splice(k..end, token.chars());
            }
        }
    }
    chars.into_iter().collect()
}

/// Writes `text` as `name` in `dir`, then: the loader's answer is a value
/// or an error naming the file.
fn answers<T>(dir: &Path, name: &str, text: &str, load: impl Fn(&Path) -> Result<T, String>) {
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    if let Err(e) = load(&path) {
        assert!(
            e.contains(name),
            "the error does not name {name}: {e}\n--- input:\n{text}"
        );
    }
}

fn text_of(name: &str) -> String {
    std::fs::read_to_string(models().join(name)).unwrap()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 200, ..ProptestConfig::default() })]

    #[test]
    fn mutated_scenarios(edits in prop::collection::vec(edit(), 1..5)) {
        let d = folder("scenario");
        let text = mutate(&text_of("curb.json"), &edits);
        answers(&d, "scenario.json", &text, |p| {
            let s = load_scenario(p).map_err(|e| e.0)?;
            // A scenario that reads builds its system (roads, parameters).
            let r = runner::find(&s.file.model).map_err(|e| format!("{}: {e}", p.display()))?;
            r.layout(&s).map(|_| ()).map_err(|e| e.0)
        });
    }

    #[test]
    fn mutated_parameter_files(edits in prop::collection::vec(edit(), 1..5)) {
        let d = folder("parameters");
        let text = mutate(&text_of("medium_awp.json"), &edits);
        answers(&d, "params.json", &text, |p| load_input(p).map(|_| ()).map_err(|e| e.0));
    }

    #[test]
    fn mutated_sweep_files(edits in prop::collection::vec(edit(), 1..5)) {
        let d = folder("sweep");
        let text = mutate(&text_of("sweep_tyre_speed.json"), &edits);
        answers(&d, "sweep.json", &text, |p| sweep::load(p).map(|_| ()).map_err(|e| e.0));
    }

    #[test]
    fn mutated_result_series(edits in prop::collection::vec(edit(), 1..5)) {
        let d = folder("series");
        let csv = "t,y,F_fl\n0,0.001,22000.5\n0.001,1e-5,-3e4\n0.002,2.5e-7,0\n";
        let text = mutate(csv, &edits);
        answers(&d, "timeseries.csv", &text, |p| read_series(p).map(|_| ()).map_err(|e| e.0));
    }

    #[test]
    fn mutated_road_files(edits in prop::collection::vec(edit(), 1..5)) {
        let d = folder("road");
        let text = mutate("x,h\n0,0\n1,0.01\n2,0.0\n3,-0.02\n", &edits);
        answers(&d, "profile.csv", &text, |p| {
            awp_runtime::road::csv_columns(p, 2, 3).map(|_| ())
        });
    }

    #[test]
    fn random_bytes_as_any_input(bytes in prop::collection::vec(any::<u8>(), 0..300)) {
        let d = folder("bytes");
        let path = d.join("noise.json");
        std::fs::write(&path, &bytes).unwrap();
        for e in [
            load_scenario(&path).err().map(|e| e.0),
            load_input(&path).err().map(|e| e.0),
            sweep::load(&path).err().map(|e| e.0),
            read_series(&path).err().map(|e| e.0),
            awp_runtime::road::csv_columns(&path, 2, 3).err(),
        ]
        .into_iter()
        .flatten()
        {
            prop_assert!(e.contains("noise.json"), "{}", e);
        }
    }
}
