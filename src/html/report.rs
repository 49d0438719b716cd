//! The HTML report (later in this change).
