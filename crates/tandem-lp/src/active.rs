//! Names for constraints: which row or variable bound, and which side of it.

/// One side of a two-sided constraint `lo <= g . y <= hi`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Side {
    /// The lower bound `lo` (`g . y >= lo`).
    Lower,
    /// The upper bound `hi` (`g . y <= hi`).
    Upper,
}

/// A reference to one side of one constraint: a row, a variable bound, or nothing.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum Active {
    /// No constraint (for example, a coordinate that is free at the optimum because the
    /// objective does not depend on it).
    #[default]
    None,
    /// Row `index` (0-based, in the order given) at the given side. For an equality row
    /// (`lo == hi`) the side is whichever the solver met first; both mean the same line.
    Row {
        /// Row index.
        index: usize,
        /// Which bound of the row.
        side: Side,
    },
    /// The bound of variable `var` (0-based) at the given side.
    Bound {
        /// Variable index.
        var: usize,
        /// Which bound of the variable.
        side: Side,
    },
}

impl Active {
    /// `true` unless this is [`Active::None`].
    pub fn is_some(self) -> bool {
        !matches!(self, Active::None)
    }

    /// The row index, if this names a row.
    pub fn row(self) -> Option<usize> {
        match self {
            Active::Row { index, .. } => Some(index),
            _ => None,
        }
    }
}
