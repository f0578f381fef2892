//! The delayed-state buffer: a fixed ring of past position and velocity, so that a measurement
//! taken `age` seconds ago is compared with the state of that instant (the role of PX4 EKF2's
//! output-predictor buffers).

use crate::{Real, Vec3};

/// Number of past states kept. At the filter's default covariance rate of 250 Hz
/// ([`EkfConfig::covariance_every`](super::EkfConfig::covariance_every) = 4 at a 1 kHz IMU)
/// this is a horizon of 1.02 s, above the 0.05–0.2 s latency of common GPS receivers.
pub const BUFFER_LEN: usize = 256;

/// One past state.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Entry {
    /// Filter time, s.
    t_s: Real,
    /// Position, m (world ENU).
    p: Vec3,
    /// Velocity, m/s (world ENU).
    v: Vec3,
}

/// Fixed ring of the last [`BUFFER_LEN`] (time, position, velocity) samples; no allocation.
#[derive(Clone, Debug)]
pub struct DelayBuffer {
    entries: [Entry; BUFFER_LEN],
    /// Index of the next write.
    head: usize,
    /// Entries held, ≤ [`BUFFER_LEN`].
    len: usize,
}

impl Default for DelayBuffer {
    fn default() -> Self {
        Self::new()
    }
}

impl DelayBuffer {
    /// An empty buffer.
    pub const fn new() -> Self {
        Self {
            entries: [Entry {
                t_s: 0.0,
                p: Vec3::new(0.0, 0.0, 0.0),
                v: Vec3::new(0.0, 0.0, 0.0),
            }; BUFFER_LEN],
            head: 0,
            len: 0,
        }
    }

    /// Forgets every entry.
    pub fn clear(&mut self) {
        self.len = 0;
        self.head = 0;
    }

    /// Entries held.
    pub fn len(&self) -> usize {
        self.len
    }

    /// No entry held.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Records the state at filter time `t_s` (s): position `p` (m), velocity `v` (m/s). Times
    /// must not decrease. The oldest entry is overwritten when the ring is full.
    pub fn push(&mut self, t_s: Real, p: Vec3, v: Vec3) {
        self.entries[self.head] = Entry { t_s, p, v };
        self.head = (self.head + 1) % BUFFER_LEN;
        self.len = (self.len + 1).min(BUFFER_LEN);
    }

    /// Shifts every stored position and velocity by `dp` (m) and `dv` (m/s): a correction of
    /// the present state applies to the past it was computed against too.
    pub fn shift(&mut self, dp: &Vec3, dv: &Vec3) {
        for e in self.entries.iter_mut() {
            e.p += dp;
            e.v += dv;
        }
    }

    /// Position (m) and velocity (m/s) at filter time `t_s`: the latest entry at or before it,
    /// carried to `t_s` with its velocity (p + v (t − tᵢ)). Before the oldest entry, the oldest
    /// is carried back the same way. `None` when empty.
    pub fn at(&self, t_s: Real) -> Option<(Vec3, Vec3)> {
        if self.len == 0 {
            return None;
        }
        let mut best = self.entries[(self.head + BUFFER_LEN - self.len) % BUFFER_LEN];
        // Newest first: the first entry at or before t is the one.
        for i in 1..=self.len {
            let e = self.entries[(self.head + BUFFER_LEN - i) % BUFFER_LEN];
            if e.t_s <= t_s {
                best = e;
                break;
            }
        }
        Some((best.p + best.v * (t_s - best.t_s), best.v))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_lookup_finds_the_entry_of_the_instant_and_carries_it_with_its_velocity() {
        let mut b = DelayBuffer::new();
        assert!(b.at(0.0).is_none());
        for k in 0..400 {
            let t = k as Real * 0.004;
            b.push(t, Vec3::new(t, 0.0, 0.0), Vec3::new(1.0, 0.0, 0.0));
        }
        assert_eq!(b.len(), BUFFER_LEN);
        let (p, v) = b.at(1.5).unwrap();
        assert!((p.x - 1.5).abs() < 1e-5, "{}", p.x);
        assert_eq!(v.x, 1.0);
        // Older than the horizon: the oldest entry carried back.
        let (p, _) = b.at(0.0).unwrap();
        assert!(p.x.abs() < 1e-5, "{}", p.x);
    }
}
