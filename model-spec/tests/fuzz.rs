//! A fuzz-style property test on stable Rust: valid specs (the shipped models and random
//! ones) are mutated many ways, seeded, and every mutant must either give a valid model or a
//! located error, never a panic or a hang. Mutations: dropped and duplicated lines, swapped
//! lines, values replaced by other types or by extreme and non-finite numbers, deep nesting,
//! truncation, stray bytes, very long files.

use std::time::{Duration, Instant};

use skyarm_spec::sample::{Rng, random_spec_text};

const MUTANTS_PER_SPEC: usize = 300;
/// A parse of even a very long file takes milliseconds; a second means something loops.
const SLOW: Duration = Duration::from_secs(2);

const REPLACEMENTS: &[&str] = &[
    ".nan",
    ".inf",
    "-.inf",
    "1e308",
    "-1e308",
    "1e-320",
    "0",
    "-0.0",
    "abc",
    "[1, 2]",
    "[]",
    "{a: 1}",
    "~",
    "true",
    "''",
    "\"6\"",
    "0x1F",
    "1_000",
    "[.nan, 1, 2]",
    "*alias",
    "&anchor 1",
    "!!str 5",
    "-",
    "{",
];

fn seeds() -> Vec<(String, String)> {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/models");
    let mut specs: Vec<(String, String)> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "yaml"))
        .map(|p| (p.display().to_string(), std::fs::read_to_string(&p).unwrap()))
        .collect();
    let mut rng = Rng::new(99);
    for joints in [0, 2, 5] {
        specs.push((format!("random{joints}"), random_spec_text(&mut rng, &format!("random{joints}"), joints)));
    }
    specs
}

fn pick<'a>(rng: &mut Rng, items: &'a [&'a str]) -> &'a str {
    items[(rng.next_u64() % items.len() as u64) as usize]
}

fn mutate(text: &str, rng: &mut Rng) -> String {
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    let n = lines.len().max(1);
    let at = (rng.next_u64() % n as u64) as usize;
    match rng.next_u64() % 10 {
        0 => {
            lines.remove(at.min(lines.len() - 1));
        }
        1 => {
            let l = lines[at].clone();
            lines.insert(at, l);
        }
        2 => {
            let other = (rng.next_u64() % n as u64) as usize;
            lines.swap(at, other);
        }
        3 | 4 => {
            // Replace one value (after a colon, or an item of a flow list) by something else.
            let l = &lines[at];
            if let Some(colon) = l.find(": ") {
                let replacement = pick(rng, REPLACEMENTS);
                lines[at] = format!("{}: {replacement}", &l[..colon]);
            } else if let Some(comma) = l.find(", ") {
                lines[at] = format!("{}, {}{}", &l[..comma], pick(rng, REPLACEMENTS), &l[comma + 1..]);
            }
        }
        5 => {
            let depth = 1 + (rng.next_u64() % 3000) as usize;
            lines.insert(at, format!("deep: {}1{}", "[".repeat(depth), "]".repeat(depth)));
        }
        6 => {
            let cut = (rng.next_u64() % (text.len() as u64 + 1)) as usize;
            let mut cut = cut.min(text.len());
            while !text.is_char_boundary(cut) {
                cut -= 1;
            }
            return text[..cut].to_string();
        }
        7 => {
            let junk = ["\t", "\u{0}", "\u{feff}", "é", "%YAML 1.2", "---", "...", "? complex key", "- stray item", "  bad: indent"];
            lines.insert(at, pick(rng, &junk).to_string());
        }
        8 => {
            // A very long file: many comment lines and a long list.
            let extra = 20_000 + (rng.next_u64() % 20_000) as usize;
            lines.extend((0..extra).map(|i| format!("# filler {i}")));
            lines.push(format!("gravity: [{}]", vec!["0.0"; 5000].join(", ")));
        }
        _ => {
            let l = lines[at].clone();
            lines[at] = l.replace(|c: char| c.is_ascii_digit(), &(rng.next_u64() % 10).to_string());
        }
    }
    lines.join("\n")
}

#[test]
fn mutated_specs_give_a_model_or_a_located_error() {
    let (mut valid, mut refused) = (0, 0);
    for (name, text) in seeds() {
        let mut rng = Rng::new(skyarm_spec::fnv1a(&name));
        for i in 0..MUTANTS_PER_SPEC {
            let mutant = mutate(&text, &mut rng);
            let start = Instant::now();
            let result = std::panic::catch_unwind(|| skyarm_spec::parse_str(&mutant, "mutant.yaml"));
            let elapsed = start.elapsed();
            assert!(elapsed < SLOW, "{name} mutant {i} took {elapsed:?}");
            match result {
                Err(_) => panic!("{name} mutant {i} panicked:\n{mutant}"),
                Ok(Ok(model)) => {
                    valid += 1;
                    assert!(model.base_mass > 0.0 && model.base_mass.is_finite(), "{name} mutant {i}: accepted a bad base mass");
                    assert!(
                        model.nu() >= 6 && model.joints.iter().all(|j| j.mass > 0.0 && j.com.0.iter().all(|x| x.is_finite())),
                        "{name} mutant {i}: accepted a bad model"
                    );
                }
                Ok(Err(errors)) => {
                    refused += 1;
                    for e in &errors.0 {
                        assert!(e.line >= 1 && e.column >= 1, "{name} mutant {i}: error without a location: {e}\n{mutant}");
                        assert!(!e.field.is_empty() && !e.message.is_empty(), "{name} mutant {i}: error without field or message: {e}");
                        assert_eq!(e.file, "mutant.yaml");
                    }
                }
            }
        }
    }
    // Both outcomes must occur, or the mutations are not exercising anything.
    assert!(valid > 0 && refused > 0, "valid {valid}, refused {refused}");
}

/// The shipped URDF mutated the same ways (lines dropped, doubled, swapped, numbers changed,
/// truncation, stray text): a robot or a fault located in the URDF, never a panic or a hang.
#[test]
fn mutated_urdfs_give_a_robot_or_a_located_error() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/models");
    let spec = std::fs::read_to_string(format!("{dir}/tilthex_arm7_urdf.yaml")).unwrap();
    let urdf = std::fs::read_to_string(format!("{dir}/tilthex_arm7_urdf.urdf")).unwrap();
    let mut rng = Rng::new(404);
    let (mut valid, mut refused) = (0, 0);
    for i in 0..MUTANTS_PER_SPEC * 2 {
        let mutant = mutate(&urdf, &mut rng);
        let start = Instant::now();
        let result = std::panic::catch_unwind(|| skyarm_spec::parse_compiled(&spec, "mutant.yaml", &mutant));
        assert!(start.elapsed() < SLOW, "URDF mutant {i} took {:?}", start.elapsed());
        match result {
            Err(_) => panic!("URDF mutant {i} panicked:\n{mutant}"),
            Ok(Ok(model)) => {
                valid += 1;
                let masses = std::iter::once(model.base_mass).chain(model.joints.iter().map(|j| j.mass));
                assert!(
                    model.base_mass > 0.0 && masses.into_iter().all(|m| m.is_finite() && m >= 0.0),
                    "URDF mutant {i}: accepted a bad mass"
                );
            }
            Ok(Err(errors)) => {
                refused += 1;
                for e in &errors.0 {
                    assert!(e.line >= 1 && e.column >= 1, "URDF mutant {i}: error without a location: {e}");
                }
            }
        }
    }
    assert!(valid > 0 && refused > 0, "valid {valid}, refused {refused}: the mutations do not exercise both paths");
}
