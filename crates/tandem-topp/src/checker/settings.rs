//! The checker's settings: how densely to sample between the gridpoints, and the verdict
//! tolerance.

use crate::Real;
use crate::error::{Result, ToppError};

/// Default verdict tolerance: a normalized violation above it fails the check.
pub const DEFAULT_TOLERANCE: Real = 1e-6;

/// Default smallest number of uniform time samples between the gridpoints.
pub const DEFAULT_MIN_SAMPLES: usize = 10_000;

/// Default number of uniform time samples per stage (when it gives more than
/// [`DEFAULT_MIN_SAMPLES`]).
pub const DEFAULT_SAMPLES_PER_STAGE: usize = 4;

/// Fewest uniform time samples of the dense check of a plan ([`CheckSettings::dense`]).
pub const DENSE_MIN_SAMPLES: usize = 20_000;

/// Uniform time samples per stage of the dense check of a plan.
pub const DENSE_SAMPLES_PER_STAGE: usize = 20;

/// Most uniform time samples of the dense check of a plan.
pub const DENSE_MAX_SAMPLES: usize = 400_000;

/// The number of samples of the dense check of a plan on `stages` stages:
/// [`DENSE_SAMPLES_PER_STAGE`] per stage, from [`DENSE_MIN_SAMPLES`] to [`DENSE_MAX_SAMPLES`].
pub fn dense_samples(stages: usize) -> usize {
    (DENSE_SAMPLES_PER_STAGE * stages).clamp(DENSE_MIN_SAMPLES, DENSE_MAX_SAMPLES)
}

/// Settings of the checker.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CheckSettings {
    /// Time step of the uniform samples between gridpoints (s); `None`: see `min_samples`.
    pub dt: Option<Real>,
    /// Without `dt`: at least this many uniform samples. Default [`DEFAULT_MIN_SAMPLES`].
    pub min_samples: usize,
    /// Without `dt`: at least this many samples per stage on average. Default
    /// [`DEFAULT_SAMPLES_PER_STAGE`].
    pub samples_per_stage: usize,
    /// Largest normalized violation that passes. Default [`DEFAULT_TOLERANCE`].
    pub tolerance: Real,
}

impl Default for CheckSettings {
    fn default() -> Self {
        Self {
            dt: None,
            min_samples: DEFAULT_MIN_SAMPLES,
            samples_per_stage: DEFAULT_SAMPLES_PER_STAGE,
            tolerance: DEFAULT_TOLERANCE,
        }
    }
}

impl CheckSettings {
    /// The dense check of a plan on `stages` stages, as `tandem solve` and the library's
    /// certified planning run it: [`dense_samples`] uniform samples in time (at least
    /// [`DENSE_SAMPLES_PER_STAGE`] per stage), the default tolerance.
    pub fn dense(stages: usize) -> Self {
        Self {
            min_samples: dense_samples(stages),
            samples_per_stage: DENSE_SAMPLES_PER_STAGE,
            ..Self::default()
        }
    }
}

/// Rejects a tolerance that is not finite and non-negative.
pub(super) fn check_settings(settings: &CheckSettings) -> Result<()> {
    if !(settings.tolerance.is_finite() && settings.tolerance >= 0.0) {
        return Err(ToppError::BadValue {
            what: "check.tolerance".into(),
            value: settings.tolerance,
            reason: "must be finite and non-negative".into(),
        });
    }
    Ok(())
}
