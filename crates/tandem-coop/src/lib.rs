//! Cooperating arms carrying one object (work in progress).
