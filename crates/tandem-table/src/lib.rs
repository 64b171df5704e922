//! Tandem's robot-and-positioning-table crate (seed 002, Jouaneh, Dornfeld, Tomizuka).
//!
//! Work in progress: the design is documented here as the crate grows.
