#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]
//! The repository's bundled robots and benchmark problems (used by the examples, the benchmarks
//! and `tandem solve`) are byte-identical to the reference fixtures the tests compare against, so
//! that a figure measured on one is a figure about the other.

use std::path::Path;

fn compare(bundled: &str, fixture: &str) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let a = std::fs::read(root.join(bundled))
        .unwrap_or_else(|e| panic!("cannot read bundled copy {bundled}: {e}"));
    let b = std::fs::read(tandem_fixtures::fixture(fixture))
        .unwrap_or_else(|e| panic!("cannot read fixture {fixture}: {e}"));
    assert!(
        a == b,
        "{bundled} differs from the fixture {fixture}: copy the fixture over it (or regenerate both)"
    );
}

#[test]
fn bundled_urdfs_equal_the_fixture_urdfs() {
    for robot in ["panda", "ur5"] {
        compare(
            &format!("robots/{robot}.urdf"),
            &format!("robots/{robot}.urdf"),
        );
    }
}

#[test]
fn bundled_problems_equal_the_fixture_problems() {
    for name in ["a_panda_va", "b2_panda_vat_tight", "c_ur5_vt"] {
        compare(
            &format!("bench/problems/{name}.json"),
            &format!("topp/problems/{name}.json"),
        );
    }
}

#[test]
fn every_dynamics_fixture_names_its_urdf_by_its_sha256() {
    // limits.json records each URDF's sha256; the dynamics files were made from those URDFs.
    let limits: serde_json::Value = tandem_fixtures::read_json("robots/limits.json");
    for robot in ["panda", "ur5"] {
        let dynamics: serde_json::Value =
            tandem_fixtures::read_json(&format!("dynamics/{robot}.json"));
        assert_eq!(
            dynamics["urdf_sha256"], limits[robot]["urdf_sha256"],
            "{robot}: dynamics fixture made from another URDF than limits.json records"
        );
    }
}
