//! Multi-target tracking metrics: how a set of tracks matches the people in a cell.
//!
//! - [`gospa`]: the generalised optimal sub-pattern assignment metric of one frame
//!   (Rahmathullah, García-Fernández and Svensson, *Generalized optimal sub-pattern assignment
//!   metric*, FUSION 2017) with α = 2, split into its localisation, missed and false parts.
//! - [`ClearMot`]: the CLEAR MOT counts over a sequence (Bernardin and Stiefelhagen,
//!   *Evaluating multiple object tracking performance: the CLEAR MOT metrics*, 2008): MOTA,
//!   MOTP, identity switches, misses and false tracks, with the matching `motmetrics` uses.
//!
//! Both take floor positions (m, world frame) and assign by the Hungarian method
//! (`pathfinding`'s Kuhn–Munkres). Sets are at most [`MAX_OBJECTS`] a frame: the assignment
//! matrix is their product.

mod assignment;
mod clear_mot;
mod gospa;

pub(crate) use assignment::assign;
pub use clear_mot::{ClearMot, MotSummary};
pub use gospa::{Gospa, gospa};

/// The most truths or estimates a frame may hold (a cell holds a few people; the cap bounds the
/// assignment's memory).
pub const MAX_OBJECTS: usize = 1024;
