//! The subcommands of the `raio` binary, one file each.

pub mod bench;
pub mod compare;
pub mod farm;
pub mod huge_pages;
pub mod merge;
pub mod project;
pub mod raster;
pub mod render;
