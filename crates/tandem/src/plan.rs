//! Planning in one call: [`plan`], the [`Planner`] with every knob, and its result [`Plan`].

use crate::error::{Error, Result};
use crate::limits::Limits;
use crate::{
    AutoGridSettings, Certification, CertifySettings, CheckReport, CheckSettings, DpFigures, Grid,
    Infeasibility, Method, Model, Outcome, Parameterization, Path, PlannerSettings, Problem,
    Profile, Real, Trajectory, TrajectoryOptions, TrajectorySamples, check_trajectory, checker,
    solve,
};
use std::sync::Arc;

/// The default number of uniform stages of a [`Planner`] (as the command line's default).
pub const DEFAULT_STAGES: usize = 1000;

/// How the grid is made.
#[derive(Clone, Debug, PartialEq)]
enum GridChoice {
    /// N uniform stages plus the path's breakpoints.
    Uniform(usize),
    /// [`Grid::auto`].
    Auto(AutoGridSettings),
    /// Exactly this grid.
    Given(Grid),
}

/// Plans `model` along `path` under `limits` with `method` on `stages` uniform stages of the
/// path's domain, plus its breakpoints as gridpoints (where `q'` or `q''` jumps), certifies
/// the plan (replanned until every limit holds between the gridpoints too, see
/// [`Planner::certify`]) and times the profile into a trajectory. The path is cloned into the plan (use [`Planner::new`] to
/// share one through an `Arc`); any [`Path`] will do, including a [`Trajectory`] (plans
/// compose).
///
/// `stages` is what the command line calls `--gridpoints`: N stages, N + 1 gridpoints (1000
/// is the command line's default). The path's joints must be the model's (length dof, in
/// [`Model::joint_names`] order).
///
/// Errors: bad input ([`Limits::constraints`], a path whose dof is not the model's, zero
/// stages or more than 10 000 000, RA on speed-dependent limits). No plan existing is not an
/// error: see [`Plan::outcome`].
pub fn plan<P: Path + Clone + 'static>(
    model: &Arc<Model>,
    path: &P,
    limits: &Limits,
    method: Method,
    stages: usize,
) -> Result<Plan> {
    Planner::new(model, Arc::new(path.clone()), limits)
        .method(method)
        .stages(stages)
        .plan()
}

/// A planning job with every choice [`plan`] makes for you: the method (default
/// [`Method::Ra`]), the grid (default [`DEFAULT_STAGES`] uniform stages plus the path's
/// breakpoints), the path speeds at the ends (default 0: rest to rest), the planners' settings
/// the trajectory's parameterization (default constant acceleration per stage, exactly the
/// planner's discretized problem) and certification (default on).
///
/// RA needs limits linear in the path acceleration and the squared path speed: torque-speed
/// laws and viscous friction ([`crate::TorqueOptions`]) need [`Method::Dp`] or [`Method::Ni`].
#[derive(Clone)]
pub struct Planner {
    /// None: a kinematic problem (velocity and acceleration limits per joint).
    model: Option<Arc<Model>>,
    path: Arc<dyn Path>,
    limits: Limits,
    method: Method,
    grid: GridChoice,
    sd_start: Real,
    sd_end: Real,
    settings: PlannerSettings,
    parameterization: Parameterization,
    certify: CertifySettings,
}

impl Planner {
    /// Plans `model` along `path` (joint space, length dof) under `limits`.
    pub fn new(model: &Arc<Model>, path: Arc<dyn Path>, limits: &Limits) -> Self {
        Self::with_model(Some(model.clone()), path, limits)
    }

    /// Plans along `path` without a robot model: a kinematic problem, as toppra plans one
    /// with joint velocity and acceleration constraints only. `limits` must be per-joint
    /// velocity and acceleration limits (and extra constraints): a limit that needs a model
    /// is an error naming it ([`Limits::kinematic_constraints`]). The trajectory has no
    /// torques.
    pub fn kinematic(path: Arc<dyn Path>, limits: &Limits) -> Self {
        Self::with_model(None, path, limits)
    }

