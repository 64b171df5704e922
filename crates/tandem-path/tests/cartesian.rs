//! Cartesian primitives, blends, Fresnel integrals, orientation and pose paths: derivatives
//! against central finite differences on seeded random geometry, geometric identities, errors.

#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use common::*;
use nalgebra::{Rotation3, Vector3};
use std::f64::consts::PI;
use std::sync::Arc;
use tandem_path::*;

fn random_point(r: &mut rand_chacha::ChaCha8Rng, scale: f64) -> Vector3<f64> {
    Vector3::new(
        uniform(r, -scale, scale),
        uniform(r, -scale, scale),
        uniform(r, -scale, scale),
    )
}

#[allow(clippy::excessive_precision)]
/// 20-digit values from mpmath 1.3.0 (`fresnels`, `fresnelc`, same normalization).
const FRESNEL_REFERENCE: [(f64, f64, f64); 14] = [
    (0.001, 5.2359877559820659249e-10, 0.00099999999999975325989),
    (0.1, 0.00052358954761221059949, 0.09999753262708506805),
    (0.5, 0.064732432859999277611, 0.49234422587144639288),
    (1.0, 0.43825914739035476608, 0.77989340037682282947),
    (1.5, 0.69750496008209301308, 0.44526117603982153506),
    (1.59, 0.64642975198598675022, 0.3720264592222394952),
    (1.61, 0.63102530865638247973, 0.35928415347323516889),
    (2.0, 0.3434156783636982422, 0.4882534060753407545),
    (2.5, 0.61918175581959293611, 0.45741300964177704525),
    (3.0, 0.4963129989673750361, 0.60572078929768562956),
    (5.0, 0.49919138191711688675, 0.5636311887040122311),
    (10.0, 0.4681699785848822404, 0.49989869420551572361),
    (37.5, 0.50784286709856039234, 0.49675345773238294253),
    (100.0, 0.49681690114783755327, 0.49999989867881789756),
];

#[test]
fn fresnel_matches_reference_values() {
    let mut worst: f64 = 0.0;
    for (x, s_ref, c_ref) in FRESNEL_REFERENCE {
        let (s, c) = fresnel(x);
        worst = worst.max((s - s_ref).abs()).max((c - c_ref).abs());
        assert!((s - s_ref).abs() < 5e-15, "S({x}) = {s:e}, want {s_ref:e}");
        assert!((c - c_ref).abs() < 5e-15, "C({x}) = {c:e}, want {c_ref:e}");
        let (sm, cm) = fresnel(-x);
        assert_eq!((sm, cm), (-s, -c), "odd symmetry at {x}");
    }
    eprintln!("max |Fresnel - mpmath| = {worst:.2e}");
    assert_eq!(fresnel(0.0), (0.0, 0.0));
    assert_eq!(fresnel(f64::INFINITY), (0.5, 0.5));
    assert!(fresnel(f64::NAN).0.is_nan());
}

/// Composite 20-point Gauss-Legendre quadrature of cos/sin(pi t^2 / 2) on [0, x].
fn quadrature(x: f64) -> (f64, f64) {
    // Nodes and weights of 10-point Gauss-Legendre on [-1, 1] (positive half).
    let nodes = [
        0.1488743389816312,
        0.4333953941292472,
        0.6794095682990244,
        0.8650633666889845,
        0.9739065285171717,
    ];
    let weights = [
        0.2955242247147529,
        0.2692667193099963,
        0.219086362515982,
        0.1494513491505806,
        0.0666713443086881,
    ];
    let panels = 2000;
    let h = x / panels as f64;
    let (mut s, mut c) = (0.0, 0.0);
    for k in 0..panels {
        let mid = (k as f64 + 0.5) * h;
        for (t, w) in nodes.iter().zip(weights) {
            for sign in [-1.0, 1.0] {
                let u = mid + sign * t * 0.5 * h;
                let a = 0.5 * PI * u * u;
                s += w * 0.5 * h * a.sin();
                c += w * 0.5 * h * a.cos();
            }
        }
    }
    (s, c)
}

