//! [`SensorFrame`]: the physical sensors of a layout, each with the ROS frame its messages
//! carry (`tof_r{ring}_s{k:02}`) and the readings it produced: one for a single-zone ranger,
//! one per zone for a multizone sensor (row-major, as the layout orders them).

use std::ops::Range;

use insideout_env::{SensorKind, TofConfig};

/// One physical sensor of the rings.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SensorFrame {
    /// Its ROS frame id (`tof_r0_s00`).
    pub frame_id: String,
    /// Its readings' indices in the observation.
    pub readings: Range<usize>,
    /// Single-zone or multizone.
    pub kind: SensorKind,
}

/// The physical sensors of `tof`, in reading order.
pub fn sensor_frames(tof: &TofConfig) -> Vec<SensorFrame> {
    let mut out = Vec::with_capacity(tof.num_sensors());
    let mut at = 0;
    for ring in 0..tof.rings.len() {
        let kind = tof.ring_kind(ring);
        let n = tof.readings_per_sensor(kind);
        for k in 0..tof.sensors_per_ring {
            out.push(SensorFrame {
                frame_id: format!("tof_r{ring}_s{k:02}"),
                readings: at..at + n,
                kind,
            });
            at += n;
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_paper_rings_are_48_single_frames_in_reading_order() {
        let tof = TofConfig::default();
        let f = sensor_frames(&tof);
        assert_eq!(f.len(), 48);
        assert_eq!(f[17].frame_id, "tof_r1_s01");
        assert_eq!(f[17].readings, 17..18);
        assert_eq!(f.last().unwrap().readings.end, tof.num_readings());
    }
}
