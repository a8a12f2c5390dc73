//! The scenario layer's modules form no import cycle: each module's `super::` uses (outside its
//! tests) name modules below it only. (The parent, `mod.rs`, re-exports them all and is left
//! out.)

use std::collections::{BTreeMap, BTreeSet};

/// The modules of `src/scenario` that `text` uses through `super::` (its tests left out).
fn uses(text: &str, modules: &BTreeSet<String>) -> BTreeSet<String> {
    let code = text.split("#[cfg(test)]").next().unwrap_or("");
    // Comments (doc links among them) are no imports.
    let code: String = code
        .lines()
        .filter(|l| !l.trim_start().starts_with("//"))
        .collect::<Vec<_>>()
        .join("\n");
    let mut found = BTreeSet::new();
    let mut rest = code.as_str();
    while let Some(i) = rest.find("super::") {
        rest = &rest[i + "super::".len()..];
        let names: Vec<&str> = if let Some(group) = rest.strip_prefix('{') {
            // `super::{a, b::c, d::{e, f}}`: the first segment of each top-level entry.
            let mut depth = 0;
            let end = group
                .char_indices()
                .find(|&(_, c)| {
                    match c {
                        '{' => depth += 1,
                        '}' if depth == 0 => return true,
                        '}' => depth -= 1,
                        _ => {}
                    }
                    false
                })
                .map_or(group.len(), |(i, _)| i);
            let mut entries = Vec::new();
            let (mut depth, mut start) = (0, 0);
            let inner = &group[..end];
            for (i, c) in inner.char_indices() {
                match c {
                    '{' => depth += 1,
                    '}' => depth -= 1,
                    ',' if depth == 0 => {
                        entries.push(&inner[start..i]);
                        start = i + 1;
                    }
                    _ => {}
                }
            }
            entries.push(&inner[start..]);
            entries
        } else {
            std::vec![rest]
        };
        for n in names {
            let head: String = n
                .trim()
                .chars()
                .take_while(|c| c.is_alphanumeric() || *c == '_')
                .collect();
            if modules.contains(&head) {
                found.insert(head);
            }
        }
    }
    found
}

#[test]
fn the_scenario_modules_import_no_cycle() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/src/scenario");
    let mut files = BTreeMap::new();
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        let name = path.file_stem().unwrap().to_string_lossy().into_owned();
        if path.extension().is_some_and(|e| e == "rs") && name != "mod" {
            files.insert(name, std::fs::read_to_string(&path).unwrap());
        }
    }
    let modules: BTreeSet<String> = files.keys().cloned().collect();
    let graph: BTreeMap<&String, BTreeSet<String>> =
        files.iter().map(|(m, t)| (m, uses(t, &modules))).collect();
    assert!(graph.len() > 20, "read the modules: {:?}", graph.keys());
    assert!(
        graph[&"lanes".to_string()].contains("run"),
        "the parser sees uses"
    );
    // Depth-first search for a back edge; the cycle is named.
    fn visit<'a>(
        m: &'a str,
        graph: &'a BTreeMap<&String, BTreeSet<String>>,
        path: &mut Vec<&'a str>,
        done: &mut BTreeSet<&'a str>,
    ) {
        if done.contains(m) {
            return;
        }
        if let Some(i) = path.iter().position(|p| *p == m) {
            panic!(
                "an import cycle in src/scenario: {} -> {m}",
                path[i..].join(" -> ")
            );
        }
        path.push(m);
        for next in graph.get(&m.to_string()).into_iter().flatten() {
            visit(next, graph, path, done);
        }
        path.pop();
        done.insert(m);
    }
    let mut done = BTreeSet::new();
    for m in graph.keys() {
        visit(m, &graph, &mut Vec::new(), &mut done);
    }
}
