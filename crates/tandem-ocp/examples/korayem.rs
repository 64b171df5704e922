//! Korayem et al.'s arm on its wheeled base in Rust, without a scenario file: two links of
//! 0.5 m and 3 kg (flexible with one simply supported mode each when run with `--flexible`),
//! a 1 kg payload, the base's point F on a line from (1, 1) to (2, 1.5) m in 2 s, DC motor
//! bounds, and the sweep over the joint-speed weight, each case checked independently.
//!
//! Run: `cargo run --release -p tandem-ocp --example korayem [-- --flexible]`.

use tandem_ocp::model::{
    ArmSpec, BaseMotion, BasePath, BaseSpec, Link, MobileArm, ModeFamily, TimeLaw,
};
use tandem_ocp::ocp::check::CheckSettings;
use tandem_ocp::ocp::study::{ArmTask, RigidStart};
use tandem_ocp::ocp::sweep::ContinuationSettings;
use tandem_ocp::ocp::{Boundary, ControlBounds};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let flexible = std::env::args().any(|a| a == "--flexible");
    let link = if flexible {
        Link::flexible(0.5, 3.0, 4.0, 1, ModeFamily::SimplySupported)
    } else {
        Link::rigid(0.5, 3.0)
    };
    let arm = ArmSpec::new(vec![link.clone(), link])
        .with_payload(1.0, 0.0)
        .build()?;
    let base = BaseMotion::new(BaseSpec::Path {
        path: BasePath::Line {
            from: [1.0, 1.0],
            to: [2.0, 1.5],
        },
        law: TimeLaw::Quintic { t0: 0.0, tf: 2.0 },
        l0: 0.4,
        heading0: 0.0,
    })?;
    // The state is x = [joint angles, modes, their rates]; every component fixed at both ends.
    let na = arm.n_arm();
    let (mut start, mut end) = (vec![0.0; 2 * na], vec![0.0; 2 * na]);
    start[..2].copy_from_slice(&[90f64.to_radians(), 120f64.to_radians()]);
    end[..2].copy_from_slice(&[30f64.to_radians(), 60f64.to_radians()]);
    let task = ArmTask {
        bounds: ControlBounds::motor_lines(&[10.0, 10.0], &[3.5, 3.5], &[na, na + 1], 2 * na)?,
        boundary: Boundary::fixed(&start, &end),
        system: MobileArm::new(arm, base),
        t_final: 2.0,
        control_weight: vec![0.1, 0.1],
        joint_angle_weight: 0.0,
        joint_speed_weights: vec![0.1, 1.0, 10.0, 100.0],
        continuation: ContinuationSettings::default(),
        guess_nodes: 21,
        rigid_start: RigidStart::Fallback,
        samples: 401,
        check_tolerance: 1e-3,
        check: CheckSettings {
            box_divisions: 20,
            ..CheckSettings::default()
        },
    };
    for case in task.solve(&mut |_, _| {})? {
        let f = &case.figures;
        let checked = case.check.as_ref().is_some_and(|c| c.ok);
        println!(
            "w = {:>5}: {}, cost {:.4}, joint speeds in [{:+.3}, {:+.3}] rad/s, {} nodes, checks {}",
            f.weight,
            f.status,
            f.cost,
            f.joint_speed_min,
            f.joint_speed_max,
            f.solver.nodes,
            if checked { "pass" } else { "FAIL" }
        );
    }
    Ok(())
}
