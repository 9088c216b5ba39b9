//! A second look at a spec the YAML parser refused: which line's indentation is wrong, and
//! against which key above it. The parser's own words for a mis-indented key ("while parsing
//! a block mapping, did not find expected key" at the root, or a type error of the value the
//! line was folded into) name neither; a user fixing a spec by hand needs both.
//!
//! The check reads block mappings and sequences line by line, as a person reads them: a key
//! either opens a block (`base:`), whose keys sit deeper than it, or holds a value on its line
//! (`mass: 2.3`), after which the next key must sit at the column of an open block. Flow
//! collections that span lines and block scalars (`|`, `>`) are stepped over.

/// A line whose indentation matches no open block.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Fault {
    /// 1-based.
    pub line: u64,
    pub column: u64,
    /// The dotted path of the key on the bad line (as far as it can be told).
    pub field: String,
    pub message: String,
}

/// A line that holds a key.
struct KeyLine {
    /// Column of its key.
    indent: usize,
    key: String,
    line: u64,
    /// Whether it opens a block (`key:` with nothing after it).
    opens: bool,
}

impl KeyLine {
    /// The key and its line, as an open block names its opener.
    fn opener(&self) -> (String, u64) {
        (self.key.clone(), self.line)
    }
}

struct Open {
    /// Column of this block's keys.
    indent: usize,
    /// The key that opened it and its line (`None` for the root).
    key: Option<(String, u64)>,
}

/// The first mis-indented line of `text`, if any.
pub fn fault(text: &str) -> Option<Fault> {
    let mut open = vec![Open { indent: 0, key: None }];
    let mut previous: Option<KeyLine> = None;
    let mut flow_depth = 0i32;
    let mut block_scalar: Option<usize> = None;
    for (i, raw) in text.lines().enumerate() {
        let number = i as u64 + 1;
        let content = strip_comment(raw);
        let trimmed = content.trim_start_matches(' ');
        if trimmed.trim().is_empty() || trimmed.starts_with('\t') {
            continue;
        }
        let indent = content.len() - trimmed.len();
        if let Some(level) = block_scalar {
            if indent > level {
                continue;
            }
            block_scalar = None;
        }
        if flow_depth > 0 {
            flow_depth += depth_change(trimmed);
            continue;
        }
        // `- key: value` is a sequence item whose mapping's keys sit after the dash.
        let (item, body, key_indent) = match trimmed.strip_prefix("- ") {
            Some(rest) => (true, rest.trim_start(), indent + 2 + (rest.len() - rest.trim_start().len())),
            None => (false, trimmed, indent),
        };
        let Some((key, value)) = key_value(body) else {
            flow_depth += depth_change(body);
            continue;
        };
        let opens = value.is_empty();
        match &previous {
            Some(p) if p.opens => {
                // The first line of a block: deeper than its key, or a sequence at its column.
                let parent = open.last().map_or(0, |o| o.indent);
                if indent > parent || (item && indent == parent) {
                    open.push(Open { indent: key_indent, key: Some(p.opener()) });
                } else {
                    let (k, l) = p.opener();
                    return Some(fault_at(
                        number,
                        indent,
                        &open,
                        &key,
                        format!(
                            "`{k}:` on line {l} opens a block, but this line is not indented deeper than it ({}): its keys must sit deeper",
                            spaces(indent)
                        ),
                    ));
                }
            }
            _ => {
                if item && open.iter().any(|o| o.indent == key_indent) {
                    // Another item of an open sequence.
                    while open.last().is_some_and(|o| o.indent > key_indent) {
                        open.pop();
                    }
                } else {
                    let here = if item { key_indent } else { indent };
                    if let Some(KeyLine { indent: prev_indent, key: prev_key, line: prev_line, opens: false }) = &previous
                        && here > *prev_indent
                        && !item
                    {
                        return Some(fault_at(
                            number,
                            indent,
                            &open,
                            &key,
                            format!(
                                "this line is indented {}, deeper than `{prev_key}:` on line {prev_line} ({prev_indent}), whose value is on its line: YAML reads this line as more of that value; indent it as `{prev_key}` is, or put it under a key that ends with `:`",
                                spaces(indent)
                            ),
                        ));
                    }
                    if !open.iter().any(|o| o.indent == here || (item && o.indent == indent + 2)) {
                        let levels: Vec<String> = open.iter().map(|o| o.indent.to_string()).collect();
                        return Some(fault_at(
                            number,
                            indent,
                            &open,
                            &key,
                            format!(
                                "this line is indented {}, which matches no block above it (their keys sit at {} spaces{})",
                                spaces(indent),
                                levels.join(", "),
                                parent_text(&open)
                            ),
                        ));
                    }
                    while open.last().is_some_and(|o| o.indent > here) {
                        open.pop();
                    }
                    if item {
                        open.push(Open { indent: key_indent, key: previous.as_ref().map(KeyLine::opener) });
                    }
                }
            }
        }
        if is_block_scalar(value) {
            block_scalar = Some(indent);
        }
        flow_depth += depth_change(value);
        previous = Some(KeyLine { indent: key_indent, key, line: number, opens });
    }
    None
}

