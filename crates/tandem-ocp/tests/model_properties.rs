//! Properties of the arm models on seeded random arms and states: `M` symmetric positive
//! definite, `h` the Christoffel form of `dM/dq` (finite differences), the exact Jacobians of
//! the state equation against finite differences, the cantilever mode shapes, and bad input
//! reported as errors.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use nalgebra::DMatrix;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use tandem_ocp::model::{
    Arm, ArmSpec, BaseMotion, BasePath, BaseSpec, Damping, JointAngles, Link, MassFunction,
    MassProfile, MobileArm, ModeFamily, ModelError, PointMass, TimeLaw, cantilever_root,
    mode_shape,
};

/// The arms the properties are checked on: n = 2 and 3, rigid and flexible, both families
/// (clamped-free with tip-tangent angles), with and without payload inertia, hubs, damping
/// and a non-uniform mass profile.
fn arms() -> Vec<(String, Arm)> {
    let mut out = Vec::new();
    for n in [2usize, 3] {
        for kind in ["rigid", "ss-chord", "ss-tangent", "cf-tangent"] {
            let links: Vec<Link> = (0..n)
                .map(|i| {
                    let l = 0.4 + 0.1 * i as f64;
                    let m = 2.0 + i as f64;
                    match kind {
                        "rigid" => Link::rigid(l, m),
                        "ss-chord" | "ss-tangent" => Link::flexible(
                            l,
                            m,
                            3.0 + i as f64,
                            1 + i % 2,
                            ModeFamily::SimplySupported,
                        ),
                        _ => Link::flexible(l, m, 5.0, 2, ModeFamily::ClampedFree),
                    }
                })
                .collect();
            let angles = if kind.ends_with("chord") || kind == "rigid" {
                JointAngles::Chord
            } else {
                JointAngles::TipTangent
            };
            let mut spec = ArmSpec::new(links)
                .with_payload(0.7, 0.01)
                .with_joint_angles(angles);
            if n == 3 {
                spec = spec.with_hubs(vec![
                    PointMass {
                        mass: 0.5,
                        inertia: 0.002,
                    };
                    n
                ]);
                // A tapered first link.
                let l = spec.links[0].length;
                spec.links[0] = spec.links[0]
                    .clone()
                    .with_mass_profile(MassProfile::Samples {
                        x: vec![0.0, 0.5 * l, l],
                        rho: vec![7.0, 5.0, 3.0],
                    });
            }
            out.push((format!("n={n} {kind}"), spec.build().expect("arm")));
        }
    }
    out
}

fn random_state(arm: &Arm, r: &mut ChaCha8Rng) -> (Vec<f64>, Vec<f64>) {
    let n = arm.n_links();
    let nq = arm.n_full();
    let q: Vec<f64> = (0..nq)
        .map(|i| {
            if i < 2 {
                r.random_range(-1.0..1.0)
            } else if i < 3 + n {
                r.random_range(-3.0..3.0)
            } else {
                r.random_range(-0.03..0.03)
            }
        })
        .collect();
    let qd: Vec<f64> = (0..nq)
        .map(|i| {
            if i < 3 + n {
                r.random_range(-2.0..2.0)
            } else {
                r.random_range(-0.5..0.5)
            }
        })
        .collect();
    (q, qd)
}

#[test]
fn mass_matrix_is_symmetric_positive_definite() {
    let mut r = ChaCha8Rng::seed_from_u64(7);
    let cases = tandem_fixtures::random_cases(20);
    for (name, arm) in arms() {
        let mut worst_asym = 0.0f64;
        let mut min_eig = f64::INFINITY;
        for _ in 0..cases {
            let (q, _) = random_state(&arm, &mut r);
            let m = arm.mass_matrix(&q).unwrap();
            worst_asym = worst_asym.max((&m - m.transpose()).abs().max());
            // The arm block is positive definite.
            let (maa, _) = arm.mass_blocks(&q).unwrap();
            assert!(
                maa.clone().cholesky().is_some(),
                "{name}: M_aa not PD at {q:?}"
            );
            let scale = maa.amax();
            min_eig = min_eig.min(maa.symmetric_eigen().eigenvalues.min() / scale);
            // The full matrix is singular only along (th0, th_1) = (1, -1), which turns
            // nothing (th_1 is measured from th0): null there, definite without the th0 row.
            let mut v = nalgebra::DVector::zeros(m.nrows());
            v[2] = 1.0;
            v[3] = -1.0;
            assert!(
                (&m * &v).amax() < 1e-14 * m.amax(),
                "{name}: M (e_th0 - e_th1) != 0"
            );
            let keep: Vec<usize> = (0..m.nrows()).filter(|&i| i != 2).collect();
            let red = m.select_rows(&keep).select_columns(&keep);
            let e = red.amax();
            let e = red.symmetric_eigen().eigenvalues.min() / e;
            min_eig = min_eig.min(e);
        }
        assert!(worst_asym == 0.0, "{name}: asymmetry {worst_asym:e}");
        assert!(
            min_eig > 1e-9,
            "{name}: smallest eigenvalue / largest entry {min_eig:e}"
        );
    }
}