#[test]
fn fresnel_matches_quadrature_on_random_arguments() {
    let mut r = rng(11);
    for _ in 0..cases(20) {
        let x = uniform(&mut r, 0.0, 6.0);
        let (s, c) = fresnel(x);
        let (sq, cq) = quadrature(x);
        assert!(
            (s - sq).abs() < 1e-13 && (c - cq).abs() < 1e-13,
            "x = {x}: ({s}, {c}) vs quadrature ({sq}, {cq})"
        );
    }
}

#[test]
fn lines_and_arcs_match_finite_differences() {
    let mut r = rng(1);
    let h = 1e-5;
    for case in 0..cases(20) {
        let a = random_point(&mut r, 2.0);
        let b = random_point(&mut r, 2.0);
        let line = Line::new(a, b).unwrap();
        assert!((line.eval(0.0).p - a).norm() < 1e-15 && (line.eval(1.0).p - b).norm() < 1e-15);
        for s in smooth_parameters(&[], 5, h, case as u64) {
            assert!(cartesian_fd_error(&line, s, h) < 1e-8);
        }
        let c = random_point(&mut r, 1.0);
        let start = c + random_point(&mut r, 1.0);
        let normal = random_point(&mut r, 1.0);
        let angle = uniform(&mut r, -5.0, 5.0);
        let arc = CircularArc::new(c, start, normal, angle).unwrap();
        assert!((arc.eval(0.0).p - start).norm() < 1e-14);
        for s in smooth_parameters(&[], 5, h, 100 + case as u64) {
            let x = arc.eval(s);
            assert!(
                ((x.p - arc.center()).norm() - arc.radius()).abs() < 1e-12,
                "on the circle"
            );
            assert!(
                (x.dp.norm() - arc.length()).abs() < 1e-12,
                "arc-length parameterization"
            );
            assert!(
                cartesian_fd_error(&arc, s, h) < 1e-7,
                "arc case {case} s {s}"
            );
        }
        let p0 = random_point(&mut r, 1.0);
        let p1 = random_point(&mut r, 1.0);
        let p2 = random_point(&mut r, 1.0);
        let through = CircularArc::through(p0, p1, p2).unwrap();
        assert!((through.eval(0.0).p - p0).norm() < 1e-10);
        assert!((through.eval(1.0).p - p2).norm() < 1e-10);
        // p1 lies on the arc between the ends.
        let d1 = p1 - through.center();
        assert!((d1.norm() - through.radius()).abs() < 1e-10);
        let best = (0..=20000)
            .map(|i| (through.eval(i as f64 / 20000.0).p - p1).norm())
            .fold(f64::INFINITY, f64::min);
        assert!(
            best < 2e-3 * through.length(),
            "p1 on the swept part ({best})"
        );
    }
}

fn random_polyline(r: &mut rand_chacha::ChaCha8Rng) -> Vec<Vector3<f64>> {
    let n = 3 + (uniform(r, 0.0, 4.0) as usize);
    let mut v = vec![random_point(r, 1.0)];
    for _ in 1..n {
        let last = v[v.len() - 1];
        v.push(last + random_point(r, 1.0));
    }
    v
}

