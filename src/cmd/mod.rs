//! The handlers of `vts` commands that have outgrown `main.rs`, one file each, over typed
//! arguments.

pub mod regress;
pub mod sweep;
