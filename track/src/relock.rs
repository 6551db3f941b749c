//! [`Relock`]: whether a measurement that failed a locked filter's gate may re-initialise it,
//! or must first be confirmed by another ([`crate::GateConfig::confirm_radius`]).
//!
//! Why: the robot's association cannot tell every floor return from a foot (a floor return
//! whose noise lands more than the twin's margin short of the floor is the person to it), and
//! such a lone return, far from the track, fails the gate. Restarting there on the spot put
//! the estimate metres from the person until the next real detection. A person the filter
//! really lost is seen again in the next frames, near the same place; one confirming
//! measurement costs that case one frame.

use crate::config::GateConfig;

/// The state of one filter's re-initialisation gate: the last unconfirmed failure.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct Relock {
    /// Where the last unconfirmed failing measurement put the person, and how long ago (s).
    pending: Option<([f32; 2], f32)>,
}

impl Relock {
    /// Time passes by `dt` seconds (every frame, before its measurement is judged).
    pub fn tick(&mut self, dt: f32) {
        if let Some((_, age)) = &mut self.pending {
            *age += dt;
        }
    }

    /// A measurement passed the gate: any pending failure was a stray.
    pub fn clear(&mut self) {
        self.pending = None;
    }

    /// A measurement placing the person at `at` failed the gate: whether it re-initialises
    /// the filter now (no confirmation asked, or it confirms the pending one), else it is
    /// kept as the one to confirm.
    pub fn confirms(&mut self, gate: &GateConfig, at: [f32; 2]) -> bool {
        let Some(radius) = gate.confirm_radius else {
            return true;
        };
        let confirmed = self.pending.is_some_and(|(p, age)| {
            age <= gate.confirm_window && (p[0] - at[0]).hypot(p[1] - at[1]) <= radius
        });
        self.pending = if confirmed { None } else { Some((at, 0.0)) };
        confirmed
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_failure_waits_for_a_second_one_near_it_and_soon() {
        let gate = GateConfig::default();
        let (r, w) = (gate.confirm_radius.unwrap(), gate.confirm_window);
        let mut g = Relock::default();
        assert!(!g.confirms(&gate, [1.0, 1.0]));
        g.tick(0.03);
        // Too far from the first: it becomes the one to confirm.
        assert!(!g.confirms(&gate, [1.0 + r + 0.01, 1.0]));
        g.tick(0.03);
        assert!(g.confirms(&gate, [1.0 + r - 0.01, 1.0]));
        // Confirmed, the slate is clean: the next failure waits again.
        assert!(!g.confirms(&gate, [0.0, 0.0]));
        // Too late.
        g.tick(w + 0.01);
        assert!(!g.confirms(&gate, [0.0, 0.0]));
        // A measurement that passed the gate in between clears it.
        g.tick(0.03);
        g.clear();
        assert!(!g.confirms(&gate, [0.0, 0.0]));
        // Without confirmation, at once.
        let at_once = GateConfig {
            confirm_radius: None,
            ..gate
        };
        assert!(Relock::default().confirms(&at_once, [0.0, 0.0]));
    }
}