/// Derivative of `g` at `x` along coordinate `k`, fourth-order central differences.
fn diff<F: Fn(&[f64]) -> DMatrix<f64>>(g: F, x: &[f64], k: usize, h: f64) -> DMatrix<f64> {
    let at = |s: f64| {
        let mut y = x.to_vec();
        y[k] += s;
        g(&y)
    };
    (at(-2.0 * h) - at(2.0 * h) + (at(h) - at(-h)) * 8.0) / (12.0 * h)
}

#[test]
fn bias_is_the_christoffel_form_of_dm_dq() {
    let mut r = ChaCha8Rng::seed_from_u64(11);
    let cases = tandem_fixtures::random_cases(20);
    let mut worst = 0.0f64;
    for (name, arm) in arms() {
        let nq = arm.n_full();
        for _ in 0..cases / 2 {
            let (q, qd) = random_state(&arm, &mut r);
            // Small steps on the modes: the payload's inertia turns with atan(w'(L)), whose
            // higher derivatives in the amplitudes are large.
            let n = arm.n_links();
            let dm: Vec<DMatrix<f64>> = (0..nq)
                .map(|k| {
                    let h = if k < 3 + n { 2e-3 } else { 2e-5 };
                    diff(|y| arm.mass_matrix(y).unwrap(), &q, k, h)
                })
                .collect();
            let h = arm.bias(&q, &qd).unwrap();
            let scale = h.amax().max(1.0);
            for i in 0..nq {
                let mut c = 0.0;
                for j in 0..nq {
                    for k in 0..nq {
                        c += (dm[k][(i, j)] - 0.5 * dm[i][(j, k)]) * qd[j] * qd[k];
                    }
                }
                let e = (c - h[i]).abs() / scale;
                worst = worst.max(e);
                assert!(
                    e < 1e-9,
                    "{name}: h[{i}] = {} vs Christoffel {c} (rel {e:e})",
                    h[i]
                );
            }
        }
    }
    println!(
        "h vs Christoffel of finite-difference dM/dq: worst {worst:.2e} (relative to max(1, |h|))"
    );
}

fn moving_base() -> BaseMotion {
    BaseMotion::new(BaseSpec::Path {
        path: BasePath::Polyline {
            points: vec![[0.0, 0.0], [1.0, 0.5], [1.5, 1.5]],
        },
        law: TimeLaw::Quintic { t0: 0.0, tf: 3.0 },
        l0: 0.3,
        heading0: 0.2,
    })
    .unwrap()
}

