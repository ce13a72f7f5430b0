//! The subcommands of the `raio` binary, one file each.

pub mod bench;
pub mod render;
