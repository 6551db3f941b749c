//! Speed and separation monitoring (ISO/TS 15066:2016, 5.5.4): the protective separation
//! distance a moving arm needs from a tracked person, as pure functions over an [`SsmConfig`].
//!
//! `S_p = v_h (T_r + T_s) + v_r T_r + S_s + C + Z_d + Z_r` — the person's travel while the
//! system reacts and the arm stops, the arm's travel while the system reacts, the arm's
//! stopping distance, the intrusion distance, the person's and the arm's position
//! uncertainty. The geometry is the arm's link capsules (the env's DH kinematics) against the
//! person's vertical capsule: [`ArmModel::closest_approach`] gives the separation, the line
//! from the closest arm point to the person and how fast each joint moves that point along it;
//! [`StoppingModel`] turns joint speeds into `T_s` and `S_s`; [`protective_distance`] adds the
//! terms ([`SsmTerms`], each kept for reports); [`assess`] does all three for one frame.
//!
//! Files: `config.rs` ([`SsmConfig`] and its blocks), `stopping.rs`, `separation.rs` (the
//! geometry), `distance.rs` (the formula). Nothing here reads ground truth or keeps state: the
//! caller decides whose estimate of the person it passes (a tracker's, or the truth when
//! scoring).

mod config;
mod distance;
mod separation;
mod stopping;

pub use config::{HumanSpeed, PositionUncertainty, SpeedSource, SsmConfig, UncertaintyRegion};
pub use distance::{Assessment, SsmTerms, assess, protective_distance};
pub use separation::{Approach, ArmModel, SpeedBounds};
pub use stopping::{Levers, Stop, StoppingModel};
