//! What a recording shows in Foxglove: its well-known schemas in JSON encoding
//! (`foxglove.FrameTransforms`, `foxglove.SceneUpdate`, `foxglove.PointCloud`), which its 3D
//! panel draws with no set-up, and our plot message. The JSON Schemas here are ours, written
//! from Foxglove's documented fields (the viewer recognises a schema by its name; the schema
//! tells it that a point cloud's `data` is base64).

use base64::Engine as _;
use insideout_env::rapier3d::prelude::{Pose, Vector};
use serde_json::{Value, json};

use super::messages::Stamp;

/// `foxglove.FrameTransforms`.
pub const FRAME_TRANSFORMS: &str = "foxglove.FrameTransforms";
/// `foxglove.SceneUpdate`.
pub const SCENE_UPDATE: &str = "foxglove.SceneUpdate";
/// `foxglove.PointCloud`.
pub const POINT_CLOUD: &str = "foxglove.PointCloud";

/// A JSON Schema object of `props` (name, schema), all required.
fn object(title: &str, props: &[(&str, Value)]) -> Value {
    let mut p = serde_json::Map::new();
    for (k, v) in props {
        p.insert((*k).into(), v.clone());
    }
    let required: Vec<&str> = props.iter().map(|(k, _)| *k).collect();
    json!({"title": title, "type": "object", "properties": p, "required": required})
}

fn number() -> Value {
    json!({"type": "number"})
}

fn integer() -> Value {
    json!({"type": "integer"})
}

fn string() -> Value {
    json!({"type": "string"})
}

fn array(items: Value) -> Value {
    json!({"type": "array", "items": items})
}

fn time() -> Value {
    object("time", &[("sec", integer()), ("nsec", integer())])
}

fn vector3(title: &str) -> Value {
    object(title, &[("x", number()), ("y", number()), ("z", number())])
}

fn quaternion() -> Value {
    object(
        "foxglove.Quaternion",
        &[
            ("x", number()),
            ("y", number()),
            ("z", number()),
            ("w", number()),
        ],
    )
}

fn pose() -> Value {
    object(
        "foxglove.Pose",
        &[
            ("position", vector3("foxglove.Vector3")),
            ("orientation", quaternion()),
        ],
    )
}

fn color() -> Value {
    object(
        "foxglove.Color",
        &[
            ("r", number()),
            ("g", number()),
            ("b", number()),
            ("a", number()),
        ],
    )
}

/// The JSON Schema text of one of this module's schemas (`None`: not ours).
pub fn schema(name: &str) -> Option<String> {
    let s = match name {
        FRAME_TRANSFORMS => object(
            FRAME_TRANSFORMS,
            &[(
                "transforms",
                array(object(
                    "foxglove.FrameTransform",
                    &[
                        ("timestamp", time()),
                        ("parent_frame_id", string()),
                        ("child_frame_id", string()),
                        ("translation", vector3("foxglove.Vector3")),
                        ("rotation", quaternion()),
                    ],
                )),
            )],
        ),
        SCENE_UPDATE => {
            let shape = |title: &str| {
                object(
                    title,
                    &[
                        ("pose", pose()),
                        ("size", vector3("foxglove.Vector3")),
                        ("color", color()),
                    ],
                )
            };
            let cylinder = object(
                "foxglove.CylinderPrimitive",
                &[
                    ("pose", pose()),
                    ("size", vector3("foxglove.Vector3")),
                    ("bottom_scale", number()),
                    ("top_scale", number()),
                    ("color", color()),
                ],
            );
            let line = object(
                "foxglove.LinePrimitive",
                &[
                    ("type", integer()),
                    ("pose", pose()),
                    ("thickness", number()),
                    ("scale_invariant", json!({"type": "boolean"})),
                    ("points", array(vector3("foxglove.Point3"))),
                    ("color", color()),
                    ("colors", array(color())),
                    ("indices", array(integer())),
                ],
            );
            let entity = object(
                "foxglove.SceneEntity",
                &[
                    ("timestamp", time()),
                    ("frame_id", string()),
                    ("id", string()),
                    ("lifetime", time()),
                    ("frame_locked", json!({"type": "boolean"})),
                    ("metadata", array(json!({"type": "object"}))),
                    ("arrows", array(json!({"type": "object"}))),
                    ("cubes", array(shape("foxglove.CubePrimitive"))),
                    ("spheres", array(shape("foxglove.SpherePrimitive"))),
                    ("cylinders", array(cylinder)),
                    ("lines", array(line)),
                    ("triangles", array(json!({"type": "object"}))),
                    ("texts", array(json!({"type": "object"}))),
                    ("models", array(json!({"type": "object"}))),
                ],
            );
            object(
                SCENE_UPDATE,
                &[
                    ("deletions", array(json!({"type": "object"}))),
                    ("entities", array(entity)),
                ],
            )
        }
        POINT_CLOUD => object(
            POINT_CLOUD,
            &[
                ("timestamp", time()),
                ("frame_id", string()),
                ("pose", pose()),
                ("point_stride", integer()),
                (
                    "fields",
                    array(object(
                        "foxglove.PackedElementField",
                        &[
                            ("name", string()),
                            ("offset", integer()),
                            ("type", integer()),
                        ],
                    )),
                ),
                (
                    "data",
                    json!({"type": "string", "contentEncoding": "base64"}),
                ),
            ],
        ),
        _ => return None,
    };
    Some(s.to_string())
}

