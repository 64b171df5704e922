//! Loads the bundled Panda URDF, evaluates inverse dynamics, the mass matrix and the tool
//! Jacobian at one state, and checks `tau = M a + nle`.
//! Run: `cargo run --release -p tandem-model --example 01_dynamics [repetitions]`.

#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

use tandem_model::*;

fn main() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../robots/panda.urdf");
    let model = model_from_urdf_file(path).unwrap();
    let mut data = model.create_data();
    let q = [0.1, -0.4, 0.3, -2.0, 0.2, 1.6, 0.5];
    let v = [0.5, -0.2, 0.1, 0.3, -0.6, 0.2, 0.9];
    let a = [1.0, 0.5, -0.5, 0.2, 0.1, -1.0, 0.3];
    let repetitions: usize = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(1);
    let mut sum = 0.0;
    for k in 0..repetitions {
        let mut qk = q;
        qk[0] += 1e-9 * k as f64;
        sum += rnea(&model, &mut data, &qk, &v, &a).unwrap()[0];
    }
    let tau = rnea(&model, &mut data, &q, &v, &a).unwrap().to_vec();
    let m = crba(&model, &mut data, &q).unwrap().clone();
    let nle = nonlinear_effects(&model, &mut data, &q, &v)
        .unwrap()
        .to_vec();
    let frame = model.last_body_frame().unwrap();
    let x = frame_placement(&model, &mut data, &q, frame).unwrap();
    println!("model '{}' with {} joints", model.name(), model.dof());
    println!("tau = {tau:.4?} N m");
    let worst = (0..7)
        .map(|i| ((0..7).map(|j| m[(i, j)] * a[j]).sum::<f64>() + nle[i] - tau[i]).abs())
        .fold(0.0, f64::max);
    println!("max |M a + nle - tau| = {worst:.2e} N m");
    println!(
        "tool frame '{}' at {:.4?} m",
        model.frame(frame).unwrap().name,
        x.pos.as_slice()
    );
    if repetitions > 1 {
        println!("(checksum over {repetitions} RNEA calls: {sum:.6})");
    }
}
