//! The README's "From Rust" program is the crate's doctest: the two blocks must stay identical
//! (the doctest's hidden lines, which move to the repository root, aside).

use std::path::Path;

fn read(relative: &str) -> String {
    let file = Path::new(env!("CARGO_MANIFEST_DIR")).join(relative);
    std::fs::read_to_string(&file).unwrap_or_else(|e| panic!("{}: {e}", file.display()))
}

/// The lines of the first ```rust block after the heading `### From Rust`.
fn readme_program(readme: &str) -> Vec<String> {
    let mut lines = readme.lines().skip_while(|l| *l != "### From Rust");
    assert!(
        lines.next().is_some(),
        "README.md has no '### From Rust' section"
    );
    let mut lines = lines.skip_while(|l| *l != "```rust");
    assert!(
        lines.next().is_some(),
        "the From Rust section has no ```rust block"
    );
    lines
        .take_while(|l| *l != "```")
        .map(str::to_string)
        .collect()
}

/// The visible lines of the first code block of the crate docs (`//!` lines of lib.rs).
fn doctest_program(lib: &str) -> Vec<String> {
    let docs = lib
        .lines()
        .take_while(|l| l.starts_with("//!"))
        .map(|l| l.strip_prefix("//! ").unwrap_or(&l[3..]));
    let mut lines = docs.skip_while(|l| *l != "```");
    assert!(lines.next().is_some(), "lib.rs's docs have no code block");
    lines
        .take_while(|l| *l != "```")
        .filter(|l| {
            let t = l.trim_start();
            !(t == "#" || t.starts_with("# "))
        })
        .map(str::to_string)
        .collect()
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
