#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]
//! The cooperative dynamics against `tandem-model` and finite differences.

mod common;
use common::*;
use nalgebra::{DVector, Vector3};
use tandem_coop::*;
use tandem_model::sample::SplitMix64;
use tandem_model::{ExternalWrench, rnea_with_wrenches};

/// At random (s, u, x) and random internal-force variables, every torque row equals the torque
/// `rnea_with_wrenches` computes with the wrench the force map gives, and the wrenches satisfy
/// the object equation for any internal forces.
fn rows_match_rnea(sys: &CoopSystem, seed: u64) {
    let mut r = SplitMix64::new(seed);
    let mut ws = sys.workspace();
    let mut pt = SystemPoint::new(sys);
    let mut rows = PointRows::default();
    let mut data: Vec<_> = sys.arms.iter().map(|a| a.model.create_data()).collect();
    let mut worst: f64 = 0.0;
    let mut worst_obj: f64 = 0.0;
    for _ in 0..40 {
        let s = r.uniform(0.0, 1.0);
        let (u, x) = (r.uniform(-30.0, 30.0), r.uniform(0.0, 20.0));
        let sd = x.sqrt();
        sys.eval_point(s, false, &mut ws, &mut pt).unwrap();
        for shares in [false, true] {
            if shares && !sys.grasps.iter().all(|g| g.contact == Contact::Rigid) {
                continue;
            }
            build_rows(sys, &pt, shares, &mut rows).unwrap();
            let (wrenches, vars): (Vec<Vec<f64>>, Vec<f64>) = if shares {
                let mut a: Vec<f64> = (0..sys.n_arms()).map(|_| r.uniform(0.0, 1.0)).collect();
                let t: f64 = a.iter().sum();
                a.iter_mut().for_each(|v| *v /= t);
                (rows.map.wrenches_shares(u, x, &a), a)
            } else {
                let z: Vec<f64> = (0..rows.nz).map(|_| r.uniform(-20.0, 20.0)).collect();
                (rows.map.wrenches_free(u, x, &z), z)
            };
            // Object equation.
            let req = rows.map.required(u, x);
            for c in 0..req.len() {
                let sum: f64 = wrenches.iter().map(|w| w[c]).sum();
                worst_obj = worst_obj.max((sum - req[c]).abs());
            }
            for (k, row) in rows.rows.iter().enumerate() {
                let LimitId::Torque { arm, joint } = row.id else {
                    continue;
                };
                let value = row.a * u
                    + row.b * x
                    + row.c
                    + if shares {
                        vars[row.arm] * (row.p * u + row.q * x + row.r)
                    } else {
                        rows.e_row(k).iter().zip(&vars).map(|(e, z)| e * z).sum()
                    };
                let a = &sys.arms[arm];
                let ap = &pt.arms[arm];
                let n = a.model.dof();
                let qd: Vec<f64> = ap.dq.iter().map(|d| d * sd).collect();
                let qdd: Vec<f64> = (0..n).map(|j| ap.dq[j] * u + ap.ddq[j] * x).collect();
                let w = rows.map.full(&wrenches[arm]);
                let f = w.fixed_rows::<3>(0).into_owned();
                let m_g = w.fixed_rows::<3>(3).into_owned() + (pt.object.com - ap.grasp).cross(&f);
                let tau = rnea_with_wrenches(
                    &a.model,
                    &mut data[arm],
                    &ap.q,
                    &qd,
                    &qdd,
                    &sys.gravity,
                    &[ExternalWrench {
                        frame: a.grasp_frame,
                        force: -f,
                        moment: -m_g,
                    }],
                )
                .unwrap();
                let scale = tau[joint].abs().max(1.0);
                worst = worst.max((tau[joint] - value).abs() / scale);
            }
        }
    }
    println!(
        "seed {seed}: torque rows vs rnea_with_wrenches {worst:.2e}, object equation {worst_obj:.2e}"
    );
    assert!(worst < 1e-10, "{worst}");
    assert!(worst_obj < 1e-10, "{worst_obj}");
}

#[test]
fn planar_rows_match_rnea_with_wrenches() {
    let (_, sys) = load("moon_ahmad_5_1.toml");
    rows_match_rnea(&sys, 1);
    let (_, sys) = load("coop_three_arms_plate.toml");
    rows_match_rnea(&sys, 2);
}

#[test]
fn spatial_rows_match_rnea_with_wrenches() {
    let sys = panda_pair([Contact::Rigid; 2], ForceModel::Free, 0.25);
    assert_eq!(sys.space, WrenchSpace::Spatial);
    rows_match_rnea(&sys, 3);
    let sys = panda_pair([Contact::Rigid, Contact::SoftPoint], ForceModel::Free, 0.25);
    rows_match_rnea(&sys, 4);
}