#[test]
fn state_jacobians_match_finite_differences() {
    let mut r = ChaCha8Rng::seed_from_u64(5);
    let mut worst = 0.0f64;
    for (name, arm) in arms() {
        let mut spec = arm.spec().clone();
        if spec.links.iter().any(|l| l.flex.is_some()) {
            spec.damping = Damping::ModalRatio(0.02);
        }
        let arm = spec.build().unwrap();
        let sys = MobileArm::new(arm.clone(), moving_base());
        let (na, n) = (arm.n_arm(), arm.n_links());
        for _ in 0..3 {
            let (q, qd) = random_state(&arm, &mut r);
            let mut x = q[3..].to_vec();
            x.extend_from_slice(&qd[3..]);
            let u: Vec<f64> = (0..n).map(|_| r.random_range(-5.0..5.0)).collect();
            let t = r.random_range(0.1..2.9);
            let jac = sys.state_jacobians(t, &x, &u).unwrap();
            let f = sys.state_derivative(t, &x, &u).unwrap();
            assert_eq!(jac.f, f);
            let fx = |y: &[f64]| {
                DMatrix::from_column_slice(
                    2 * na,
                    1,
                    sys.state_derivative(t, y, &u).unwrap().as_slice(),
                )
            };
            let fu = |v: &[f64]| {
                DMatrix::from_column_slice(
                    2 * na,
                    1,
                    sys.state_derivative(t, &x, v).unwrap().as_slice(),
                )
            };
            for k in 0..2 * na {
                let h = if k < n || (k >= na && k < na + n) {
                    1e-3
                } else {
                    1e-5
                };
                let col = diff(fx, &x, k, h);
                let scale = col.amax().max(1.0);
                let e = (col.column(0) - jac.dfdx.column(k)).amax() / scale;
                worst = worst.max(e);
                assert!(e < 1e-6, "{name}: df/dx column {k} differs by {e:e}");
            }
            for k in 0..n {
                let col = diff(fu, &u, k, 1e-2);
                let e = (col.column(0) - jac.dfdu.column(k)).amax() / col.amax().max(1.0);
                worst = worst.max(e);
                assert!(e < 1e-8, "{name}: df/du column {k} differs by {e:e}");
            }
        }
    }
    println!("Jacobians vs finite differences: worst {worst:.2e}");
}

/// `linearize` and `costate_flow` (the virtual power with closed-form link sums) against
/// `state_jacobians` (point by point, through `M` and `h`), and their second derivatives
/// against finite differences of `f_x' lambda`.
#[test]
fn second_derivatives_match_finite_differences() {
    let mut r = ChaCha8Rng::seed_from_u64(11);
    let mut worst = [0.0f64; 3];
    for (name, arm) in arms() {
        let mut spec = arm.spec().clone();
        if spec.links.iter().any(|l| l.flex.is_some()) {
            spec.damping = Damping::ModalRatio(0.02);
        }
        let arm = spec.build().unwrap();
        let sys = MobileArm::new(arm.clone(), moving_base());
        let (na, n) = (arm.n_arm(), arm.n_links());
        for _ in 0..3 {
            let (q, qd) = random_state(&arm, &mut r);
            let mut x = q[3..].to_vec();
            x.extend_from_slice(&qd[3..]);
            let u: Vec<f64> = (0..n).map(|_| r.random_range(-5.0..5.0)).collect();
            let lambda: Vec<f64> = (0..2 * na).map(|_| r.random_range(-3.0..3.0)).collect();
            let t = r.random_range(0.1..2.9);
            let lin = sys.linearize(t, &x, &u, &lambda).unwrap();
            let jac = sys.state_jacobians(t, &x, &u).unwrap();
            let rel = |a: &DMatrix<f64>, b: &DMatrix<f64>| (a - b).amax() / b.amax().max(1.0);
            let f =
                |v: &nalgebra::DVector<f64>| DMatrix::from_column_slice(2 * na, 1, v.as_slice());
            let e = rel(&f(&lin.f), &f(&jac.f))
                .max(rel(&lin.dfdx, &jac.dfdx))
                .max(rel(&lin.dfdu, &jac.dfdu));
            worst[0] = worst[0].max(e);
            assert!(e < 1e-11, "{name}: first derivatives differ by {e:e}");
            let flow = |y: &[f64], v: &[f64]| {
                DMatrix::from_column_slice(2 * na, 1, &sys.costate_flow(t, y, v, &lambda).unwrap())
            };
            let lam = nalgebra::DVector::from_column_slice(&lambda);
            let direct = jac.dfdx.transpose() * &lam;
            let e = rel(
                &flow(&x, &u),
                &DMatrix::from_column_slice(2 * na, 1, direct.as_slice()),
            );
            worst[1] = worst[1].max(e);
            assert!(e < 1e-11, "{name}: f_x' lambda differs by {e:e}");
            for k in 0..2 * na {
                // The columns reach 1e3, so rounding and truncation balance at different steps
                // for different arms: the best of three.
                let steps = if k < n || (k >= na && k < na + n) {
                    [1e-2, 3e-3, 1e-3]
                } else {
                    [1e-3, 1e-4, 1e-5]
                };
                let e = steps
                    .iter()
                    .map(|&h| {
                        let col = diff(|y| flow(y, &u), &x, k, h);
                        (col.column(0) - lin.lambda_fxx.column(k)).amax() / col.amax().max(1.0)
                    })
                    .fold(f64::INFINITY, f64::min);
                worst[2] = worst[2].max(e);
                assert!(
                    e < 1e-6,
                    "{name}: d(f_x' lambda)/dx column {k} differs by {e:e}"
                );
            }
            for k in 0..n {
                let col = diff(|v| flow(&x, v), &u, k, 1e-2);
                let e = (col.column(0) - lin.lambda_fxu.column(k)).amax() / col.amax().max(1.0);
                worst[2] = worst[2].max(e);
                assert!(
                    e < 1e-8,
                    "{name}: d(f_x' lambda)/du column {k} differs by {e:e}"
                );
            }
            let sym = (&lin.lambda_fxx - lin.lambda_fxx.transpose()).amax();
            assert!(sym == 0.0, "{name}: the Hessian is not symmetric");
        }
    }
    println!(
        "linearize vs state_jacobians {:.1e}, costate_flow {:.1e}, second derivatives vs finite differences {:.1e}",
        worst[0], worst[1], worst[2]
    );
}

