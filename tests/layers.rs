//! The crate's layers, checked against its source: every module sits on a floor of README's
//! layer table, imports only from lower floors (or from inside its own entry of the table), and
//! no two files import each other in a circle; and the house's sizes: no file over 600 lines, no
//! function outside the tests over 120, in the library, the binary and the Python module's
//! crate (python/src). Each checker is shown failing on a crate that breaks each rule.

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

/// A module path inside the crate: `["scene", "gltf"]` for `src/scene/gltf/mod.rs`.
type Module = Vec<String>;

/// The crate's files: the library's, and the binary's subcommands under `cli` (`main.rs` only
/// dispatches to them).
fn crate_sources(src: &Path) -> BTreeMap<Module, String> {
    let mut files = BTreeMap::new();
    let mut pending = vec![src.to_path_buf()];
    while let Some(dir) = pending.pop() {
        for entry in std::fs::read_dir(&dir).expect("read src") {
            let path = entry.expect("entry").path();
            if path.is_dir() {
                pending.push(path);
                continue;
            }
            let rel = path.strip_prefix(src).unwrap().with_extension("");
            let mut module: Module = rel
                .components()
                .map(|c| c.as_os_str().to_string_lossy().into_owned())
                .collect();
            match module.last().map(String::as_str) {
                Some("main") if module.len() == 1 => continue,
                Some("lib") if module.len() == 1 => module.clear(),
                Some("mod") => {
                    module.pop();
                }
                _ => {}
            }
            if path.extension().is_some_and(|e| e == "rs") {
                files.insert(module, std::fs::read_to_string(&path).expect("read file"));
            }
        }
    }
    files
}

/// The code that counts: no comments, no `#[cfg(test)]` module (tests may reach anywhere).
fn code_of(text: &str) -> String {
    let text = text.split("#[cfg(test)]").next().unwrap_or_default();
    text.lines()
        .map(|l| l.split("//").next().unwrap_or_default())
        .collect::<Vec<_>>()
        .join("\n")
}

fn is_ident(c: char) -> bool {
    c.is_alphanumeric() || c == '_'
}

/// Reads `a::b::{c, d::{e}}` starting at `at`, appending every full path to `out`.
fn read_tree(
    chars: &[char],
    mut at: usize,
    prefix: &[String],
    out: &mut Vec<Vec<String>>,
) -> usize {
    let mut path = prefix.to_vec();
    loop {
        while at < chars.len() && chars[at].is_whitespace() {
            at += 1;
        }
        if at < chars.len() && chars[at] == '{' {
            at += 1;
            loop {
                at = read_tree(chars, at, &path, out);
                while at < chars.len() && (chars[at].is_whitespace() || chars[at] == ',') {
                    at += 1;
                }
                if at >= chars.len() || chars[at] == '}' {
                    return at + 1;
                }
            }
        }
        let start = at;
        while at < chars.len() && is_ident(chars[at]) {
            at += 1;
        }
        if at > start {
            path.push(chars[start..at].iter().collect());
        }
        if at + 1 < chars.len() && chars[at] == ':' && chars[at + 1] == ':' {
            at += 2;
            continue;
        }
        out.push(path);
        return at;
    }
}

/// Every module of the crate that `module`'s code names: `crate::` and `super::` paths, and the
/// child modules it declares and then uses.
fn imports(module: &Module, code: &str, known: &BTreeSet<Module>) -> BTreeSet<Module> {
    let chars: Vec<char> = code.chars().collect();
    let mut paths = Vec::new();
    let text = code;
    for anchor in ["crate::", "super::"] {
        let mut from = 0;
        while let Some(found) = text[from..].find(anchor) {
            let byte = from + found;
            from = byte + anchor.len();
            let before = text[..byte].chars().next_back();
            if before.is_some_and(|c| is_ident(c) || c == ':') {
                continue;
            }
            let at = text[..byte].chars().count();
            let mut base: Vec<String> = Vec::new();
            let mut cursor = at;
            if anchor == "super::" {
                base = module.clone();
                while text.chars().skip(cursor).take(7).collect::<String>() == "super::" {
                    base.pop();
                    cursor += 7;
                }
            } else {
                cursor += anchor.len();
            }
            read_tree(&chars, cursor, &base, &mut paths);
        }
    }
    for line in text.lines() {
        let line = line.trim();
        let declared = line
            .strip_prefix("pub mod ")
            .or_else(|| line.strip_prefix("mod "))
            .and_then(|rest| rest.strip_suffix(';'));
        if let Some(child) = declared {
            let used = format!("{child}::");
            let named = text.match_indices(&used).any(|(i, _)| {
                text[..i]
                    .chars()
                    .next_back()
                    .is_none_or(|c| !is_ident(c) && c != ':')
            });
            if named {
                let mut path = module.clone();
                path.push(child.to_string());
                paths.push(path);
            }
        }
    }
    paths
        .into_iter()
        .filter_map(|p| {
            (0..=p.len())
                .rev()
                .map(|n| p[..n].to_vec())
                .find(|m| known.contains(m))
        })
        .filter(|target| {
            // A module may use what its ancestors define: that is nesting, not an import.
            target != module && !(target.len() < module.len() && module.starts_with(target))
        })
        .collect()
}

