//! Prints a URDF of one of [`tandem_model::sample::random_chain`]'s seeded random robots, for
//! tools that read URDF (the random soak against toppra and Pinocchio in `bench/peers/soak.py`).
//!
//! Run: `cargo run --release -p tandem-model --example random_urdf -- <seed> <dof>
//! [branch_probability]`.
//!
//! The chain is drawn with `actuators: false` (URDF has no gear ratio or rotor inertia), the
//! sampler's default prismatic and fixed-link probabilities and the given branch probability
//! (default 0: a serial chain). The sampler draws no position limits; the URDF gets
//! [-pi, pi] rad for revolute joints and [-0.5, 0.5] m for prismatic ones. Velocity and effort
//! limits are the sampler's. Each link's `<inertial>` carries its mass, centre of mass and the
//! rotational inertia about the centre of mass in link axes (`rpy` 0); the root link `base` has
//! none. Numbers are printed with Rust's shortest round-trip formatting, so the URDF describes
//! the sampled model exactly.

use std::fmt::Write;
use std::process::ExitCode;
use tandem_model::chain::{ChainSpec, InertiaSpec, JointType, LinkSpec};
use tandem_model::sample::{RandomChainOptions, random_chain};

fn v3(v: [f64; 3]) -> String {
    format!("{} {} {}", v[0], v[1], v[2])
}

fn link_xml(out: &mut String, link: &LinkSpec) -> Result<(), String> {
    let com = link.com.unwrap_or([0.0; 3]);
    let Some(InertiaSpec::Tensor {
        ixx,
        iyy,
        izz,
        ixy,
        ixz,
        iyz,
    }) = link.inertia
    else {
        return Err(format!(
            "link '{}': the sampler gave no inertia tensor",
            link.name
        ));
    };
    let _ = writeln!(out, "  <link name=\"{}\">", link.name);
    let _ = writeln!(out, "    <inertial>");
    let _ = writeln!(out, "      <origin xyz=\"{}\" rpy=\"0 0 0\"/>", v3(com));
    let _ = writeln!(out, "      <mass value=\"{}\"/>", link.mass);
    let _ = writeln!(
        out,
        "      <inertia ixx=\"{ixx}\" ixy=\"{ixy}\" ixz=\"{ixz}\" iyy=\"{iyy}\" iyz=\"{iyz}\" izz=\"{izz}\"/>"
    );
    let _ = writeln!(out, "    </inertial>");
    let _ = writeln!(out, "  </link>");
    Ok(())
}

fn urdf(chain: &ChainSpec) -> Result<String, String> {
    let mut out = String::new();
    let _ = writeln!(out, "<?xml version=\"1.0\"?>");
    let _ = writeln!(out, "<robot name=\"{}\">", chain.name);
    let _ = writeln!(out, "  <link name=\"{}\"/>", chain.base);
    let mut previous = chain.base.clone();
    for j in &chain.joints {
        let parent = j.parent.clone().unwrap_or_else(|| previous.clone());
        let kind = match j.kind {
            JointType::Revolute => "revolute",
            JointType::Continuous => "continuous",
            JointType::Prismatic => "prismatic",
            JointType::Fixed => "fixed",
        };
        let origin = j.origin.unwrap_or_default();
        let _ = writeln!(out, "  <joint name=\"{}\" type=\"{kind}\">", j.name);
        let _ = writeln!(out, "    <parent link=\"{parent}\"/>");
        let _ = writeln!(out, "    <child link=\"{}\"/>", j.link.name);
        let _ = writeln!(
            out,
            "    <origin xyz=\"{}\" rpy=\"{}\"/>",
            v3(origin.xyz),
            v3(origin.rpy)
        );
        if j.kind != JointType::Fixed {
            let range = if j.kind == JointType::Prismatic {
                0.5
            } else {
                std::f64::consts::PI
            };
            let _ = writeln!(out, "    <axis xyz=\"{}\"/>", v3(j.axis));
            let _ = writeln!(
                out,
                "    <limit lower=\"{}\" upper=\"{range}\" effort=\"{}\" velocity=\"{}\"/>",
                -range,
                j.limits.effort.unwrap_or(0.0),
                j.limits.velocity.unwrap_or(0.0)
            );
        }
        let _ = writeln!(out, "  </joint>");
        link_xml(&mut out, &j.link)?;
        previous = j.link.name.clone();
    }
    let _ = writeln!(out, "</robot>");
    Ok(out)
}

fn run() -> Result<String, String> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let usage = "usage: random_urdf <seed> <dof> [branch_probability]";
    let (Some(seed), Some(dof)) = (args.first(), args.get(1)) else {
        return Err(usage.into());
    };
    let seed: u64 = seed
        .parse()
        .map_err(|e| format!("seed '{seed}': {e} ({usage})"))?;
    let dof: usize = dof
        .parse()
        .map_err(|e| format!("dof '{dof}': {e} ({usage})"))?;
    let branch_probability: f64 = match args.get(2) {
        None => 0.0,
        Some(p) => p
            .parse()
            .map_err(|e| format!("branch_probability '{p}': {e} ({usage})"))?,
    };
    let opts = RandomChainOptions {
        dof,
        actuators: false,
        branch_probability,
        ..RandomChainOptions::default()
    };
    urdf(&random_chain(seed, &opts))
}

fn main() -> ExitCode {
    match run() {
        Ok(text) => {
            print!("{text}");
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("random_urdf: {e}");
            ExitCode::FAILURE
        }
    }
}