fn spaces(n: usize) -> String {
    if n == 1 { "1 space".into() } else { format!("{n} spaces") }
}

fn parent_text(open: &[Open]) -> String {
    match open.iter().rev().find_map(|o| o.key.as_ref()) {
        Some((k, l)) => format!("; the nearest, under `{k}:` on line {l}, at {}", open.last().map_or(0, |o| o.indent)),
        None => String::new(),
    }
}

fn fault_at(line: u64, indent: usize, open: &[Open], key: &str, message: String) -> Fault {
    let mut path: Vec<&str> =
        open.iter().filter(|o| o.indent < indent.max(1)).filter_map(|o| o.key.as_ref().map(|(k, _)| k.as_str())).collect();
    path.push(key);
    Fault { line, column: indent as u64 + 1, field: path.join("."), message }
}

/// `key: value` of a block mapping line (the value empty when the key opens a block).
fn key_value(body: &str) -> Option<(String, &str)> {
    let colon = body.find(':')?;
    let key = &body[..colon];
    let after = &body[colon + 1..];
    let plain = !key.is_empty() && key.chars().all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-');
    (plain && (after.is_empty() || after.starts_with(' '))).then(|| (key.to_string(), after.trim()))
}

fn is_block_scalar(value: &str) -> bool {
    value.starts_with('|') || value.starts_with('>')
}

/// Brackets opened minus closed, outside quotes.
fn depth_change(s: &str) -> i32 {
    let (mut depth, mut quote) = (0, None);
    for c in s.chars() {
        match (quote, c) {
            (None, '"' | '\'') => quote = Some(c),
            (Some(q), c) if c == q => quote = None,
            (None, '[' | '{') => depth += 1,
            (None, ']' | '}') => depth -= 1,
            _ => {}
        }
    }
    depth
}

/// The line without a trailing `# comment` (a `#` after a space, outside quotes).
fn strip_comment(line: &str) -> &str {
    let mut quote = None;
    let mut prev = ' ';
    for (i, c) in line.char_indices() {
        match (quote, c) {
            (None, '"' | '\'') => quote = Some(c),
            (Some(q), c) if c == q => quote = None,
            (None, '#') if prev == ' ' || prev == '\t' => return line[..i].trim_end(),
            _ => {}
        }
        prev = c;
    }
    line.trim_end()
}

#[cfg(test)]
mod tests {
    use super::*;

    const GOOD: &str = "name: x  # a comment\nbase:\n  mass: 2.3\n  inertia: [1, 2,\n    3, 4, 5, 6]\nrotors:\n  star: {count: 6}\narm:\n  joints:\n    - name: a\n      dh: {a: 0.2}\n    - name: b\n      type: revolute\n  tool: {xyz: [0, 0, 0]}\nkernels:\n  derivatives: true\n";

    #[test]
    fn a_well_indented_spec_has_no_fault() {
        assert_eq!(fault(GOOD), None);
        for spec in ["tilthex_arm2", "tilthex_arm4", "tilthex_arm7_urdf"] {
            let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("models/{spec}.yaml"));
            assert_eq!(fault(&std::fs::read_to_string(path).unwrap()), None, "{spec}");
        }
    }

    #[test]
    fn names_the_line_and_the_key_above() {
        let shallower = GOOD.replace("  inertia:", " inertia:");
        let f = fault(&shallower).unwrap();
        assert_eq!((f.line, f.column), (4, 2), "{f:?}");
        assert!(f.message.contains("matches no block") && f.message.contains("under `base:` on line 2"), "{}", f.message);
        let deeper = GOOD.replace("  inertia:", "   inertia:");
        let f = fault(&deeper).unwrap();
        assert_eq!(f.line, 4);
        assert!(f.message.contains("deeper than `mass:` on line 3"), "{}", f.message);
        assert_eq!(f.field, "base.inertia");
        let item = GOOD.replace("      type:", "     type:");
        let f = fault(&item).unwrap();
        assert_eq!(f.line, 13, "{f:?}");
        let block = GOOD.replace("  derivatives:", "derivatives:");
        let f = fault(&block).unwrap();
        assert!(f.message.contains("`kernels:` on line 15 opens a block"), "{}", f.message);
    }
}
