//! [`CellMap`]: the static surfaces of the work cell as the robot's integrator describes them
//! (the floor, a wall or a fence, a pillar: what a CAD export or a commissioning survey gives).
//! One description, two readers: the simulator builds its fixtures from it (`EnvConfig::cell`:
//! rays hit them, the walker keeps clear of them, [`crate::Footprints`]), and the robot's
//! [`crate::Twin`] predicts each sensor's background from it — handed to the twin explicitly,
//! never read from the simulator's colliders. World frame, metres.

use serde::{Deserialize, Serialize};

use crate::error::ConfigError;
use crate::validate::{check_finite, check_positive};

/// Most shapes a cell map may list (a bound on the work a frame's association does).
pub const MAX_CELL_SHAPES: usize = 1024;

/// One static surface of the cell.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "shape", rename_all = "snake_case", deny_unknown_fields)]
pub enum CellShape {
    /// An unbounded plane; free space is where `normal · p > offset`. The floor is normal
    /// (0, 0, 1), offset 0; a wall or a fence is a vertical one.
    Plane {
        /// Unit normal, pointing into free space.
        normal: [f32; 3],
        /// The plane's signed distance from the origin along `normal` (m).
        offset: f32,
    },
    /// A sphere-swept segment: a pillar, a pipe, a rounded fixture.
    Capsule {
        /// Segment start (m).
        a: [f32; 3],
        /// Segment end (m).
        b: [f32; 3],
        /// Radius (m), > 0.
        radius: f32,
    },
    /// An upright box: a table, a cart, a cabinet, a fence panel.
    Box {
        /// Centre (m).
        center: [f32; 3],
        /// Half extents along the box's own x, y and z (m), each > 0.
        half_extents: [f32; 3],
        /// Its turn about the vertical (rad, from +x toward +y). Default 0.
        #[serde(default)]
        yaw: f32,
    },
}

impl CellShape {
    /// The floor of the paper's cell: the plane z = 0.
    pub const FLOOR: CellShape = CellShape::Plane {
        normal: [0.0, 0.0, 1.0],
        offset: 0.0,
    };

    /// Whether this is the floor: the plane z = 0, facing up.
    pub fn is_floor(&self) -> bool {
        matches!(*self, CellShape::Plane { normal, offset }
            if (normal[2] - 1.0).abs() <= 1e-3 && offset == 0.0)
    }
}

/// The cell's static surfaces. `Default` is the paper's cell: the floor and nothing else (its
/// fence is the walker's boundary, not a surface a ray can hit).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CellMap {
    /// The surfaces, in any order.
    pub shapes: Vec<CellShape>,
}

impl Default for CellMap {
    fn default() -> Self {
        CellMap {
            shapes: vec![CellShape::FLOOR],
        }
    }
}

impl CellMap {
    /// Checks every shape; the error names the first bad field (`cell.shapes[2].radius`).
    pub fn validate(&self) -> Result<(), ConfigError> {
        if self.shapes.len() > MAX_CELL_SHAPES {
            return Err(ConfigError::invalid(
                "cell.shapes",
                self.shapes.len(),
                format!("at most {MAX_CELL_SHAPES} shapes"),
            ));
        }
        for (k, s) in self.shapes.iter().enumerate() {
            let f = |name: &str| format!("cell.shapes[{k}].{name}");
            match *s {
                CellShape::Plane { normal, offset } => {
                    for v in normal {
                        check_finite(&f("normal"), v)?;
                    }
                    let n = normal.iter().map(|v| v * v).sum::<f32>().sqrt();
                    if (n - 1.0).abs() > 1e-3 {
                        return Err(ConfigError::invalid(
                            f("normal"),
                            normal,
                            "must be a unit vector",
                        ));
                    }
                    check_finite(&f("offset"), offset)?;
                }
                CellShape::Capsule { a, b, radius } => {
                    for v in a {
                        check_finite(&f("a"), v)?;
                    }
                    for v in b {
                        check_finite(&f("b"), v)?;
                    }
                    check_positive(&f("radius"), radius)?;
                }
                CellShape::Box {
                    center,
                    half_extents,
                    yaw,
                } => {
                    for v in center {
                        check_finite(&f("center"), v)?;
                    }
                    for v in half_extents {
                        check_positive(&f("half_extents"), v)?;
                    }
                    check_finite(&f("yaw"), yaw)?;
                }
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_cell_map_parses_and_bad_shapes_are_named() {
        let m: CellMap = toml::from_str(
            "[[shapes]]\nshape = \"plane\"\nnormal = [0.0, 0.0, 1.0]\noffset = 0.0\n\
             [[shapes]]\nshape = \"capsule\"\na = [1.0, 0.0, 0.0]\nb = [1.0, 0.0, 2.0]\nradius = 0.1\n",
        )
        .unwrap();
        assert_eq!(m.shapes.len(), 2);
        m.validate().unwrap();
        let bad = CellMap {
            shapes: vec![
                CellShape::FLOOR,
                CellShape::Capsule {
                    a: [0.0; 3],
                    b: [0.0, 0.0, 1.0],
                    radius: -0.1,
                },
            ],
        };
        let e = bad.validate().unwrap_err().to_string();
        assert!(e.contains("cell.shapes[1].radius"), "{e}");
        let tilted = CellMap {
            shapes: vec![CellShape::Plane {
                normal: [0.0, 0.0, 2.0],
                offset: 0.0,
            }],
        };
        let e = tilted.validate().unwrap_err().to_string();
        assert!(e.contains("cell.shapes[0].normal"), "{e}");
        assert!(toml::from_str::<CellMap>("[[shapes]]\nshape = \"cube\"\n").is_err());
        assert!(
            toml::from_str::<CellMap>(
                "[[shapes]]\nshape = \"plane\"\nnormal = [0.0, 0.0, 1.0]\noffset = 0.0\ncolour = 1\n"
            )
            .is_err()
        );
    }
}
