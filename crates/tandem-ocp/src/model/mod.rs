//! Planar serial arms with rigid or flexible links on a moving base (to come).
