#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]
//! Joint numbering of branched URDF trees equals Pinocchio's: depth-first from the root, the
//! child joints of each link by name. The expected orders were read off Pinocchio 4.1.0's
//! `buildModelFromUrdf` on these exact files (`model.names`).

use tandem_model::model_from_urdf_str;

/// `base` has two children, `a` (by joint `first`) and `b` (by joint `second`); `a` has the
/// child `c` (by joint `third`). Joint names are substituted per case.
fn branched(first: &str, second: &str, third: &str) -> String {
    let inertial = r#"<inertial><mass value="1"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial>"#;
    let limit = r#"<limit lower="-1" upper="1" effort="1" velocity="1"/>"#;
    format!(
        r#"<robot name="branch">
  <link name="base">{inertial}</link>
  <link name="a">{inertial}</link>
  <link name="b">{inertial}</link>
  <link name="c">{inertial}</link>
  <joint name="{first}" type="revolute"><parent link="base"/><child link="a"/><axis xyz="0 0 1"/>{limit}</joint>
  <joint name="{second}" type="revolute"><parent link="base"/><child link="b"/><origin xyz="0.1 0 0"/><axis xyz="0 1 0"/>{limit}</joint>
  <joint name="{third}" type="revolute"><parent link="a"/><child link="c"/><origin xyz="0 0 0.2"/><axis xyz="1 0 0"/>{limit}</joint>
</robot>"#
    )
}

fn order(urdf: &str) -> Vec<String> {
    model_from_urdf_str(urdf).unwrap().joint_names().to_vec()
}

#[test]
fn a_branch_is_numbered_depth_first() {
    // Pinocchio: a_j, z_j, m_j (the subtree of a_j before its sibling m_j).
    assert_eq!(order(&branched("a_j", "m_j", "z_j")), ["a_j", "z_j", "m_j"]);
}

#[test]
fn siblings_are_numbered_by_joint_name_not_file_order() {
    // Pinocchio: a_j, m_j, z_j (a_j comes second in the file but first by name).
    assert_eq!(order(&branched("m_j", "a_j", "z_j")), ["a_j", "m_j", "z_j"]);
    // Pinocchio: alpha, zeta, mid.
    assert_eq!(
        order(&branched("zeta", "alpha", "mid")),
        ["alpha", "zeta", "mid"]
    );
}