/// Foxglove's `{sec, nsec}`.
pub fn time_of(stamp: Stamp) -> Value {
    json!({"sec": stamp / 1_000_000_000, "nsec": stamp % 1_000_000_000})
}

fn vec3(v: Vector) -> Value {
    json!({"x": v.x, "y": v.y, "z": v.z})
}

fn pose_json(p: &Pose) -> Value {
    let q = p.rotation;
    json!({"position": vec3(p.translation), "orientation": {"x": q.x, "y": q.y, "z": q.z, "w": q.w}})
}

/// An RGBA colour.
pub type Rgba = [f32; 4];

fn color_json(c: Rgba) -> Value {
    json!({"r": c[0], "g": c[1], "b": c[2], "a": c[3]})
}

/// One `foxglove.FrameTransform`: `child` at `pose` in `parent`.
pub fn transform(stamp: Stamp, parent: &str, child: &str, pose: &Pose) -> Value {
    let q = pose.rotation;
    json!({
        "timestamp": time_of(stamp),
        "parent_frame_id": parent,
        "child_frame_id": child,
        "translation": vec3(pose.translation),
        "rotation": {"x": q.x, "y": q.y, "z": q.z, "w": q.w},
    })
}

/// A scene entity being built: capsules (a cylinder and two spheres each), boxes and lines,
/// all in the world frame.
#[derive(Debug)]
pub struct Entity {
    id: String,
    frame: String,
    cubes: Vec<Value>,
    spheres: Vec<Value>,
    cylinders: Vec<Value>,
    lines: Vec<Value>,
}

impl Entity {
    /// An empty entity with the id `id` (an entity replaces the last one of its id).
    pub fn new(id: impl Into<String>) -> Entity {
        Entity {
            id: id.into(),
            frame: "world".into(),
            cubes: Vec::new(),
            spheres: Vec::new(),
            cylinders: Vec::new(),
            lines: Vec::new(),
        }
    }

    /// The entity in `frame` and locked to it (it moves with the frame's transforms), in
    /// place of the world frame.
    pub fn in_frame(mut self, frame: &str) -> Entity {
        self.frame = frame.into();
        self
    }

    /// A capsule from `a` to `b` of radius `r`.
    pub fn capsule(&mut self, a: Vector, b: Vector, r: f32, c: Rgba) {
        let d = 2.0 * r;
        for p in [a, b] {
            self.spheres.push(json!({
                "pose": pose_json(&Pose::from_translation(p)),
                "size": {"x": d, "y": d, "z": d},
                "color": color_json(c),
            }));
        }
        let axis = b - a;
        let len = axis.length();
        if len > 1e-6 {
            let rot = insideout_env::rapier3d::prelude::Rotation::from_rotation_arc(
                Vector::Z,
                axis / len,
            );
            let pose = Pose::from_parts((a + b) * 0.5, rot);
            self.cylinders.push(json!({
                "pose": pose_json(&pose),
                "size": {"x": d, "y": d, "z": len},
                "bottom_scale": 1.0,
                "top_scale": 1.0,
                "color": color_json(c),
            }));
        }
    }

    /// A box at `pose` of full extents `size`.
    pub fn cuboid(&mut self, pose: &Pose, size: Vector, c: Rgba) {
        self.cubes
            .push(json!({"pose": pose_json(pose), "size": vec3(size), "color": color_json(c)}));
    }

