//! `tandem dynamics`: inspect a model's kinematics and dynamics at given states.

use crate::exit::CliError;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use tandem_model::{
    FrameId, Model, crba, frame_jacobian, frame_placement, gravity_torques, model_from_file,
    nonlinear_effects, rnea,
};

/// Arguments of `tandem dynamics`.
#[derive(clap::Args, Debug)]
#[command(
    after_help = "Examples:\n  tandem dynamics robots/panda.urdf\n  tandem dynamics robots/panda.urdf --states states.json --json\n\nstates.json is a JSON array of objects {\"q\": [...], \"v\": [...], \"a\": [...]} (rad, rad/s, rad/s^2;\nv and a default to zeros). Gravity is the model's: (0, 0, -9.81) m/s^2 for URDF files."
)]
pub struct DynamicsArgs {
    /// Robot model: a URDF file (.urdf) or a Tandem model file (.toml).
    pub model: PathBuf,
    /// JSON file with the states to evaluate; without it, the model is summarized at q = 0.
    #[arg(long)]
    pub states: Option<PathBuf>,
    /// Frame for placement and Jacobian (default: the child link of the last movable joint).
    #[arg(long)]
    pub frame: Option<String>,
    /// Print one JSON object on stdout instead of the readable summary.
    #[arg(long)]
    pub json: bool,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct StateIn {
    q: Vec<f64>,
    #[serde(default)]
    v: Option<Vec<f64>>,
    #[serde(default)]
    a: Option<Vec<f64>>,
}

#[derive(Serialize)]
struct FrameOut {
    name: String,
    position: [f64; 3],
    rotation: [[f64; 3]; 3],
}

#[derive(Serialize)]
struct ResultOut {
    q: Vec<f64>,
    v: Vec<f64>,
    a: Vec<f64>,
    tau: Vec<f64>,
    #[serde(rename = "M")]
    mass_matrix: Vec<Vec<f64>>,
    nle: Vec<f64>,
    g: Vec<f64>,
    frame: FrameOut,
    jacobian: Vec<Vec<f64>>,
}

#[derive(Serialize)]
struct Output {
    model: String,
    dof: usize,
    joint_names: Vec<String>,
    gravity: [f64; 3],
    results: Vec<ResultOut>,
}

/// One joint state: positions, velocities, accelerations (each length dof).
type State = (Vec<f64>, Vec<f64>, Vec<f64>);

fn read_states(path: &Path, model: &Model) -> Result<Vec<State>, CliError> {
    let text = std::fs::read_to_string(path).map_err(|e| {
        CliError::input(format!("cannot read states file '{}': {e}", path.display()))
    })?;
    let states: Vec<StateIn> = serde_json::from_str(&text).map_err(|e| {
        CliError::input(format!(
            "{}:{}:{}: {} (expected a JSON array of {{\"q\": [...], \"v\": [...], \"a\": [...]}})",
            path.display(),
            e.line(),
            e.column(),
            e
        ))
    })?;
    let n = model.dof();
    let mut out = Vec::with_capacity(states.len());
    for (k, s) in states.into_iter().enumerate() {
        let v = s.v.unwrap_or_else(|| vec![0.0; n]);
        let a = s.a.unwrap_or_else(|| vec![0.0; n]);
        for (field, x) in [("q", &s.q), ("v", &v), ("a", &a)] {
            if x.len() != n {
                return Err(CliError::input(format!(
                    "{}: state {k}: field '{field}' has {} values, the model '{}' has {n} joints",
                    path.display(),
                    x.len(),
                    model.name()
                )));
            }
        }
        out.push((s.q, v, a));
    }
    Ok(out)
}

fn evaluate(
    model: &Model,
    frame: FrameId,
    q: &[f64],
    v: &[f64],
    a: &[f64],
) -> Result<ResultOut, tandem_model::ModelError> {
    let mut data = model.create_data();
    let n = model.dof();
    let tau = rnea(model, &mut data, q, v, a)?.to_vec();
    let m = crba(model, &mut data, q)?;
    let mass_matrix = (0..n)
        .map(|i| (0..n).map(|j| m[(i, j)]).collect())
        .collect();
    let nle = nonlinear_effects(model, &mut data, q, v)?.to_vec();
    let g = gravity_torques(model, &mut data, q)?.to_vec();
    let x = frame_placement(model, &mut data, q, frame)?;
    let jac = frame_jacobian(model, &mut data, q, frame)?;
    let jacobian = (0..6)
        .map(|i| (0..n).map(|j| jac[(i, j)]).collect())
        .collect();
    Ok(ResultOut {
        q: q.to_vec(),
        v: v.to_vec(),
        a: a.to_vec(),
        tau,
        mass_matrix,
        nle,
        g,
        frame: FrameOut {
            name: model.frame(frame)?.name.clone(),
            position: [x.pos.x, x.pos.y, x.pos.z],
            rotation: [0, 1, 2].map(|i| [0, 1, 2].map(|j| x.rot[(i, j)])),
        },
        jacobian,
    })
}

/// Runs `tandem dynamics`; returns the JSON value printed (for `--json`) or prints a summary.
pub fn run(args: &DynamicsArgs) -> Result<serde_json::Value, CliError> {
    let model = model_from_file(&args.model).map_err(|e| CliError::input(e.to_string()))?;
    let frame = match &args.frame {
        Some(name) => model.frame_id(name).map_err(|_| {
            let names: Vec<&str> = model.frames().iter().map(|f| f.name.as_str()).collect();
            CliError::input(format!(
                "--frame: model '{}' has no frame '{name}' (frames: {})",
                model.name(),
                names.join(", ")
            ))
        })?,
        None => model.last_body_frame().ok_or_else(|| {
            CliError::input(format!("model '{}' has no movable joint", model.name()))
        })?,
    };
    let states = match &args.states {
        Some(p) => read_states(p, &model)?,
        None => {
            let z = vec![0.0; model.dof()];
            vec![(z.clone(), z.clone(), z)]
        }
    };
    let mut results = Vec::with_capacity(states.len());
    for (k, (q, v, a)) in states.iter().enumerate() {
        let r = evaluate(&model, frame, q, v, a).map_err(|e| {
            CliError::input(match &args.states {
                Some(p) => format!("{}: state {k}: {e}", p.display()),
                None => e.to_string(),
            })
        })?;
        results.push(r);
    }
    let g = model.gravity();
    let out = Output {
        model: model.name().to_string(),
        dof: model.dof(),
        joint_names: model.joint_names(),
        gravity: [g.x, g.y, g.z],
        results,
    };
    if !args.json {
        print_summary(&model, &out);
    }
    serde_json::to_value(&out).map_err(|e| CliError::internal(e.to_string()))
}

fn fmt_vec(x: &[f64]) -> String {
    let items: Vec<String> = x.iter().map(|v| format!("{v:>10.4}")).collect();
    items.join(" ")
}

fn print_summary(model: &Model, out: &Output) {
    println!(
        "model '{}': {} joints, gravity ({}, {}, {}) m/s^2",
        out.model, out.dof, out.gravity[0], out.gravity[1], out.gravity[2]
    );
    println!(
        "  {:<22} {:>9} {:>12} {:>12} {:>10} {:>10} {:>10}",
        "joint", "kind", "lower", "upper", "velocity", "effort", "armature"
    );
    for (i, b) in model.bodies().iter().enumerate() {
        let l = &b.joint.limits;
        println!(
            "  {:<22} {:>9} {:>12.4} {:>12.4} {:>10.4} {:>10.4} {:>10.3e}",
            b.joint.name,
            format!("{:?}", b.joint.kind).to_lowercase(),
            l.lower,
            l.upper,
            l.velocity,
            l.effort,
            model.armature()[i]
        );
    }
    for (k, r) in out.results.iter().enumerate() {
        println!("state {k}:");
        println!("  q    {}", fmt_vec(&r.q));
        println!("  v    {}", fmt_vec(&r.v));
        println!("  a    {}", fmt_vec(&r.a));
        println!("  tau  {}  N m", fmt_vec(&r.tau));
        println!("  nle  {}  N m", fmt_vec(&r.nle));
        println!("  g    {}  N m", fmt_vec(&r.g));
        let diag: Vec<f64> = (0..out.dof).map(|i| r.mass_matrix[i][i]).collect();
        println!("  diag(M) {}  kg m^2", fmt_vec(&diag));
        println!(
            "  frame '{}' at ({:.4}, {:.4}, {:.4}) m",
            r.frame.name, r.frame.position[0], r.frame.position[1], r.frame.position[2]
        );
    }
}
