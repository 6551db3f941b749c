//! [`foxglove_layout`]: the Foxglove layout a recording opens with — a 3D panel that shows
//! the arm, the people, the fixtures, every ranger's cone, the returns coloured by the
//! robot's class, the particle cloud and the track with its covariance, beside a plot of the
//! speed scale, the separation the eyes see, their `S_p` and the true separation. Written
//! beside the recordings (`foxglove_layout.json`), since it names every sensor's topic.

use serde_json::{Value, json};

use super::config::Topics;
use super::sensors::SensorFrame;

/// The layout for a recording of `sensors` on `topics`.
pub fn foxglove_layout(topics: &Topics, sensors: &[SensorFrame]) -> Value {
    let mut shown = serde_json::Map::new();
    for s in sensors {
        shown.insert(
            topics.sensor_topic(&s.frame_id),
            json!({"visible": true, "color": "#7f7f7f40"}),
        );
    }
    shown.insert("/scene".into(), json!({"visible": true}));
    shown.insert(
        "/tof/returns".into(),
        json!({"visible": true, "pointSize": 8, "colorMode": "rgba-fields"}),
    );
    shown.insert(
        "/insideout/particles".into(),
        json!({"visible": true, "pointSize": 3, "colorMode": "flat", "flatColor": "#f5a623"}),
    );
    shown.insert(
        topics.track.clone(),
        json!({"visible": true, "type": "arrow", "showCovariance": true, "covarianceColor": "#e0303080"}),
    );
    let d = &topics.decision;
    let path = |field: &str| json!({"value": format!("{d}.{field}"), "enabled": true, "timestampMethod": "receiveTime"});
    json!({
        "configById": {
            "3D!insideout": {
                "cameraState": {
                    "distance": 7.0, "perspective": true, "phi": 50.0, "thetaOffset": 35.0,
                    "target": [0.0, 0.0, 0.5], "targetOffset": [0.0, 0.0, 0.0],
                    "targetOrientation": [0.0, 0.0, 0.0, 1.0], "fovy": 45.0, "near": 0.01, "far": 500.0
                },
                "followMode": "follow-none",
                "followTf": "world",
                "scene": {},
                "transforms": {},
                "topics": shown,
                "layers": {
                    "grid": {"layerId": "foxglove.Grid", "visible": true, "frameId": "world",
                             "size": 8, "divisions": 16}
                },
                "publish": {"type": "point"},
                "imageMode": {}
            },
            "Plot!insideout": {
                "title": "speed scale, separation (eyes, truth) and S_p (m)",
                "paths": [path("scale"), path("separation"), path("protective_distance"), path("true_separation")],
                "showLegend": true,
                "isSynced": true
            },
            "RawMessages!insideout": {"topicPath": d, "diffEnabled": false}
        },
        "layout": {
            "direction": "row",
            "first": "3D!insideout",
            "second": {
                "direction": "column",
                "first": "Plot!insideout",
                "second": "RawMessages!insideout",
                "splitPercentage": 60
            },
            "splitPercentage": 65
        },
        "globalVariables": {},
        "userNodes": {},
        "playbackConfig": {"speed": 1.0}
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::recording::sensor_frames;

    #[test]
    fn the_layout_shows_every_sensor_and_plots_the_decision() {
        let sensors = sensor_frames(&insideout_env::TofConfig::default());
        let v = foxglove_layout(&Topics::default(), &sensors);
        let topics = v["configById"]["3D!insideout"]["topics"]
            .as_object()
            .unwrap();
        assert!(topics.contains_key("/tof/r2_s15") && topics.contains_key("/insideout/track"));
        assert_eq!(topics.len(), 48 + 4);
        let plot = v["configById"]["Plot!insideout"]["paths"]
            .as_array()
            .unwrap();
        assert_eq!(plot[0]["value"], "/insideout/decision.scale");
    }
}