    /// The `foxglove.SceneEntity` at `stamp`.
    pub fn finish(self, stamp: Stamp) -> Value {
        json!({
            "timestamp": time_of(stamp),
            "frame_locked": self.frame != "world",
            "frame_id": self.frame,
            "id": self.id,
            "lifetime": {"sec": 0, "nsec": 0},
            "metadata": [],
            "arrows": [],
            "cubes": self.cubes,
            "spheres": self.spheres,
            "cylinders": self.cylinders,
            "lines": self.lines,
            "triangles": [],
            "texts": [],
            "models": [],
        })
    }
}

/// A `foxglove.SceneUpdate` of `entities`.
pub fn scene_update(entities: Vec<Value>) -> Value {
    json!({"deletions": [], "entities": entities})
}

/// A `foxglove.PointCloud` of world points, each with its colour (x, y, z as float32 and
/// red, green, blue, alpha as uint8).
pub fn point_cloud(stamp: Stamp, points: &[([f32; 3], Rgba)]) -> Value {
    let mut data = Vec::with_capacity(points.len() * 16);
    for (p, c) in points {
        for v in p {
            data.extend_from_slice(&v.to_le_bytes());
        }
        data.extend(c.iter().map(|v| (v.clamp(0.0, 1.0) * 255.0).round() as u8));
    }
    let field =
        |name: &str, offset: u32, ty: u32| json!({"name": name, "offset": offset, "type": ty});
    json!({
        "timestamp": time_of(stamp),
        "frame_id": "world",
        "pose": pose_json(&Pose::IDENTITY),
        "point_stride": 16,
        "fields": [
            field("x", 0, 7), field("y", 4, 7), field("z", 8, 7),
            field("red", 12, 1), field("green", 13, 1), field("blue", 14, 1), field("alpha", 15, 1),
        ],
        "data": base64::engine::general_purpose::STANDARD.encode(&data),
    })
}

/// A `foxglove.PointCloud` of floor points (x, y as float32; z 0): a particle cloud.
pub fn floor_points(stamp: Stamp, points: &[[f32; 2]]) -> Value {
    let mut data = Vec::with_capacity(points.len() * 8);
    for p in points {
        data.extend_from_slice(&p[0].to_le_bytes());
        data.extend_from_slice(&p[1].to_le_bytes());
    }
    json!({
        "timestamp": time_of(stamp),
        "frame_id": "world",
        "pose": pose_json(&Pose::IDENTITY),
        "point_stride": 8,
        "fields": [{"name": "x", "offset": 0, "type": 7}, {"name": "y", "offset": 4, "type": 7}],
        "data": base64::engine::general_purpose::STANDARD.encode(&data),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn schemas_are_json_with_the_names_foxglove_recognises() {
        for name in [FRAME_TRANSFORMS, SCENE_UPDATE, POINT_CLOUD] {
            let v: Value = serde_json::from_str(&schema(name).unwrap()).unwrap();
            assert_eq!(v["title"], name);
        }
        assert!(schema("foxglove.Nope").is_none());
    }

    #[test]
    fn a_capsule_is_a_cylinder_along_its_axis_and_two_spheres() {
        let mut e = Entity::new("arm");
        e.capsule(Vector::ZERO, Vector::new(0.0, 1.0, 0.0), 0.1, [1.0; 4]);
        let v = e.finish(1_500_000_000);
        assert_eq!(v["timestamp"]["sec"], 1);
        assert_eq!(v["timestamp"]["nsec"], 500_000_000);
        assert_eq!(v["spheres"].as_array().unwrap().len(), 2);
        let c = &v["cylinders"][0];
        assert!((c["size"]["z"].as_f64().unwrap() - 1.0).abs() < 1e-6);
        assert!((c["pose"]["position"]["y"].as_f64().unwrap() - 0.5).abs() < 1e-6);
        // The cylinder's +z is turned onto +y: a quarter turn about x.
        let w = c["pose"]["orientation"]["w"].as_f64().unwrap();
        assert!((w - std::f64::consts::FRAC_1_SQRT_2).abs() < 1e-6, "{w}");
    }

    #[test]
    fn a_point_cloud_packs_16_bytes_a_point() {
        let v = point_cloud(0, &[([1.0, 2.0, 3.0], [1.0, 0.0, 0.0, 1.0])]);
        let data = base64::engine::general_purpose::STANDARD
            .decode(v["data"].as_str().unwrap())
            .unwrap();
        assert_eq!(data.len(), 16);
        assert_eq!(&data[4..8], &2.0f32.to_le_bytes());
        assert_eq!(&data[12..16], &[255, 0, 0, 255]);
    }
}