#[test]
fn cantilever_modes() {
    let roots = [
        1.875_104_068_7,
        4.694_091_132_9,
        7.854_757_438_2,
        10.995_540_734_9,
    ];
    for (j, want) in roots.iter().enumerate() {
        assert!((cantilever_root(j + 1) - want).abs() < 1e-9);
    }
    // Orthonormal (int phi_j phi_k = L delta_jk), tip value 2 in magnitude, stiffness EI
    // beta^4 L, for several modes on a uniform link.
    let (l, ei) = (0.8, 5.0);
    let arm = ArmSpec::new(vec![Link::flexible(l, 2.0, ei, 6, ModeFamily::ClampedFree)])
        .with_joint_angles(JointAngles::TipTangent)
        .build()
        .unwrap();
    let mm = arm.modal_masses();
    let k = arm.stiffness();
    for j in 0..6 {
        assert!((mm[j] - 2.0).abs() < 1e-10, "modal mass {j}: {}", mm[j]);
        let b = cantilever_root(j + 1) / l;
        let want = ei * b.powi(4) * l;
        assert!((k[(1 + j, 1 + j)] - want).abs() < 1e-9 * want, "K {j}");
        for i in 0..6 {
            if i != j {
                assert!(k[(1 + i, 1 + j)].abs() < 1e-9 * want, "K {i} {j}");
            }
        }
        let (p, dp, _) = mode_shape(ModeFamily::ClampedFree, j + 1, l, 0.0);
        assert!(p.abs() < 1e-12 && dp.abs() < 1e-9);
        let (p, _, _) = mode_shape(ModeFamily::ClampedFree, j + 1, l, l);
        assert!((p.abs() - 2.0).abs() < 1e-9, "tip {p}");
    }
    let m = arm.mass_matrix(&[0.0; 10]).unwrap();
    for i in 0..6 {
        for j in 0..6 {
            let want = if i == j { 2.0 } else { 0.0 };
            assert!((m[(4 + i, 4 + j)] - want).abs() < 1e-10);
        }
    }
}

fn message(e: ModelError) -> String {
    e.to_string()
}

