//! Jouaneh et al.'s paths (docs/table.md), in the robot's base frame (m): the straight line
//! and the three sharp corners of the same total length.

use crate::Real;
use crate::error::Result;
use nalgebra::Vector3;
use std::f64::consts::PI;
use tandem_path::{Line, Polyline, symmetric_corner};

/// Start of the straight line (m).
pub const LINE_START: [Real; 3] = [0.60, -0.15, 0.80];
/// End of the straight line (m).
pub const LINE_END: [Real; 3] = [0.90, 0.15, 0.80];
/// The corner point of the corner paths (m).
pub const CORNER: [Real; 3] = [0.75, 0.0, 0.80];

/// Length of every path (m): that of the line, `0.3 sqrt(2)`.
pub fn paper_length() -> Real {
    0.3 * std::f64::consts::SQRT_2
}

/// The straight line from (0.60, -0.15, 0.80) to (0.90, 0.15, 0.80) m.
pub fn paper_line() -> Result<Line> {
    Ok(Line::new(LINE_START.into(), LINE_END.into())?)
}

/// The vertices of the corner path of interior angle `angle_deg` (degrees): corner at
/// (0.75, 0, 0.80), legs of half the line's length, symmetric about the x axis, opening towards
/// the robot (-x; the 90 degree corner starts where the line starts, at (0.60, -0.15, 0.80)) and
/// travelled from -y to +y like the line. The paper's Figure 5 does not fix the opening; this is
/// our reading (the one the tandem-path tests use).
pub fn paper_corner_vertices(angle_deg: Real) -> Result<[Vector3<Real>; 3]> {
    Ok(symmetric_corner(
        CORNER.into(),
        angle_deg * PI / 180.0,
        paper_length(),
        Vector3::new(-1.0, 0.0, 0.0),
        Vector3::new(0.0, 0.0, -1.0),
    )?)
}

/// The sharp corner path of interior angle `angle_deg` (degrees), see [`paper_corner_vertices`].
pub fn paper_corner(angle_deg: Real) -> Result<Polyline> {
    Ok(Polyline::sharp(&paper_corner_vertices(angle_deg)?)?)
}
