//! Dynamic programming (DP): being written; see issue 4.