#[test]
fn bad_input_is_an_error_naming_the_field() {
    let ok = || Link::flexible(0.5, 3.0, 4.0, 1, ModeFamily::SimplySupported);
    let cases: Vec<(Vec<Link>, &str)> = vec![
        (
            vec![
                ok(),
                Link::flexible(0.5, 3.0, 0.0, 1, ModeFamily::SimplySupported),
            ],
            "links[2].flex.ei = 0",
        ),
        (
            vec![
                ok(),
                Link::flexible(0.5, 3.0, -4.0, 1, ModeFamily::SimplySupported),
            ],
            "links[2].flex.ei = -4",
        ),
        (vec![Link::rigid(0.5, -1.0)], "links[1].mass = -1"),
        (vec![Link::rigid(0.0, 1.0)], "links[1].length = 0"),
        (vec![Link::rigid(f64::NAN, 1.0)], "links[1].length = NaN"),
        (
            vec![
                ok(),
                Link::flexible(0.5, f64::NAN, 4.0, 1, ModeFamily::SimplySupported),
            ],
            "links[2].mass = NaN",
        ),
        (
            vec![
                ok(),
                Link::flexible(0.5, 3.0, 4.0, 0, ModeFamily::SimplySupported),
            ],
            "links[2].flex.modes is 0",
        ),
        (
            vec![Link::flexible(0.5, 3.0, 4.0, 1, ModeFamily::ClampedFree)],
            "links[1] has clamped-free modes",
        ),
        (vec![], "no links"),
    ];
    for (links, want) in cases {
        let e = message(ArmSpec::new(links).build().unwrap_err());
        assert!(e.contains(want), "message {e:?} lacks {want:?}");
    }
    let e = message(
        ArmSpec::new(vec![ok()])
            .with_payload(-1.0, 0.0)
            .build()
            .unwrap_err(),
    );
    assert!(e.contains("payload.mass = -1"), "{e}");
    let e = message(
        ArmSpec::new(vec![ok()])
            .with_damping(Damping::ModalRatio(f64::NAN))
            .build()
            .unwrap_err(),
    );
    assert!(e.contains("damping.modal_ratio = NaN"), "{e}");
    let e = message(
        ArmSpec::new(vec![ok()])
            .with_damping(Damping::Matrix(vec![0.0; 3]))
            .build()
            .unwrap_err(),
    );
    assert!(e.contains("2 x 2"), "{e}");
    let arm = ArmSpec::new(vec![ok(), ok()]).build().unwrap();
    let e = message(arm.mass_matrix(&[0.0; 6]).unwrap_err());
    assert!(e.contains("q has 6 values; this arm needs 7"), "{e}");
    let mut q = vec![0.0; 7];
    q[4] = f64::NAN;
    let e = message(arm.mass_matrix(&q).unwrap_err());
    assert!(e.contains("q[4] = NaN"), "{e}");
    let e = message(arm.bias(&[0.0; 7], &q).unwrap_err());
    assert!(e.contains("qd[4] = NaN"), "{e}");
    let base = |l0: f64, tf: f64| {
        BaseMotion::new(BaseSpec::Path {
            path: BasePath::Line {
                from: [0.0, 0.0],
                to: [1.0, 0.0],
            },
            law: TimeLaw::Quintic { t0: 0.0, tf },
            l0,
            heading0: 0.0,
        })
    };
    assert!(message(base(0.0, 1.0).unwrap_err()).contains("base.l0 = 0"));
    assert!(message(base(f64::NAN, 1.0).unwrap_err()).contains("base.l0 = NaN"));
    assert!(message(base(0.4, -1.0).unwrap_err()).contains("base.law.tf = -1"));
    let e = message(
        BaseMotion::new(BaseSpec::Samples {
            t: vec![0.0, 1.0, 1.0],
            x: vec![0.0; 3],
            y: vec![0.0; 3],
            l0: 0.4,
            heading0: 0.0,
        })
        .unwrap_err(),
    );
    assert!(e.contains("base.t[2] = 1"), "{e}");
    let sys = MobileArm::new(arm, base(0.4, 1.0).unwrap());
    let e = message(
        sys.arm_acceleration(0.5, &[0.0; 4], &[0.0; 4], &[f64::NAN, 0.0])
            .unwrap_err(),
    );
    assert!(e.contains("u[0] = NaN"), "{e}");
    let e = message(
        sys.arm_acceleration(f64::NAN, &[0.0; 4], &[0.0; 4], &[0.0; 2])
            .unwrap_err(),
    );
    assert!(e.contains("t = NaN"), "{e}");
}

