//! The two-link example of Korayem et al. against an independent symbolic model
//! (`ocp/korayem_model.json` of tandem-fixtures): the base at five times, and `M`, `h`, `K`,
//! the arm's accelerations and the end effector at four states, rigid and flexible.

#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use common::{korayem_arm as arm, korayem_base as base};
use serde_json::Value;
use tandem_ocp::model::MobileArm;

fn fixture() -> Value {
    let path = tandem_fixtures::fixtures_dir().join("ocp/korayem_model.json");
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    serde_json::from_str(&text).expect("fixture is JSON")
}

fn vec(v: &Value) -> Vec<f64> {
    v.as_array()
        .expect("array")
        .iter()
        .map(|x| x.as_f64().expect("number"))
        .collect()
}

/// Largest absolute difference, relative to the largest reference entry (at least 1).
fn rel_err(got: &[f64], want: &[f64]) -> f64 {
    assert_eq!(got.len(), want.len());
    let scale = want.iter().fold(1.0f64, |a, b| a.max(b.abs()));
    got.iter()
        .zip(want)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max)
        / scale
}

#[test]
fn base_motion_matches_the_fixture() {
    let f = fixture();
    let b = &f["base"];
    let motion = base();
    let t = vec(&b["t"]);
    let mut worst = 0.0f64;
    for (k, &tk) in t.iter().enumerate() {
        let s = motion.state(tk).expect("state");
        for (got, key) in [
            (s.position[0], "xf"),
            (s.position[1], "yf"),
            (s.position[2], "th0"),
            (s.velocity[2], "th0dot"),
        ] {
            let want = b[key][k].as_f64().expect("number");
            worst = worst.max((got - want).abs());
        }
    }
    println!("base: worst abs difference {worst:.3e}");
    assert!(worst < 1e-12, "base differs by {worst:e}");
    let th_end = motion.state(2.0).expect("state").position[2];
    assert!((th_end - 0.4348).abs() < 5e-5, "th0(2) = {th_end}");
}

#[test]
fn derived_values() {
    let a = arm(true);
    let mm = a.modal_masses();
    assert_eq!(mm.len(), 2);
    for m in &mm {
        assert!((m - 1.5).abs() < 1e-13, "modal mass {m}");
    }
    let k = a.stiffness();
    let want = 4.0 * (std::f64::consts::PI / 0.5).powi(4) * 0.5 / 2.0;
    assert!((want - 1_558.545_456_544_038_6).abs() < 1e-9);
    for i in 2..4 {
        assert!((k[(i, i)] - want).abs() < 1e-9 * want, "K {}", k[(i, i)]);
    }
    assert!(k[(2, 3)].abs() < 1e-9);
}

#[test]
fn arm_matches_the_fixture() {
    let f = fixture();
    let motion = base();
    for (name, flexible) in [("rigid", false), ("flexible", true)] {
        let a = arm(flexible);
        let model = &f["models"][name];
        let k_want = vec(&model["K_arm"]);
        let k = a.stiffness();
        let k_got: Vec<f64> = (0..a.n_arm()).map(|i| k[(i, i)]).collect();
        let ek = rel_err(&k_got, &k_want);
        assert!(ek < 1e-12, "{name}: K differs by {ek:e}");
        let sys = MobileArm::new(a.clone(), motion.clone());
        let (mut em, mut eh, mut ea, mut ee, mut eb) = (0.0f64, 0.0f64, 0.0f64, 0.0f64, 0.0f64);
        for st in model["states"].as_array().expect("states") {
            let t = st["t"].as_f64().expect("t");
            let q = vec(&st["q"]);
            let qd = vec(&st["qdot"]);
            let u = vec(&st["u"]);
            // The fixture's base columns are the prescribed motion at t.
            let b = motion.state(t).expect("base");
            let mut qb = b.position.to_vec();
            qb.extend_from_slice(&b.velocity);
            qb.extend_from_slice(&b.acceleration);
            let mut want_b = q[..3].to_vec();
            want_b.extend_from_slice(&qd[..3]);
            want_b.extend_from_slice(&vec(&st["base_qddot"]));
            eb = eb.max(rel_err(&qb, &want_b));
            let m = a.mass_matrix(&q).expect("M");
            let m_want: Vec<f64> = st["M"]
                .as_array()
                .expect("M")
                .iter()
                .flat_map(vec)
                .collect();
            let m_got: Vec<f64> = m.transpose().iter().copied().collect();
            em = em.max(rel_err(&m_got, &m_want));
            let h = a.bias(&q, &qd).expect("h");
            eh = eh.max(rel_err(h.as_slice(), &vec(&st["h"])));
            let na = a.n_arm();
            let acc = sys
                .arm_acceleration(t, &q[3..], &qd[3..], &u)
                .expect("accelerations");
            ea = ea.max(rel_err(acc.as_slice(), &vec(&st["arm_qddot"])));
            let e = sys.end_effector(t, &q[3..3 + na]).expect("end effector");
            ee = ee.max(rel_err(&e, &vec(&st["end_effector"])));
        }
        println!(
            "{name}: relative differences base {eb:.2e}, M {em:.2e}, h {eh:.2e}, qdd_a {ea:.2e}, \
             end effector {ee:.2e}"
        );
        for (what, e) in [
            ("base", eb),
            ("M", em),
            ("h", eh),
            ("accelerations", ea),
            ("end effector", ee),
        ] {
            assert!(e < 1e-10, "{name}: {what} differs by {e:e}");
        }
    }
}
