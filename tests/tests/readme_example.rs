//! The README's flight-computer example is the example the tests compile and run: its text
//! must appear in the README as it is in `controller/examples/flight_computer.rs`.

#[test]
fn the_readme_shows_the_compiled_example() {
    let root = skyarm_tests::workspace_root();
    let readme = std::fs::read_to_string(root.join("README.md")).unwrap();
    let example = std::fs::read_to_string(root.join("controller/examples/flight_computer.rs")).unwrap();
    let body = &example[example.find("use skyarm_controller").expect("the example's first line")..];
    assert!(readme.contains(body), "README's \"On a flight computer\" example differs from controller/examples/flight_computer.rs");
}

#[test]
fn the_readme_shows_the_compiled_batched_example() {
    let root = skyarm_tests::workspace_root();
    let readme = std::fs::read_to_string(root.join("README.md")).unwrap();
    let example = std::fs::read_to_string(root.join("generated/examples/batched_states.rs")).unwrap();
    let start = example.find("    use skyarm_generated").expect("the example's first line");
    let body = &example[start..start + example[start..].find("\n}\n").expect("the end of main")];
    let body: String = body.lines().map(|l| l.strip_prefix("    ").unwrap_or(l)).collect::<Vec<_>>().join("\n");
    assert!(readme.contains(body.trim_end()), "README's \"Batched kernels\" example differs from generated/examples/batched_states.rs");
}
