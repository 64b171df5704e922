//! The README's "From Rust" program is the crate's doctest: the two blocks must stay identical
//! (the doctest's hidden lines, which move to the repository root, aside).

use std::path::Path;

fn read(relative: &str) -> String {
    let file = Path::new(env!("CARGO_MANIFEST_DIR")).join(relative);
    std::fs::read_to_string(&file).unwrap_or_else(|e| panic!("{}: {e}", file.display()))
}

fn readme_program(readme: &str) -> Vec<String> {
    tandem_fixtures::readme_rust_block(readme, "### From Rust")
}

fn doctest_program(lib: &str) -> Vec<String> {
    tandem_fixtures::first_doctest(lib)
}

#[test]
fn the_readme_program_is_the_crate_doctest() {
    let readme = readme_program(&read("../../README.md"));
    let doctest = doctest_program(&read("src/lib.rs"));
    assert!(
        readme
            .iter()
            .any(|l| l.contains("tandem::load_model(\"robots/panda.urdf\")")),
        "{readme:#?}"
    );
    assert!(readme.iter().any(|l| l.contains("tandem::plan(")));
    assert_eq!(
        readme, doctest,
        "the README's From Rust block and the doctest of crates/tandem/src/lib.rs differ"
    );
}

#[test]
fn the_extraction_drops_only_hidden_lines() {
    let lib = "//! text\n//!\n//! ```\n//! fn main() {\n//! # setup();\n//!     run();\n//! #\n//! }\n//! ```\n//! more\n";
    assert_eq!(doctest_program(lib), ["fn main() {", "    run();", "}"]);
    let readme = "# T\n### From Rust\n\ntext\n\n```rust\nfn main() {\n    run();\n}\n```\n";
    assert_eq!(readme_program(readme), ["fn main() {", "    run();", "}"]);
}