    fn with_model(model: Option<Arc<Model>>, path: Arc<dyn Path>, limits: &Limits) -> Self {
        Self {
            model,
            path,
            limits: limits.clone(),
            method: Method::Ra,
            grid: GridChoice::Uniform(DEFAULT_STAGES),
            sd_start: 0.0,
            sd_end: 0.0,
            settings: PlannerSettings::default(),
            parameterization: Parameterization::ConstantAcceleration,
            certify: CertifySettings::default(),
        }
    }

    /// The planner: reachability analysis, phase-plane integration or dynamic programming.
    pub fn method(mut self, method: Method) -> Self {
        self.method = method;
        self
    }

    /// `stages` uniform stages of the path's domain plus the path's breakpoints
    /// ([`Grid::uniform_with_breakpoints`]).
    pub fn stages(mut self, stages: usize) -> Self {
        self.grid = GridChoice::Uniform(stages);
        self
    }

    /// A grid refined where the path curves ([`Grid::auto`], toppra's automatic grid).
    pub fn auto_grid(mut self, settings: AutoGridSettings) -> Self {
        self.grid = GridChoice::Auto(settings);
        self
    }

    /// Exactly this grid (it must span the path's domain).
    pub fn grid(mut self, grid: Grid) -> Self {
        self.grid = GridChoice::Given(grid);
        self
    }

    /// The path speeds `sdot` at the start and the end (1/s, >= 0; default 0 and 0).
    pub fn boundary(mut self, sd_start: Real, sd_end: Real) -> Self {
        self.sd_start = sd_start;
        self.sd_end = sd_end;
        self
    }

    /// The planners' settings (each method reads its own).
    pub fn settings(mut self, settings: PlannerSettings) -> Self {
        self.settings = settings;
        self
    }

    /// How the trajectory interpolates `s(t)` between gridpoints.
    pub fn parameterization(mut self, parameterization: Parameterization) -> Self {
        self.parameterization = parameterization;
        self
    }

    /// Certified planning ([`crate::certify`]; default [`CertifySettings::default`], on): the
    /// trajectory is checked densely ([`CheckSettings::dense`], as `tandem solve` checks) and, where a limit is
    /// exceeded between the gridpoints by more than the tolerance, replanned with that limit
    /// tightened there until every limit holds. [`CertifySettings::off`] gives the planner's
    /// own plan, feasible at the gridpoints (as other tools' plans are). [`Plan::certification`]
    /// says what it did.
    pub fn certify(mut self, settings: CertifySettings) -> Self {
        self.certify = settings;
        self
    }

    /// The problem this planner solves: the path, the model, the constraints of the limits
    /// and the boundary speeds, validated.
    pub fn problem(&self) -> Result<Problem> {
        let mut problem = Problem::new(self.path.clone()).with_boundary(self.sd_start, self.sd_end);
        let constraints = match &self.model {
            Some(model) => {
                problem = problem.with_model(model.clone());
                self.limits.constraints(model)?
            }
            None => self.limits.kinematic_constraints(self.path.dof())?,
        };
        for c in constraints {
            problem = problem.with_constraint(c);
        }
        problem.validate()?;
        Ok(problem)
    }

    /// The grid this planner plans on.
    pub fn make_grid(&self) -> Result<Grid> {
        let path = self.path.as_ref();
        Ok(match &self.grid {
            GridChoice::Uniform(n) => Grid::uniform_with_breakpoints(path, *n)?,
            GridChoice::Auto(settings) => Grid::auto(path, settings)?,
            GridChoice::Given(grid) => grid.clone(),
        })
    }