/// The floor table between README's `<!-- layers -->` markers: rows `| floor | `module`, ... |`.
fn floors_of(readme: &str) -> Vec<(Module, u32)> {
    let table = readme
        .split("<!-- layers -->")
        .nth(1)
        .and_then(|t| t.split("<!-- /layers -->").next())
        .expect("README.md has a <!-- layers --> table");
    let mut floors = Vec::new();
    for row in table.lines().filter(|l| l.starts_with('|')) {
        let cells: Vec<&str> = row.split('|').map(str::trim).collect();
        let Ok(floor) = cells[1].parse::<u32>() else {
            continue;
        };
        // The modules are the cell's `quoted` names; other words are commentary.
        for name in cells[2].split('`').skip(1).step_by(2) {
            floors.push((name.split("::").map(str::to_string).collect(), floor));
        }
    }
    floors
}

/// The table entry a module belongs to: the longest entry that is a prefix of it.
fn entry_of<'a>(module: &Module, floors: &'a [(Module, u32)]) -> Option<&'a (Module, u32)> {
    floors
        .iter()
        .filter(|(entry, _)| module.starts_with(entry))
        .max_by_key(|(entry, _)| entry.len())
}

/// Everything wrong with `files` against `floors`: modules without a floor, imports that run
/// back up (or sideways between entries of one floor), and circles.
fn problems(files: &BTreeMap<Module, String>, floors: &[(Module, u32)]) -> Vec<String> {
    let known: BTreeSet<Module> = files.keys().cloned().collect();
    let name = |m: &Module| {
        if m.is_empty() {
            "crate".to_string()
        } else {
            m.join("::")
        }
    };
    let edges: BTreeMap<Module, BTreeSet<Module>> = files
        .iter()
        .map(|(m, text)| (m.clone(), imports(m, &code_of(text), &known)))
        .collect();
    let mut found = Vec::new();
    for (from, targets) in &edges {
        if from.is_empty() {
            continue; // the crate root only declares and re-exports
        }
        let Some((from_entry, from_floor)) = entry_of(from, floors) else {
            found.push(format!(
                "{} is on no floor of the README's layer table",
                name(from)
            ));
            continue;
        };
        for to in targets {
            let Some((to_entry, to_floor)) = entry_of(to, floors) else {
                continue;
            };
            if from_entry != to_entry && to_floor >= from_floor {
                found.push(format!(
                    "{} (floor {from_floor}) imports {} (floor {to_floor})",
                    name(from),
                    name(to)
                ));
            }
        }
    }
    // Circles: a file that reaches itself through others' imports.
    for start in edges.keys() {
        let mut seen = BTreeSet::new();
        let mut stack: Vec<Module> = edges[start].iter().cloned().collect();
        while let Some(m) = stack.pop() {
            if &m == start {
                found.push(format!("{} imports itself through a circle", name(start)));
                break;
            }
            if seen.insert(m.clone()) {
                stack.extend(edges.get(&m).into_iter().flatten().cloned());
            }
        }
    }
    found
}

#[test]
fn the_library_keeps_the_readme_layers_and_has_no_circles() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let files = crate_sources(&root.join("src"));
    let readme = std::fs::read_to_string(root.join("README.md")).expect("README.md");
    let floors = floors_of(&readme);
    assert!(files.len() > 60, "only {} library files found", files.len());
    // The parser sees real imports: the render loop uses the integrator and the buffer.
    let known: BTreeSet<Module> = files.keys().cloned().collect();
    let render = vec!["job".to_string(), "render".to_string()];
    let seen = imports(&render, &code_of(&files[&render]), &known);
    assert!(seen.contains(&vec!["integrator".to_string()]), "{seen:?}");
    assert!(
        seen.contains(&vec!["film".to_string(), "sample_buffer".to_string()]),
        "{seen:?}"
    );
    let found = problems(&files, &floors);
    assert!(found.is_empty(), "layer problems:\n{}", found.join("\n"));
}

