//! Chattering: force laws switching so often that the integration would
//! crawl (a contact that touches down and lifts off again and again within
//! a vanishing time).

use std::collections::VecDeque;

/// This many switches …
pub const CHATTER_EVENTS: usize = 50;
/// … within this time (s) stop the integration as chattering.
pub const CHATTER_WINDOW: f64 = 1e-9;

/// The times of the latest switches.
#[derive(Clone, Debug, Default)]
pub struct Chatter {
    recent: VecDeque<f64>,
}

/// A burst of switches: how many, within how long (s).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Burst {
    pub count: usize,
    pub window: f64,
}

impl Chatter {
    /// Records a switch at `t` (s); the burst if the latest
    /// [`CHATTER_EVENTS`] switches, this one included, fall within less
    /// than [`CHATTER_WINDOW`].
    pub fn record(&mut self, t: f64) -> Option<Burst> {
        self.recent.push_back(t);
        if self.recent.len() <= CHATTER_EVENTS {
            return None;
        }
        self.recent.pop_front();
        let window = t - self.recent[0];
        (window < CHATTER_WINDOW).then_some(Burst {
            count: self.recent.len(),
            window,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_burst_of_switches_is_chattering_and_a_steady_rate_is_not() {
        let mut steady = Chatter::default();
        assert!((0..1000).all(|k| steady.record(k as f64 * 1e-3).is_none()));
        let mut burst = Chatter::default();
        let first = (0..=CHATTER_EVENTS)
            .map(|k| burst.record(1.0 + k as f64 * 1e-12))
            .position(|b| b.is_some());
        assert_eq!(first, Some(CHATTER_EVENTS));
        let b = burst.record(1.0 + 1e-10).unwrap();
        assert_eq!(b.count, CHATTER_EVENTS);
        assert!(b.window < CHATTER_WINDOW);
    }
}