#[test]
fn polylines_match_finite_differences_and_report_breakpoints() {
    let mut r = rng(2);
    let h = 1e-6;
    for case in 0..cases(20) {
        let v = random_polyline(&mut r);
        let sharp = Polyline::sharp(&v).unwrap();
        let bp = sharp.breakpoints();
        assert_eq!(bp.len(), v.len() - 2, "one breakpoint per corner");
        for (k, &b) in bp.iter().enumerate() {
            assert!(
                (sharp.eval(b).p - v[k + 1]).norm() < 1e-12,
                "the corner is at the vertex"
            );
            let (l, rt) = (sharp.eval_left(b), sharp.eval(b));
            let ul = (v[k + 1] - v[k]).normalize() * sharp.length();
            let ur = (v[k + 2] - v[k + 1]).normalize() * sharp.length();
            assert!(
                (l.dp - ul).norm() < 1e-9 && (rt.dp - ur).norm() < 1e-9,
                "one-sided tangents"
            );
        }
        for s in smooth_parameters(&bp, 10, h, case as u64) {
            assert!(cartesian_fd_error(&sharp, s, h) < 1e-6);
        }
        // Blends small enough to fit: tangent distances at most 0.2 x the shortest segment.
        let shortest = v
            .windows(2)
            .map(|w| (w[1] - w[0]).norm())
            .fold(f64::INFINITY, f64::min);
        let max_delta = v
            .windows(3)
            .map(|w| (w[1] - w[0]).angle(&(w[2] - w[1])))
            .fold(0.0, f64::max);
        if max_delta > 2.8 {
            continue; // a near-reversal: no small blend fits (see bad_cartesian_input_is_an_error)
        }
        let max_tan = (0.5 * max_delta).tan();
        let radius = 0.2 * shortest / max_tan;
        let circular = Polyline::new(&v, CornerBlend::Circular { radius }).unwrap();
        let cb = circular.breakpoints();
        assert_eq!(
            cb.len(),
            2 * (v.len() - 2),
            "curvature jumps at both tangent points"
        );
        for s in smooth_parameters(&cb, 10, h, 50 + case as u64) {
            let x = circular.eval(s);
            assert!((x.dp.norm() - circular.length()).abs() < 1e-9);
            assert!(
                cartesian_fd_error(&circular, s, h) < 1e-5,
                "circular case {case} s {s}"
            );
        }
        // p' is continuous at circular-blend breakpoints; p'' jumps.
        for &b in &cb {
            assert!((circular.eval_left(b).dp - circular.eval(b).dp).norm() < 1e-9);
        }
        let l_max = 0.2 * shortest / (1.0 + max_tan);
        let sharpness = max_delta / (l_max * l_max);
        let clothoid = Polyline::new(&v, CornerBlend::Clothoid { sharpness }).unwrap();
        assert!(clothoid.breakpoints().is_empty(), "clothoid blends are C2");
        for s in smooth_parameters(&[], 20, h, 80 + case as u64) {
            let x = clothoid.eval(s);
            assert!((x.dp.norm() - clothoid.length()).abs() < 1e-9);
            assert!(
                cartesian_fd_error(&clothoid, s, h) < 1e-5,
                "clothoid case {case} s {s}"
            );
        }
        assert!((clothoid.eval(0.0).p - v[0]).norm() < 1e-12);
        assert!((clothoid.eval(1.0).p - v[v.len() - 1]).norm() < 1e-12);
    }
}

#[test]
fn clothoid_corner_has_seed_002_geometry() {
    // 90 degree corner of Jouaneh, Dornfeld & Tomizuka with a clothoid pair of 0.08 m: sharpness 981.7 1/m^2 (the
    // paper quotes 981 for the 90 degree corner).
    let [a, c, b] = symmetric_corner(
        Vector3::new(0.75, 0.0, 0.8),
        PI / 2.0,
        0.3 * 2f64.sqrt(),
        Vector3::new(-1.0, 0.0, 0.0),
        Vector3::z(),
    )
    .unwrap();
    assert!(((a - c).norm() - 0.15 * 2f64.sqrt()).abs() < 1e-15);
    assert!(((a - c).angle(&(b - c))) - PI / 2.0 < 1e-14);
    let k = clothoid_sharpness(PI / 2.0, 0.08);
    assert!((k - 981.7477042468103).abs() < 1e-9, "k = {k}");
    let path = Polyline::new(&[a, c, b], CornerBlend::Clothoid { sharpness: k }).unwrap();
    assert_eq!(path.pieces(), 4, "line, two clothoids, line");
    let total = path.length();
    // Curvature: |p''| / |p'|^2 grows linearly to k L at the middle, where L = 0.04 m.
    let mid = path.eval(0.5);
    let kappa_mid = mid.ddp.norm() / (total * total);
    assert!(
        (kappa_mid - k * 0.04).abs() < 1e-9,
        "peak curvature {kappa_mid}"
    );
    // The middle of the blend lies on the bisector (y = 0 here, by symmetry) and the tangent is
    // perpendicular to it.
    assert!(mid.p.y.abs() < 1e-12 && mid.dp.x.abs() < 1e-9);
    // Curvature a quarter of the way into the first clothoid: k sigma.
    let straight = (total - 0.08) / 2.0;
    let sigma = 0.01;
    let x = path.eval((straight + sigma) / total);
    assert!((x.ddp.norm() / (total * total) - k * sigma).abs() < 1e-9);
    // The heading turns by delta = pi/2 in total.
    assert!((path.eval(0.0).dp.angle(&path.eval(1.0).dp) - PI / 2.0).abs() < 1e-12);
    // Length: two straight pieces plus 2 L.
    let d = (c - path.eval(straight / total).p).norm();
    assert!((2.0 * (0.15 * 2f64.sqrt() - d) + 0.08 - total).abs() < 1e-12);
}