    /// Builds the problem and the grid, runs the planner and, when it finds a profile,
    /// certifies it ([`Planner::certify`]) and times it into a [`Trajectory`]. Errors: bad
    /// input (see [`plan`]); an infeasible problem is an `Ok` plan without trajectory.
    pub fn plan(&self) -> Result<Plan> {
        let problem = self.problem()?;
        let grid = self.make_grid()?;
        let solution = solve(&problem, &grid, self.method, &self.settings)?;
        let options = TrajectoryOptions {
            parameterization: self.parameterization,
            friction: self.limits.torque_options.friction,
        };
        let (outcome, trajectory, certification) = if self.certify.enabled {
            let certified = crate::certify::certify(
                &problem,
                &grid,
                self.method,
                &checker::Limits::from_problem(&problem)?,
                &CheckSettings::dense(grid.stages()),
                &options,
                &self.certify,
                solution.outcome,
                |p, g| Ok(solve(p, g, self.method, &self.settings)?.outcome),
            )?;
            (
                certified.outcome,
                certified.trajectory,
                certified.certification,
            )
        } else {
            // The planner's own plan, unchecked: `Plan::check` measures it when asked.
            let trajectory = match &solution.outcome {
                Outcome::Solved(profile) => Some(Trajectory::new(&problem, profile, &options)?),
                Outcome::Infeasible(_) => None,
            };
            (solution.outcome, trajectory, None)
        };
        // Repair may split stages: the plan's grid is its profile's.
        let grid = match outcome.profile() {
            Some(p) if p.grid.len() != grid.points().len() => Grid::from_points(p.grid.clone())?,
            _ => grid,
        };
        // DP's figures are the first plan's: gone when certification replanned.
        let replanned = certification.as_ref().is_some_and(|c| c.rounds > 0);
        Ok(Plan {
            problem,
            grid,
            method: self.method,
            outcome,
            dp: if replanned { None } else { solution.dp },
            trajectory,
            certification,
        })
    }
}

/// The result of planning: the planner's outcome (a profile, or where and why there is none)
/// and, with a profile, the trajectory in time, to evaluate, sample and check.
#[derive(Clone)]
pub struct Plan {
    problem: Problem,
    grid: Grid,
    method: Method,
    outcome: Outcome,
    dp: Option<DpFigures>,
    trajectory: Option<Trajectory>,
    certification: Option<Certification>,
}

impl std::fmt::Debug for Plan {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Plan")
            .field("method", &self.method)
            .field("stages", &self.grid.stages())
            .field("solved", &self.is_solved())
            .field("duration", &self.duration())
            .field("infeasibility", &self.infeasibility().map(|i| &i.message))
            .finish_non_exhaustive()
    }
}

impl Plan {
    /// The planner that made it.
    pub fn method(&self) -> Method {
        self.method
    }

    /// The planner's answer: [`Outcome::Solved`] with the path-speed profile on the grid, or
    /// [`Outcome::Infeasible`] with where (`s`, gridpoint), which limit and why.
    pub fn outcome(&self) -> &Outcome {
        &self.outcome
    }

    /// Whether a motion was found (then there is a trajectory).
    pub fn is_solved(&self) -> bool {
        self.trajectory.is_some()
    }

    /// The profile: `x_i = sdot_i^2` at the gridpoints (length N + 1, 1/s^2) and the path
    /// acceleration `u_i` per stage (length N, 1/s^2), when solved.
    pub fn profile(&self) -> Option<&Profile> {
        self.outcome.profile()
    }

    /// Where and why there is no motion, when infeasible.
    pub fn infeasibility(&self) -> Option<&Infeasibility> {
        match &self.outcome {
            Outcome::Infeasible(inf) => Some(inf),
            Outcome::Solved(_) => None,
        }
    }

    /// DP's cost figures (cost, energy in J, passes), for [`Method::Dp`] (None when
    /// certification replanned: the figures were the first plan's).
    pub fn dp_figures(&self) -> Option<&DpFigures> {
        self.dp.as_ref()
    }

    /// What certification did ([`Planner::certify`]): whether every limit holds between the
    /// gridpoints too, the repair rounds, the planner's own duration and the price in time.
    /// None when infeasible, and when certification is off ([`CertifySettings::off`]: the
    /// plan is the planner's own, unchecked; [`Plan::check`] measures it).
    pub fn certification(&self) -> Option<&Certification> {
        self.certification.as_ref()
    }

