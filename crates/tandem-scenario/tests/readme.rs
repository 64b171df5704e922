//! The README's "A scenario file from Rust" program is this crate's doctest: the two blocks
//! must stay identical (the doctest's hidden line, which moves to the repository root, aside).

use std::path::Path;

fn read(relative: &str) -> String {
    let file = Path::new(env!("CARGO_MANIFEST_DIR")).join(relative);
    std::fs::read_to_string(&file).unwrap_or_else(|e| panic!("{}: {e}", file.display()))
}

#[test]
fn the_readme_scenario_program_is_the_crate_doctest() {
    let readme = tandem_fixtures::readme_rust_block(
        &read("../../README.md"),
        "### A scenario file from Rust",
    );
    let doctest = tandem_fixtures::first_doctest(&read("src/lib.rs"));
    assert!(readme.iter().any(|l| l.contains("Scenario::load(")));
    assert_eq!(
        readme, doctest,
        "the README's scenario block and the doctest of crates/tandem-scenario/src/lib.rs differ"
    );
}
