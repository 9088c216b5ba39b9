//! The corpus of broken specs in `tests/bad/`: one fault per file. Each file states the field
//! and a part of the message it must be refused with (`# expect-field:`, `# expect-message:`)
//! and marks the line the error must point at with `# <-- here`. Every file must be refused,
//! with the file name, that line and that field in the rendered message, and without a panic.

use std::path::Path;

fn header<'a>(text: &'a str, key: &str) -> &'a str {
    text.lines().find_map(|l| l.strip_prefix(key)).map(str::trim).unwrap_or_else(|| panic!("missing {key}"))
}

#[test]
fn every_broken_spec_is_refused_at_its_line_and_field() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/bad");
    let mut files: Vec<_> =
        std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().path()).filter(|p| p.extension().is_some_and(|x| x == "yaml")).collect();
    files.sort();
    assert!(files.len() >= 25, "the corpus has {} specs", files.len());
    for path in files {
        let text = std::fs::read_to_string(&path).unwrap();
        let field = header(&text, "# expect-field:");
        let message = header(&text, "# expect-message:");
        let line = text
            .lines()
            .position(|l| l.contains("# <-- here"))
            .map(|i| i as u64 + 1)
            .unwrap_or_else(|| panic!("{}: no `# <-- here` marker", path.display()));
        let result = std::panic::catch_unwind(|| skyarm_spec::load(&path));
        let errors = match result {
            Ok(Err(e)) => e,
            Ok(Ok(_)) => panic!("{}: accepted a broken spec", path.display()),
            Err(_) => panic!("{}: validation panicked", path.display()),
        };
        let first = errors.first();
        let rendered = errors.to_string();
        let name = path.file_name().unwrap().to_string_lossy();
        assert_eq!(first.field, field, "{name}: wrong field\n{rendered}");
        assert_eq!(first.line, line, "{name}: wrong line\n{rendered}");
        assert!(first.column > 0, "{name}: no column\n{rendered}");
        assert!(first.message.contains(message), "{name}: message lacks {message:?}\n{rendered}");
        assert!(rendered.contains(&format!("{name}:{line}:")), "{name}: rendering lacks file:line\n{rendered}");
        assert!(rendered.contains(field), "{name}: rendering lacks the field\n{rendered}");
    }
}

#[test]
fn shipped_models_are_valid() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("models");
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        // The URDFs beside the specs are read through the specs that refer to them.
        if path.extension().is_none_or(|x| x != "yaml") {
            continue;
        }
        if let Err(e) = skyarm_spec::load(&path) {
            panic!("{e}");
        }
    }
}

#[test]
fn unreadable_inputs_name_the_file() {
    let missing = skyarm_spec::load("/nonexistent/model.yaml").unwrap_err();
    assert!(missing.to_string().contains("/nonexistent/model.yaml") && missing.first().message.contains("cannot read"));
    let dir = skyarm_spec::load(env!("CARGO_MANIFEST_DIR")).unwrap_err();
    assert!(dir.first().message.contains("directory"));
}