    /// The problem that was solved (path, model, constraints, boundary speeds).
    pub fn problem(&self) -> &Problem {
        &self.problem
    }

    /// The grid planned on (N + 1 gridpoints of the path parameter).
    pub fn grid(&self) -> &Grid {
        &self.grid
    }

    /// The trajectory, when solved: `q(t)`, `qdot(t)`, `qddot(t)` and drive torques at any
    /// time ([`Trajectory::eval`]); itself a [`Path`] in time.
    pub fn trajectory(&self) -> Option<&Trajectory> {
        self.trajectory.as_ref()
    }

    /// The trajectory, or [`Error::Infeasible`].
    pub fn into_trajectory(self) -> Result<Trajectory> {
        match self.trajectory {
            Some(t) => Ok(t),
            None => Err(self.no_trajectory()),
        }
    }

    /// The duration of the motion (s); infinite when there is none.
    pub fn duration(&self) -> Real {
        self.trajectory
            .as_ref()
            .map_or(Real::INFINITY, Trajectory::duration)
    }

    /// Samples the trajectory every `dt` seconds, from `t = 0` to its end `T` (which is
    /// always the last sample): [`TrajectorySamples`] holds per sample `t` (s), `s`, `sdot`
    /// (1/s), `sddot` (1/s^2) and per joint `q` (rad or m), `qdot` (rad/s or m/s), `qddot`
    /// (rad/s^2 or m/s^2) and the drive torques `tau` (N m or N; inverse dynamics of the model,
    /// with its friction when the torque options include it). Per-joint values are row-major
    /// vectors of length `samples * dof` (sample `k`, joint `j` at `k * dof + j`; or
    /// [`TrajectorySamples::q`]`(k)` etc., length dof).
    ///
    /// Errors: no trajectory ([`Error::Infeasible`]); `dt` not positive and finite, or more
    /// than 10 000 000 samples.
    pub fn sample(&self, dt: Real) -> Result<TrajectorySamples> {
        Ok(self.require()?.sample(dt)?)
    }

    /// Checks the trajectory against every limit with the independent checker
    /// ([`checker`]), as `tandem solve` and certification check ([`CheckSettings::dense`]): at every gridpoint (the one-sided states the
    /// planner imposed the limits on) and on a uniform time sampling between the gridpoints
    /// (20 samples per stage, at least 20 000). Joint velocities and accelerations are
    /// recomputed from the trajectory, torques by the model's inverse dynamics. The report
    /// says whether every limit holds (`ok`, within 1e-6 of the limit), whether they hold at
    /// the gridpoints (`ok_at_gridpoints`; between them a grid planner's motion may exceed a
    /// limit slightly, less on finer grids), and the worst value of every limit and where.
    ///
    /// Errors: no trajectory ([`Error::Infeasible`]).
    pub fn check(&self) -> Result<CheckReport> {
        self.check_with(&CheckSettings::dense(self.grid.stages()))
    }

    /// [`Plan::check`] with other settings (a time step, more samples, another tolerance).
    pub fn check_with(&self, settings: &CheckSettings) -> Result<CheckReport> {
        let traj = self.require()?;
        let limits = checker::Limits::from_problem(&self.problem)?;
        Ok(check_trajectory(traj, &limits, settings)?)
    }

    fn require(&self) -> Result<&Trajectory> {
        self.trajectory.as_ref().ok_or_else(|| self.no_trajectory())
    }

    fn no_trajectory(&self) -> Error {
        match &self.outcome {
            Outcome::Infeasible(inf) => Error::Infeasible(Box::new(inf.clone())),
            // A solved outcome always has a trajectory (Planner::plan builds it or fails).
            Outcome::Solved(_) => Error::Topp(crate::ToppError::Unsupported(
                "the plan has a profile but no trajectory".into(),
            )),
        }
    }
}