#[test]
fn base_heading_satisfies_the_rolling_constraint() {
    // Numerical (polyline, samples) and closed-form (line) headings: the constraint holds
    // with the reported rates, and the integrated heading agrees with the closed form on a
    // line given as samples.
    let line = BaseMotion::new(BaseSpec::Path {
        path: BasePath::Line {
            from: [1.0, 1.0],
            to: [2.0, 1.5],
        },
        law: TimeLaw::Quintic { t0: 0.0, tf: 2.0 },
        l0: 0.4,
        heading0: 0.0,
    })
    .unwrap();
    let ts: Vec<f64> = (0..=400).map(|k| k as f64 * 0.005).collect();
    let st: Vec<_> = ts.iter().map(|&t| line.state(t).unwrap()).collect();
    let poly = BaseMotion::new(BaseSpec::Path {
        path: BasePath::Polyline {
            points: vec![[1.0, 1.0], [2.0, 1.5]],
        },
        law: TimeLaw::Quintic { t0: 0.0, tf: 2.0 },
        l0: 0.4,
        heading0: 0.0,
    })
    .unwrap();
    let mut worst = 0.0f64;
    for (t, s) in ts.iter().zip(&st) {
        let p = poly.state(*t).unwrap();
        worst = worst.max((p.position[2] - s.position[2]).abs());
        let [xd, yd, thd] = s.velocity;
        let th = s.position[2];
        assert!((xd * th.sin() - yd * th.cos() + 0.4 * thd).abs() < 1e-14);
        // th0ddot: the derivative of th0dot (central differences).
        if *t > 0.01 && *t < 1.99 {
            let (a, b) = (line.state(t - 1e-5).unwrap(), line.state(t + 1e-5).unwrap());
            let fd = (b.velocity[2] - a.velocity[2]) / 2e-5;
            assert!(
                (fd - s.acceleration[2]).abs() < 1e-6,
                "t {t}: {fd} vs {}",
                s.acceleration[2]
            );
            let fd = (b.position[2] - a.position[2]) / 2e-5;
            assert!((fd - thd).abs() < 1e-8);
        }
    }
    assert!(
        worst < 1e-12,
        "integrated heading differs from the closed form by {worst:e}"
    );
    let sampled = BaseMotion::new(BaseSpec::Samples {
        t: ts.clone(),
        x: st.iter().map(|s| s.position[0]).collect(),
        y: st.iter().map(|s| s.position[1]).collect(),
        l0: 0.4,
        heading0: 0.0,
    })
    .unwrap();
    let e = (sampled.state(2.0).unwrap().position[2] - 0.434_797_532_386_936_1).abs();
    assert!(e < 1e-6, "sampled base heading at 2 s off by {e:e}");
    assert!(sampled.state(2.5).is_err());
}

#[test]
fn mass_function_matches_its_samples() {
    // A linear taper given as samples and as a function: the same integrals.
    let l = 0.5;
    let samples = MassProfile::Samples {
        x: vec![0.0, 0.25, 0.5],
        rho: vec![7.0, 5.0, 3.0],
    };
    let function = MassProfile::Function {
        rho: MassFunction(std::sync::Arc::new(|x: f64| 7.0 - 8.0 * x)),
        segments: 1,
    };
    let build = |mass: MassProfile| {
        ArmSpec::new(vec![
            Link::flexible(l, 1.0, 4.0, 2, ModeFamily::SimplySupported).with_mass_profile(mass),
            Link::rigid(0.4, 2.0),
        ])
        .with_payload(0.5, 0.0)
        .build()
        .unwrap()
    };
    let (a, b) = (build(samples), build(function.clone()));
    let q = [0.1, 0.2, 0.3, 0.7, -1.1, 0.01, -0.02];
    let e = (a.mass_matrix(&q).unwrap() - b.mass_matrix(&q).unwrap()).amax();
    assert!(e < 1e-13, "M differs by {e:e}");
    let link = Link::rigid(l, 1.0).with_mass_profile(function);
    assert!((link.total_mass() - 2.5).abs() < 1e-14);
    // A function that goes negative or NaN is refused, naming where.
    for f in [
        MassFunction(std::sync::Arc::new(|x: f64| 1.0 - 4.0 * x)),
        MassFunction(std::sync::Arc::new(
            |x: f64| if x > 0.3 { f64::NAN } else { 1.0 },
        )),
    ] {
        let e = ArmSpec::new(vec![Link::rigid(l, 1.0).with_mass_profile(
            MassProfile::Function {
                rho: f,
                segments: 2,
            },
        )])
        .build()
        .unwrap_err()
        .to_string();
        assert!(e.contains("links[1].mass.rho("), "{e}");
    }
}