/// The object's velocity terms against finite differences of its path, and the required moment
/// against the time derivative of the angular momentum along a motion `s(t)`.
#[test]
fn object_terms_match_finite_differences() {
    let sys = panda_pair([Contact::Rigid; 2], ForceModel::Free, 0.25);
    let obj = &sys.object;
    let h = 1e-5;
    for s in [0.2, 0.5, 0.8] {
        let p = obj.eval(s, false);
        let (pp, pm) = (obj.eval(s + h, false), obj.eval(s - h, false));
        let fd = (pp.com - pm.com) / (2.0 * h);
        assert!((fd - p.dcom).amax() < 1e-9);
        let fd2 = (pp.com - 2.0 * p.com + pm.com) / (h * h);
        assert!((fd2 - p.ddcom).amax() < 1e-4);
        // omega from R(s+h) R(s-h)^T.
        let dr = tandem_path::rotation_log(&(pp.rot * pm.rot.transpose())) / (2.0 * h);
        assert!((dr - p.omega).amax() < 1e-8, "{dr:?} vs {:?}", p.omega);
        // The moment part of P: d/dt (I_w w) along s(t) with sdot(0)^2 = x, sddot = u.
        let (u, x) = (3.0, 2.0);
        let w = obj.required_wrench(&p, &sys.gravity);
        let moment = w.at(u, x).fixed_rows::<3>(3).into_owned();
        let ang_mom = |t: f64| {
            let st = s + x.sqrt() * t + 0.5 * u * t * t;
            let sd = x.sqrt() + u * t;
            let q = obj.eval(st, false);
            let iw = q.rot * obj.object.inertia * q.rot.transpose();
            iw * (q.omega * sd)
        };
        let dt = 1e-5;
        let fd_l = (ang_mom(dt) - ang_mom(-dt)) / (2.0 * dt);
        assert!((fd_l - moment).amax() < 1e-7, "{fd_l:?} vs {moment:?}");
        // The force part: m (a - g).
        let acc = |t: f64| {
            let st = s + x.sqrt() * t + 0.5 * u * t * t;
            obj.eval(st, false).com
        };
        let fd_a = (acc(dt) - 2.0 * acc(0.0) + acc(-dt)) / (dt * dt);
        let force = w.at(u, x).fixed_rows::<3>(0).into_owned();
        let expect = (fd_a - sys.gravity) * obj.object.mass;
        assert!((force - expect).amax() < 1e-4, "{force:?} vs {expect:?}");
    }
}

/// Each arm's joint path follows its grasp (forward kinematics), and its derivatives match
/// finite differences.
#[test]
fn joint_paths_follow_the_grasps() {
    let (_, sys) = load("moon_ahmad_5_1.toml");
    let mut ws = sys.workspace();
    let mut pt = SystemPoint::new(&sys);
    let mut data: Vec<_> = sys.arms.iter().map(|a| a.model.create_data()).collect();
    for s in [0.0, 0.13, 0.5, 0.77, 1.0] {
        sys.eval_point(s, false, &mut ws, &mut pt).unwrap();
        for (i, a) in sys.arms.iter().enumerate() {
            let f =
                tandem_model::frame_placement(&a.model, &mut data[i], &pt.arms[i].q, a.grasp_frame)
                    .unwrap();
            let target = pt.object.origin + pt.object.rot * sys.grasps[i].point;
            assert!((f.pos - target).norm() < 1e-9);
            // The grasp frame's velocity per unit s equals the grasp point's path derivative.
            let v = DVector::from_column_slice(&pt.arms[i].dq);
            let jv = pt.arms[i].jacobian.fixed_rows::<3>(0) * v;
            let r = pt.object.rot * sys.grasps[i].point;
            let dp = pt.object.dcom
                + pt.object
                    .omega
                    .cross(&(r - pt.object.rot * sys.object.object.com));
            assert!((Vector3::new(jv[0], jv[1], jv[2]) - dp).amax() < 1e-9);
        }
    }
}

/// The wrench split: with free internal forces the internal-force variables span exactly the
/// null space of the grasp matrix (they change the arms' wrenches, never their sum).
#[test]
fn internal_force_variables_do_not_move_the_object() {
    let sys = panda_pair([Contact::Rigid; 2], ForceModel::Free, 0.25);
    let mut ws = sys.workspace();
    let mut pt = SystemPoint::new(&sys);
    let mut rows = PointRows::default();
    sys.eval_point(0.4, false, &mut ws, &mut pt).unwrap();
    build_rows(&sys, &pt, false, &mut rows).unwrap();
    assert_eq!(
        rows.nz, 6,
        "two rigid spatial grasps leave 6 internal-force variables"
    );
    let base = rows.map.wrenches_free(1.0, 2.0, &[0.0; 6]);
    for k in 0..6 {
        let mut z = [0.0; 6];
        z[k] = 5.0;
        let w = rows.map.wrenches_free(1.0, 2.0, &z);
        let moved: f64 = (0..6).map(|c| (w[0][c] - base[0][c]).abs()).sum();
        assert!(moved > 1.0, "variable {k} must change arm 0's wrench");
        for c in 0..6 {
            let d = w[0][c] + w[1][c] - base[0][c] - base[1][c];
            assert!(d.abs() < 1e-12);
        }
    }
}
