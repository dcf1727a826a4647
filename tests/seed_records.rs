//! Every cost the repository states for a seed of the shipped search (`metab walk search`
//! at its defaults: 1.2 m/s, T 0.55 s, budgets 40000,30000,90000, body gait2d-re99,
//! calibrated muscles) is re-derived from that seed's recorded run, so that a later change
//! cannot leave a claim stale (issue 28: the README's "3.22 (seed 3)" had no run behind it
//! and did not reproduce: 3.944).
//!
//! The records are `models/walk-1.2-seeds/seed-K/`: the run's `best.json` and
//! `record.json` (the command, the commit it ran at, its wall time and the numbers
//! `metab walk simulate --json` gives for `best.json`).
//!
//! A claim is a sentence of the README, `docs/`, the Rust sources' comments or the models'
//! provenance files that names seeds (`seed 7`, `seeds 1, 2, 3 and 7`) and a list of
//! costs: numbers after `CoT ` or before ` J/(kg·m)` (cost of transport) or before ` W/kg`
//! (metabolic rate), one per seed named, in the same order. Each must equal its seed's
//! recorded number rounded to the digits stated, and a seed with no record fails. (A list
//! whose length differs from the seeds' is a curve over speeds or step times of one seed,
//! which `tests/shipped_sweep.rs` and the step-time curve's own files cover; a sentence
//! that says its number was "measured before" a change is a labelled historical number.)

mod common;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

const RECORDS: &str = "models/walk-1.2-seeds";

#[derive(Debug, Clone, Copy, PartialEq)]
enum Kind {
    /// Cost of transport, J/(kg·m).
    Cot,
    /// Metabolic rate, W/kg.
    Rate,
}

#[derive(Debug, Clone, PartialEq)]
struct Claim {
    seed: u64,
    kind: Kind,
    /// As written (its digits set the rounding).
    value: String,
}

/// The length of the number at the start of `s` (digits, with `.` between digits).
fn number_len(s: &str) -> usize {
    let b = s.as_bytes();
    let mut n = 0;
    while n < b.len()
        && (b[n].is_ascii_digit()
            || (b[n] == b'.' && n > 0 && b.get(n + 1).is_some_and(u8::is_ascii_digit)))
    {
        n += 1;
    }
    n
}

/// Whether a number may start at byte `i` of `s`: not inside another number, nor the
/// upper end of a range (`4.0–4.6`) or a negative number.
fn number_starts(s: &str, i: usize) -> bool {
    s[i..].starts_with(|c: char| c.is_ascii_digit())
        && !s[..i].ends_with(|c: char| c.is_ascii_digit() || ".–-−".contains(c))
}

/// A list of numbers from the start of `s`, separated by `, `, ` and ` or `, and `:
/// the numbers (as written) and the bytes to the end of the last. `decimal` asks for a
/// `.` in each, else for none; a number that is the lower end of a range (`4.0–4.6`)
/// ends the list without being in it.
fn number_list(s: &str, decimal: bool) -> (Vec<String>, usize) {
    let (mut out, mut end, mut at) = (Vec::new(), 0, 0);
    loop {
        let len = number_len(&s[at..]);
        let number = &s[at..at + len];
        let range = s[at + len..].starts_with(['–', '-']);
        if len == 0 || decimal != number.contains('.') || range {
            break;
        }
        out.push(number.to_string());
        end = at + len;
        at = end;
        match [", and ", ", ", " and "]
            .into_iter()
            .find(|sep| s[at..].starts_with(sep))
        {
            Some(sep) => at += sep.len(),
            None => break,
        }
    }
    (out, end)
}

/// The seeds a sentence names first (`seed 7`, `seeds 1, 2, 3 and 7`).
fn seeds_of(sentence: &str) -> Vec<u64> {
    for (i, _) in sentence.match_indices("seed") {
        if sentence[..i].ends_with(|c: char| c.is_alphanumeric()) {
            continue;
        }
        let rest = &sentence[i + 4..];
        let rest = rest.strip_prefix('s').unwrap_or(rest);
        let Some(rest) = rest.strip_prefix(' ') else {
            continue;
        };
        let (seeds, _) = number_list(rest, false);
        if !seeds.is_empty() {
            return seeds.iter().filter_map(|s| s.parse().ok()).collect();
        }
    }
    Vec::new()
}

