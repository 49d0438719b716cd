//! A user's crate of architectures. The tests in `tests/` snapshot each one's compiled plan
//! (or its diagnostics), so that any change to what an architecture means shows in review.