#[test]
fn circular_blend_matches_its_radius() {
    let v = [
        Vector3::zeros(),
        Vector3::new(1.0, 0.0, 0.0),
        Vector3::new(1.0, 1.0, 0.0),
    ];
    let path = Polyline::new(&v, CornerBlend::Circular { radius: 0.2 }).unwrap();
    // The arc has length 0.2 pi/2; the tangent distance is 0.2; total 2 (1 - 0.2) + 0.1 pi.
    assert!((path.length() - (1.6 + 0.1 * PI)).abs() < 1e-14);
    let mid = path.eval(0.5);
    let l = path.length();
    assert!(
        (mid.ddp.norm() / (l * l) - 5.0).abs() < 1e-12,
        "curvature 1/r"
    );
    assert!(
        (mid.p - (Vector3::new(0.8, 0.2, 0.0) + Vector3::new(1.0, -1.0, 0.0).normalize() * 0.2))
            .norm()
            < 1e-12
    );
}

#[test]
fn orientations_and_pose_paths_match_finite_differences() {
    let mut r = rng(3);
    let h = 1e-5;
    for case in 0..cases(20) {
        let r0 = Rotation3::new(random_point(&mut r, 2.0));
        let r1 = Rotation3::new(random_point(&mut r, 2.0));
        let th = (uniform(&mut r, -2.0, 2.0), uniform(&mut r, -2.0, 2.0));
        let spline =
            CubicSpline::not_a_knot(&uniform_knots(4), &[[0.0], [0.4], [-0.3], [1.0]]).unwrap();
        for o in [
            Orientation::Constant(r0),
            Orientation::Slerp { from: r0, to: r1 },
            Orientation::Planar(AnglePath::Linear {
                from: th.0,
                to: th.1,
            }),
            Orientation::Planar(AnglePath::Path(Arc::new(spline))),
        ] {
            o.validate().unwrap();
            for s in smooth_parameters(&[], 5, h, case as u64) {
                let x = o.eval(s);
                let xp = o.eval(s + h);
                let xm = o.eval(s - h);
                // R' R^T = [omega]x
                let rd = (xp.rot - xm.rot) / (2.0 * h) * x.rot.transpose();
                let w = Vector3::new(rd[(2, 1)], rd[(0, 2)], rd[(1, 0)]);
                let scale = x.omega.norm().max(1.0).powi(3);
                assert!(
                    (w - x.omega).norm() < 1e-8 * scale,
                    "omega, {o:?}: {w} vs {}",
                    x.omega
                );
                assert!(((xp.omega - xm.omega) / (2.0 * h) - x.domega).norm() < 1e-7 * scale);
            }
            if let Orientation::Slerp { from, to } = &o {
                assert!((o.eval(0.0).rot - from.matrix()).norm() < 1e-14);
                assert!((o.eval(1.0).rot - to.matrix()).norm() < 1e-12);
            }
            // A point rigidly attached to the moving pose.
            let v = random_polyline(&mut r);
            let position: Arc<dyn CartesianPath> = Arc::new(Polyline::sharp(&v).unwrap());
            let pose = PosePath::new(position, o.clone()).unwrap();
            let off = OffsetPointPath::new(pose.clone(), random_point(&mut r, 0.5)).unwrap();
            let bp = off.breakpoints();
            assert_eq!(bp, pose.breakpoints());
            for s in smooth_parameters(&bp, 5, 1e-6, 7 + case as u64) {
                assert!(
                    cartesian_fd_error(&off, s, 1e-6) < 1e-6,
                    "offset point, {o:?}"
                );
            }
        }
    }
}

