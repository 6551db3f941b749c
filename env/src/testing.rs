//! Helpers the crate's unit tests share.

use rand::{RngExt, rngs::StdRng};
use rapier3d::prelude::Vector;

/// A random unit vector, uniform over the sphere (rejection from the unit ball, away from its
/// centre).
pub(crate) fn random_unit(rng: &mut StdRng) -> Vector {
    loop {
        let v = Vector::new(
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
        );
        if v.length() > 0.1 && v.length() <= 1.0 {
            return v.normalize();
        }
    }
}