/// The claims of one sentence (none in a sentence that says its number was "measured
/// before" some change: a number of an earlier state, labelled as such).
fn claims_of(sentence: &str) -> Vec<Claim> {
    let seeds = seeds_of(sentence);
    if seeds.is_empty() || sentence.contains("measured before") {
        return Vec::new();
    }
    let mut out = Vec::new();
    let mut i = 0;
    while i < sentence.len() {
        if !number_starts(sentence, i) {
            i += sentence[i..].chars().next().map_or(1, char::len_utf8);
            continue;
        }
        let (values, len) = number_list(&sentence[i..], true);
        if values.is_empty() {
            i += 1;
            continue;
        }
        let after = &sentence[i + len..];
        let before = &sentence[..i];
        let kind = if after.starts_with(" W/kg") {
            Some(Kind::Rate)
        } else if after.starts_with(" J/(kg·m)") || before.ends_with("CoT ") {
            Some(Kind::Cot)
        } else {
            None
        };
        if let Some(kind) = kind {
            if values.len() == seeds.len() {
                for (seed, value) in seeds.iter().zip(values) {
                    out.push(Claim {
                        seed: *seed,
                        kind,
                        value,
                    });
                }
            }
        }
        i += len.max(1);
    }
    out
}

/// The sentences of a text: comment markers and emphasis dropped, lines joined, split
/// at a full stop followed by a space, at `;` and at blank lines.
fn sentences(text: &str) -> Vec<String> {
    let mut paragraphs = vec![String::new()];
    for line in text.lines() {
        let t = line.trim_start();
        let t = ["//!", "///", "//", "#"]
            .into_iter()
            .find_map(|p| t.strip_prefix(p))
            .unwrap_or(t)
            .trim();
        if t.is_empty() {
            paragraphs.push(String::new());
        } else {
            let p = paragraphs.last_mut().unwrap();
            p.push(' ');
            p.push_str(&t.replace("**", ""));
        }
    }
    paragraphs
        .iter()
        .flat_map(|p| {
            p.split(". ")
                .flat_map(|s| s.split("; "))
                .map(|s| s.trim().to_string())
                .collect::<Vec<_>>()
        })
        .filter(|s| !s.is_empty())
        .collect()
}

/// The files whose claims are checked: the README, `docs/`, the Rust sources and the
/// models' JSON provenance.
fn claim_files() -> Vec<PathBuf> {
    fn walk(dir: &Path, ext: &[&str], out: &mut Vec<PathBuf>) {
        let Ok(entries) = std::fs::read_dir(dir) else {
            return;
        };
        for e in entries.flatten() {
            let p = e.path();
            let name = p.file_name().unwrap().to_string_lossy().to_string();
            if p.is_dir() {
                if name != "target" && !name.starts_with('.') {
                    walk(&p, ext, out);
                }
            } else if ext.iter().any(|x| name.ends_with(x)) {
                out.push(p);
            }
        }
    }
    let r = root();
    let mut files = vec![r.join("README.md")];
    walk(&r.join("docs"), &[".md"], &mut files);
    walk(&r.join("src"), &[".rs"], &mut files);
    walk(&r.join("crates"), &[".rs", ".md"], &mut files);
    walk(
        &r.join("models"),
        &["provenance.json", "record.json"],
        &mut files,
    );
    files.sort();
    files
}

/// Seed → `metab walk simulate --json` of its recorded `best.json`, after checking that
/// the record says the same.
fn replayed_records() -> BTreeMap<u64, serde_json::Value> {
    let mut out = BTreeMap::new();
    for e in std::fs::read_dir(root().join(RECORDS)).expect("the seed records are shipped") {
        let dir = e.unwrap().path();
        if !dir.is_dir() {
            continue;
        }
        let record: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(dir.join("record.json")).expect("record.json"),
        )
        .unwrap();
        let seed = record["seed"].as_u64().expect("record names its seed");
        assert_eq!(
            dir.file_name().unwrap().to_string_lossy(),
            format!("seed-{seed}")
        );
        let command = record["command"].as_str().unwrap();
        assert!(
            command.starts_with("metab walk search ")
                && command.contains(&format!("--seed {seed}")),
            "{command}"
        );
        let sim = common::simulate_json(&dir.join("best.json"));
        for key in [
            "cost_of_transport_j_per_kg_m",
            "metabolic_rate_w_per_kg",
            "mean_speed_m_per_s",
        ] {
            let (got, want) = (sim[key].as_f64().unwrap(), record["replay"][key].as_f64());
            assert_eq!(
                Some(got.to_bits()),
                want.map(f64::to_bits),
                "seed {seed} {key}: replay {got}, record {want:?}"
            );
        }
        out.insert(seed, sim);
    }
    out
}

