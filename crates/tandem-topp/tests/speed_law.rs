//! A one-axis drive with a linear torque-speed law (half the torque at the speed limit, seed
//! 002's variable case) moved rest to rest: the time optimum is bang-bang with speed-dependent
//! acceleration, integrated here independently to 1e-7 in speed; NI's curve must match it and
//! NI's and DP's profiles converge to it,
//! and RA must refuse the speed-dependent rows with a clear message.

#![allow(clippy::unwrap_used, clippy::expect_used)]
use std::sync::Arc;
use tandem_model::model_from_toml_str;
use tandem_path::CubicSpline;
use tandem_topp::constraints::*;
use tandem_topp::planners::*;
use tandem_topp::{Grid, Problem};

#[test]
fn ni_and_dp_converge_to_the_bang_bang_optimum_under_a_torque_speed_law() {
    let m = model_from_toml_str(
        r#"
        name = "slide"
        gravity = [0, 0, -9.81]
        [[joint]]
        name = "x"
        type = "prismatic"
        axis = [1, 0, 0]
        limits = { effort = 742.2, velocity = 0.8467 }
        actuator = { torque_speed = { kind = "linear", fraction_at_velocity_limit = 0.5 } }
        link = { name = "cart", mass = 221.39 }
    "#,
    )
    .unwrap();
    let model = Arc::new(m);
    let path = Arc::new(CubicSpline::natural(&[0.0, 1.0], &[vec![0.0], vec![0.3]]).unwrap());
    let names = model.joint_names();
    let p = Problem::new(path)
        .with_model(model.clone())
        .with_constraint(Arc::new(JointVelocity::symmetric(names.clone(), &[0.8467])))
        .with_constraint(Arc::new(JointTorque::from_model(
            model.clone(),
            TorqueOptions::default(),
        )));
    // Closed form by fine integration: accel a(v) = T (1 - v / w0) / m from 0 to the switch.
    let (t_max, w0, mass, len, vmax) = (742.2f64, 0.8467 / 0.5, 221.39f64, 0.3f64, 0.8467f64);
    let acc = |v: f64| t_max * (1.0 - v / w0) / mass;
    // distance to accelerate to v: d(v) = int v / a(v) dv; symmetric braking.
    let mut v = 0.0;
    let mut d = 0.0;
    let mut t = 0.0;
    let h = 1e-7;
    let mut cruise_t = 0.0;
    loop {
        let dv = h;
        let vm = v + 0.5 * dv;
        if vm > vmax {
            break;
        }
        let dd = vm / acc(vm) * dv;
        if 2.0 * (d + dd) > len {
            break;
        }
        d += dd;
        t += dv / acc(vm);
        v += dv;
    }
    if 2.0 * d < len {
        cruise_t = (len - 2.0 * d) / v;
    }
    let t_exact = 2.0 * t + cruise_t;
    eprintln!("closed form {t_exact:.6} (v peak {v:.4}, cruise {cruise_t:.4})");
    let mut ni_err = Vec::new();
    for n in [100usize, 400, 1600] {
        let grid = Grid::uniform((0.0, 1.0), n).unwrap();
        let ni = solve_ni_detailed(&p, &grid, &NiSettings::default()).unwrap();
        let t_ni = ni.outcome.profile().unwrap().duration();
        let t_curve = ni.curve.as_ref().unwrap().duration();
        eprintln!(
            "N={n}: NI's integrated curve {t_curve:.6} ({:+.2e})",
            t_curve / t_exact - 1.0
        );
        assert!(
            (t_curve / t_exact - 1.0).abs() < 1e-4,
            "NI curve {t_curve} vs {t_exact}"
        );
        let t_dp = solve_dp(&p, &grid, &DpSettings::default())
            .unwrap()
            .outcome
            .profile()
            .unwrap()
            .duration();
        let (e_ni, e_dp) = (t_ni / t_exact - 1.0, t_dp / t_exact - 1.0);
        eprintln!("N={n}: NI {t_ni:.6} ({e_ni:+.2e}), DP {t_dp:.6} ({e_dp:+.2e})");
        // The profiles' durations use the gridpoint formula; both errors are of the grid.
        assert!(e_dp.abs() < 3e-3, "DP at N={n}: {t_dp} vs {t_exact}");
        if n == 1600 {
            assert!(e_dp.abs() < 1e-4, "DP at N={n}: {t_dp} vs {t_exact}");
        }
        ni_err.push(e_ni.abs());
    }
    // NI's output profile is its curve lowered until every stage's constant acceleration holds
    // at the stage's start (collocation): first order in the stage length (measured 5.1e-3,
    // 1.5e-3, 4.3e-4), while DP optimizes on the grid itself.
    assert!(
        ni_err[1] < ni_err[0] / 2.5 && ni_err[2] < ni_err[1] / 2.5 && ni_err[2] < 1e-3,
        "NI errors {ni_err:?}"
    );
    let grid = Grid::uniform((0.0, 1.0), 100).unwrap();
    let e = solve_ra(&p, &grid, &RaSettings::default()).err().unwrap();
    assert!(e.to_string().contains("NI or DP"), "{e}");
}
