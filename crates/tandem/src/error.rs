//! The facade's error type: every crate's errors in one enum, so that `?` works across the
//! pipeline.

use crate::Infeasibility;
use thiserror::Error;

/// Bad input anywhere in the pipeline, or a trajectory asked of a plan that has none.
///
/// Each variant wraps the error of the crate that found it; their messages name the file,
/// field, joint and value. An infeasible problem is not an error of [`crate::plan`]: it returns
/// a [`crate::Plan`] whose outcome says where and why; only asking that plan for its trajectory
/// ([`crate::Plan::sample`], [`crate::Plan::check`], ...) gives [`Error::Infeasible`].
#[derive(Debug, Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum Error {
    /// Loading or evaluating the robot model failed (a missing file, a malformed URDF, a
    /// joint vector of the wrong length).
    #[error(transparent)]
    Model(#[from] tandem_model::ModelError),
    /// Building a path failed (too few waypoints, lengths that differ, NaN).
    #[error(transparent)]
    Path(#[from] tandem_path::PathError),
    /// Limits, problem, grid, planner settings or trajectory input are bad (the message names
    /// the field, e.g. `limits.velocity[3] (panda_joint4)`, and the value).
    #[error(transparent)]
    Topp(#[from] tandem_topp::ToppError),
    /// The plan has no trajectory: the planner found no motion that respects the limits (on
    /// this grid). The infeasibility says where (`s`, gridpoint), which limit and why.
    #[error("the plan has no trajectory: {}", .0.message)]
    Infeasible(Box<Infeasibility>),
}

/// Shorthand result type of the facade.
pub type Result<T> = std::result::Result<T, Error>;