#[test]
fn the_checker_reports_an_import_back_up_a_circle_and_a_module_without_a_floor() {
    let module = |s: &str| -> Module { s.split("::").map(str::to_string).collect() };
    let mut files = BTreeMap::new();
    files.insert(module("low"), "use crate::high::Thing;\n".to_string());
    files.insert(
        module("high"),
        "use crate::low::{self, Other};\n".to_string(),
    );
    files.insert(
        module("pkg"),
        "mod a;\nmod b;\nfn f() { a::g(); }\n".to_string(),
    );
    files.insert(module("pkg::a"), "use super::b::X;\n".to_string());
    files.insert(module("pkg::b"), "use crate::pkg::a::Y;\n".to_string());
    files.insert(
        module("stray"),
        "// use crate::high; (a comment)\n".to_string(),
    );
    let floors = vec![(module("low"), 0), (module("high"), 1), (module("pkg"), 2)];
    let found = problems(&files, &floors);
    let has = |text: &str| found.iter().any(|f| f.contains(text));
    assert!(has("low (floor 0) imports high (floor 1)"), "{found:?}");
    assert!(has("high imports itself through a circle"), "{found:?}");
    assert!(has("pkg::a imports itself through a circle"), "{found:?}");
    assert!(has("stray is on no floor"), "{found:?}");
    assert!(!has("stray imports"), "comments are not imports: {found:?}");
    // Nesting is not importing: a child may use its parent's items without a circle.
    files.insert(module("pkg::b"), "use super::Z;\n".to_string());
    let found = problems(&files, &floors);
    assert!(!found.iter().any(|f| f.contains("pkg::")), "{found:?}");
}

/// The longest functions of `text` (before its first `#[cfg(test)]`): (lines, name), a function
/// running from its `fn` line to the line that closes its body.
fn function_lengths(text: &str) -> Vec<(usize, String)> {
    let code = code_of(text);
    let lines: Vec<&str> = code.lines().collect();
    let mut found = Vec::new();
    for (start, line) in lines.iter().enumerate() {
        let Some(at) = line.find("fn ") else { continue };
        if at > 0 && line[..at].chars().next_back().is_some_and(is_ident) {
            continue;
        }
        let name: String = line[at + 3..]
            .chars()
            .take_while(|&c| is_ident(c))
            .collect();
        if name.is_empty() {
            continue;
        }
        let mut depth = 0i32;
        let mut opened = false;
        for (end, body) in lines.iter().enumerate().skip(start) {
            for c in body.chars() {
                match c {
                    '{' => {
                        depth += 1;
                        opened = true;
                    }
                    '}' => depth -= 1,
                    _ => {}
                }
            }
            if (opened && depth <= 0) || (!opened && body.trim_end().ends_with(';')) {
                found.push((end - start + 1, name.clone()));
                break;
            }
        }
    }
    found
}

/// What is over the house's limits: files over 600 lines, functions (outside tests) over 120.
fn oversized(files: &BTreeMap<Module, String>) -> Vec<String> {
    let mut found = Vec::new();
    for (module, text) in files {
        let name = module.join("::");
        let lines = text.lines().count();
        if lines > 600 {
            found.push(format!("{name}: {lines} lines"));
        }
        for (length, function) in function_lengths(text) {
            if length > 120 {
                found.push(format!("{name}::{function}: {length} lines"));
            }
        }
    }
    found
}

#[test]
fn no_file_passes_600_lines_and_no_function_120() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let files = crate_sources(&root.join("src"));
    // The Python module's crate (python/src) keeps the same sizes.
    let python = crate_sources(&root.join("python/src"));
    assert!(
        python.len() >= 4,
        "only {} Python module files found",
        python.len()
    );
    let mut found = oversized(&files);
    found.extend(
        oversized(&python)
            .iter()
            .map(|f| format!("python/src: {f}")),
    );
    assert!(found.is_empty(), "over the limits:\n{}", found.join("\n"));
    // The measure sees a long function and a long file, and not a long test.
    let body = "    let x = 1;\n".repeat(121);
    let long =
        format!("fn long() {{\n{body}}}\n#[cfg(test)]\nmod tests {{ fn t() {{\n{body}}} }}\n");
    let mut made = BTreeMap::new();
    made.insert(vec!["made".to_string()], long);
    made.insert(vec!["big".to_string()], "// line\n".repeat(601));
    let found = oversized(&made);
    assert!(
        found.iter().any(|f| f == "made::long: 123 lines"),
        "{found:?}"
    );
    assert!(found.iter().any(|f| f == "big: 601 lines"), "{found:?}");
    assert!(!found.iter().any(|f| f.contains("::t:")), "{found:?}");
}