#[test]
fn bad_cartesian_input_is_an_error() {
    let z = Vector3::zeros();
    let x = Vector3::x();
    assert!(matches!(Line::new(z, z), Err(PathError::Degenerate { .. })));
    assert!(matches!(
        Line::new(Vector3::new(f64::NAN, 0.0, 0.0), x),
        Err(PathError::NonFinite {
            index: 0,
            component: 0,
            ..
        })
    ));
    assert!(matches!(
        CircularArc::new(z, z, Vector3::z(), 1.0),
        Err(PathError::Degenerate { .. })
    ));
    assert!(matches!(
        CircularArc::new(z, x, x, 1.0),
        Err(PathError::Degenerate { .. })
    ));
    assert!(matches!(
        CircularArc::new(z, x, Vector3::z(), 0.0),
        Err(PathError::BadParameter { .. })
    ));
    assert!(matches!(
        CircularArc::through(z, x, x * 2.0),
        Err(PathError::Degenerate { .. })
    ));
    assert!(matches!(
        Polyline::sharp(&[z]),
        Err(PathError::TooFewPoints { got: 1, min: 2, .. })
    ));
    assert!(matches!(
        Polyline::sharp(&[z, x, x]),
        Err(PathError::Degenerate { index: 2, .. })
    ));
    let v = [z, x, Vector3::new(1.0, 1.0, 0.0)];
    assert!(matches!(
        Polyline::new(&v, CornerBlend::Circular { radius: 2.0 }),
        Err(PathError::BlendTooLarge { corner: 1, .. })
    ));
    assert!(matches!(
        Polyline::new(&v, CornerBlend::Clothoid { sharpness: 0.1 }),
        Err(PathError::BlendTooLarge { corner: 1, .. })
    ));
    assert!(matches!(
        Polyline::new(&v, CornerBlend::Clothoid { sharpness: -1.0 }),
        Err(PathError::BadParameter {
            what: "sharpness",
            ..
        })
    ));
    assert!(matches!(
        Polyline::new(&[z, x, z], CornerBlend::Circular { radius: 0.1 }),
        Err(PathError::Degenerate { index: 1, .. })
    ));
    let bad = Orientation::Constant(Rotation3::from_matrix_unchecked(
        nalgebra::Matrix3::identity() * 2.0,
    ));
    assert!(bad.validate().is_err());
    assert!(symmetric_corner(z, 0.0, 1.0, x, Vector3::z()).is_err());
    assert!(symmetric_corner(z, 1.0, 1.0, x, x).is_err());
    // A straight "corner" needs no blend; a sharp reversal is allowed without blend.
    let straight = Polyline::new(&[z, x, x * 2.0], CornerBlend::Circular { radius: 0.5 }).unwrap();
    assert!((straight.length() - 2.0).abs() < 1e-15);
    assert!(Polyline::sharp(&[z, x, z]).is_ok());
    // Evaluation outside [0, 1] clamps, NaN propagates without panic.
    let line = Line::new(z, x).unwrap();
    assert_eq!(line.eval(-1.0).p, z);
    assert_eq!(line.eval(2.0).p, x);
    assert!(line.eval(f64::NAN).p.x.is_nan());
    let poly = Polyline::new(&v, CornerBlend::Clothoid { sharpness: 100.0 }).unwrap();
    assert!(poly.eval(f64::NAN).p.x.is_nan() || poly.eval(f64::NAN).p.x.is_finite());
}
