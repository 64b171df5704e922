#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]
//! NI over the cooperative model leaves the top of the admissible set unsearched where the
//! controllable set stays below it: the plans are those of a model that searches every top.

mod common;
use common::*;
use tandem_coop::*;
use tandem_topp::RowId;
use tandem_topp::phase::{BoundSide, Interval, PhaseModel, PhasePoint, SetWork, TopSig};
use tandem_topp::planners::ni::{NiResult, solve_ni_model};

/// A cooperative point that always searches the top of its admissible set.
#[derive(Clone)]
struct Full(CoopPoint);

impl PhasePoint for Full {
    fn s(&self) -> f64 {
        self.0.s()
    }
    fn bound(&self, x: f64, side: BoundSide) -> (f64, Option<usize>) {
        self.0.bound(x, side)
    }
    fn slope(&self, x: f64, side: BoundSide) -> Option<f64> {
        self.0.slope(x, side)
    }
    fn admissible(&self, w: &mut SetWork, out: &mut Vec<Interval>) -> tandem_topp::Result<TopSig> {
        self.0.admissible(w, out)
    }
    fn implicit_step(
        &self,
        h: f64,
        target: &Interval,
        w: &mut SetWork,
        out: &mut Vec<Interval>,
    ) -> tandem_topp::Result<()> {
        self.0.implicit_step(h, target, w, out)
    }
    fn is_speed_dependent(&self) -> bool {
        self.0.is_speed_dependent()
    }
    fn limit_count(&self) -> usize {
        self.0.limit_count()
    }
    fn limit_id(&self, index: usize) -> RowId {
        self.0.limit_id(index)
    }
    fn u_sign(&self, index: usize) -> i8 {
        self.0.u_sign(index)
    }
    fn inadmissible_culprit(&self) -> Option<RowId> {
        self.0.inadmissible_culprit()
    }
    fn x_hi_row(&self) -> Option<RowId> {
        self.0.x_hi_row()
    }
}

/// [`CoopModel`] with [`Full`] points.
struct FullModel<'s>(CoopModel<'s>);

impl PhaseModel for FullModel<'_> {
    type Point = Full;
    fn new_point(&self) -> Full {
        Full(self.0.new_point())
    }
    fn domain(&self) -> (f64, f64) {
        self.0.domain()
    }
    fn breakpoints(&self) -> Vec<f64> {
        self.0.breakpoints()
    }
    fn is_corner(&self, s: f64) -> bool {
        self.0.is_corner(s)
    }
    fn stop_speed(&mut self, s: f64) -> Option<f64> {
        self.0.stop_speed(s)
    }
    fn eval_point(&mut self, s: f64, out: &mut Full) -> tandem_topp::Result<()> {
        self.0.eval_point(s, &mut out.0)
    }
    fn eval_point_left(&mut self, s: f64, out: &mut Full) -> tandem_topp::Result<()> {
        self.0.eval_point_left(s, &mut out.0)
    }
    fn boundary_speeds(&self) -> (f64, f64) {
        self.0.boundary_speeds()
    }
    fn limit_name(&self, id: RowId) -> String {
        self.0.limit_name(id)
    }
}

/// NI as `plan` runs it, over the model (left unsearched where it can) and over the model that
/// searches every top: the two results and their engine evaluations.
fn both(sys: &CoopSystem, method: CoopMethod) -> [(NiResult, usize); 2] {
    let settings = PlanSettings::default();
    let engine = engine_for(sys, method, &settings);
    let mut ni = settings.ni;
    ni.min_substeps = settings.ni_refinement;
    ni.max_step = 1.0;
    let grid = tandem_topp::Grid::uniform((0.0, 1.0), settings.stages).unwrap();
    let mut lazy = CoopModel::new(sys, engine, settings.ra.lp).unwrap();
    let a = solve_ni_model(&mut lazy, &grid, &ni).unwrap();
    let mut full = FullModel(CoopModel::new(sys, engine, settings.ra.lp).unwrap());
    let b = solve_ni_model(&mut full, &grid, &ni).unwrap();
    [(a, lazy.evaluations()), (b, full.0.evaluations())]
}

/// The same plan; where the top was left unsearched, the curve holds a lower bound of it,
/// above the profile. Returns the engine evaluations of both.
fn assert_same_plan(name: &str, sys: &CoopSystem, method: CoopMethod) -> [usize; 2] {
    let [(lazy, n_lazy), (full, n_full)] = both(sys, method);
    let (a, b) = (lazy.curve.unwrap(), full.curve.unwrap());
    assert_eq!(a.s, b.s, "{name}");
    assert_eq!(a.x, b.x, "{name}");
    assert_eq!(a.arcs, b.arcs, "{name}");
    assert_eq!(
        lazy.outcome.profile().unwrap().switch_points,
        full.outcome.profile().unwrap().switch_points,
        "{name}"
    );
    // (Tops searched by both agree to the search's precision, 1e-10.)
    for k in 0..a.s.len() {
        assert!(
            a.mvc[k] <= b.mvc[k] * (1.0 + 1e-9),
            "{name}: top at s = {}",
            a.s[k]
        );
        assert!(
            a.mvc[k] >= a.x[k] * (1.0 - 1e-12),
            "{name}: top at s = {}",
            a.s[k]
        );
    }
    println!("{name}: {n_lazy} engine evaluations, {n_full} with every top searched");
    [n_lazy, n_full]
}

#[test]
fn leaving_tops_unsearched_keeps_the_plans() {
    // Two arms with the paper's line search (an engine without warm starts, so that the two
    // models ask it the same questions and get the same answers), and two Panda arms whose
    // joint speed limits bound the path speed.
    let (_, s51) = load("moon_ahmad_5_1.toml");
    let [lazy, full] = assert_same_plan("5.1 old-ni", &s51, CoopMethod::OldNi);
    assert!(lazy < full, "{lazy} engine evaluations against {full}");
    // (Where the speed limit gives the top, the search is short: the two ask alike.)
    let pair = panda_pair([Contact::Rigid; 2], ForceModel::zero_internal(), 0.25);
    assert_same_plan("panda pair old-ni", &pair, CoopMethod::OldNi);
}
