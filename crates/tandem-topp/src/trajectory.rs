//! Profile -> trajectory: being written; see issue 4.
