//! A collocation solver for two-point boundary value problems (to come).
