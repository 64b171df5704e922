//! The independent checker: being written; see issue 4.
