//! Phase-plane numerical integration (NI): being written; see issue 4.