/// The claims that disagree with (or have no) record.
fn stale(claims: &[(PathBuf, Claim)], records: &BTreeMap<u64, serde_json::Value>) -> Vec<String> {
    let mut bad = Vec::new();
    for (file, c) in claims {
        let Some(sim) = records.get(&c.seed) else {
            bad.push(format!(
                "{}: seed {} {:?} {}: no record in {RECORDS}",
                file.display(),
                c.seed,
                c.kind,
                c.value
            ));
            continue;
        };
        let key = match c.kind {
            Kind::Cot => "cost_of_transport_j_per_kg_m",
            Kind::Rate => "metabolic_rate_w_per_kg",
        };
        let x = sim[key].as_f64().unwrap();
        let digits = c.value.split('.').nth(1).map_or(0, str::len);
        let recorded = format!("{x:.digits$}");
        if recorded != c.value {
            bad.push(format!(
                "{}: seed {} {:?} {} but its record replays to {recorded}",
                file.display(),
                c.seed,
                c.kind,
                c.value
            ));
        }
    }
    bad
}

#[test]
fn the_claim_parser_finds_seed_costs_and_only_them() {
    let text = "The same search with seeds 1, 2, 3 and 7 at 0.55 s walks at CoT 3.72, 3.94, 3.22 \
        and 3.57 J/(kg·m) (4.46, 4.72, 3.87, 4.28 W/kg), knee 68–71°. Seed 7 alone, \
        nothing stated. At 1.2 m/s, seeds 7 and 3 found CoT 3.57 and 3.94.\n\n\
        /// seed 7, people's cadence: CoT 4.81, 4.21, 4.55 J/(kg·m) at 0.8, 0.9, 1.0 m/s";
    let claims: Vec<Claim> = sentences(text).iter().flat_map(|s| claims_of(s)).collect();
    let got: Vec<(u64, Kind, &str)> = claims
        .iter()
        .map(|c| (c.seed, c.kind, c.value.as_str()))
        .collect();
    assert_eq!(
        got,
        [
            (1, Kind::Cot, "3.72"),
            (2, Kind::Cot, "3.94"),
            (3, Kind::Cot, "3.22"),
            (7, Kind::Cot, "3.57"),
            (1, Kind::Rate, "4.46"),
            (2, Kind::Rate, "4.72"),
            (3, Kind::Rate, "3.87"),
            (7, Kind::Rate, "4.28"),
            (7, Kind::Cot, "3.57"),
            (3, Kind::Cot, "3.94"),
        ]
    );
    // Ranges, decimals after "seed" and lists of another length are no claims.
    for text in [
        "We ship seed 7 as the step inside 4.0–4.6 W/kg",
        "seed 1.5 at CoT 3.10",
        "seeds 1 and 2 at CoT 3.10",
        "4.9 W/kg with seed 2, measured before the slip term existed",
    ] {
        let found: Vec<Claim> = sentences(text).iter().flat_map(|s| claims_of(s)).collect();
        assert!(found.is_empty(), "{text}: {found:?}");
    }
    // A wrong number and a seed without a record are each caught.
    let records = BTreeMap::from([(
        3,
        serde_json::json!({"cost_of_transport_j_per_kg_m": 3.9443, "metabolic_rate_w_per_kg": 4.7437}),
    )]);
    let claims: Vec<(PathBuf, Claim)> = claims
        .into_iter()
        .filter(|c| c.seed == 3 || c.seed == 1)
        .map(|c| (PathBuf::from("t"), c))
        .collect();
    let bad = stale(&claims, &records);
    assert_eq!(bad.len(), 4, "{bad:#?}");
    assert!(bad[0].contains("seed 1") && bad[0].contains("no record"));
    assert!(
        bad[1].contains("3.22 but its record replays to 3.94"),
        "{bad:#?}"
    );
    assert!(
        bad[3].contains("3.87 but its record replays to 4.74"),
        "{bad:#?}"
    );
}

#[test]
fn every_stated_seed_cost_replays_from_its_record() {
    let records = replayed_records();
    assert!(
        [1, 2, 3, 7].iter().all(|s| records.contains_key(s)),
        "{:?}",
        records.keys()
    );
    let mut claims = Vec::new();
    for file in claim_files() {
        let text = std::fs::read_to_string(&file).unwrap();
        for s in sentences(&text) {
            for c in claims_of(&s) {
                claims.push((file.strip_prefix(root()).unwrap().to_path_buf(), c));
            }
        }
    }
    // The guide's walking page (where the README's seed paragraph moved, issue #25)
    // states every recorded seed's cost (so the parser is seeing them).
    for seed in records.keys() {
        assert!(
            claims
                .iter()
                .any(|(f, c)| f == Path::new("docs/walking.md") && c.seed == *seed),
            "docs/walking.md states no cost for seed {seed}: {claims:#?}"
        );
    }
    let bad = stale(&claims, &records);
    assert!(bad.is_empty(), "stale seed claims:\n{}", bad.join("\n"));
}
