//! One file per `insideout` subcommand.

pub mod bench;
pub mod cells;
pub mod demo;
pub mod eval;
pub mod generate;
pub mod paper;
pub mod priors;
pub mod progress;
pub mod record;
pub mod replay;
pub mod report;
pub mod safety;
pub mod study;
pub mod train;
