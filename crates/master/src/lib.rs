//! placeholder crate root; see the crate's issue
