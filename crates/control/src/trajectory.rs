//! Reference trajectories for the modes: C² in position (position, velocity and acceleration
//! continuous), evaluated analytically, allocation-free.
//!
//! Three building blocks:
//! - [`Quintic`]: a 1-D quintic polynomial between two (position, velocity, acceleration) states
//!   in a fixed time. Junctions and yaw turns. [`Quintic3`] is three of them with one duration;
//!   [`Quintic3::stop`] plans a C² stop from any state.
//! - [`Line`]: a rest-to-rest straight leg whose speed profile is v(t) = v_c · smoothstep ramps:
//!   the acceleration is continuous (zero at both ends of each ramp) and the jerk is piecewise
//!   continuous. Peak acceleration 1.5 v_c / T_ramp; v_c is shortened on short legs.
//! - [`Shaper`]: a critically damped second-order filter from a velocity command (a stick) to a
//!   C² reference with an acceleration bound. The modes use it for the altitude climb stick, the
//!   GPS-fixed braking and the yaw stick.
//!
//! Times are local to each piece (a few tens of seconds at most), so `f32` keeps them precise.

use crate::{math, math::vec_finite, setpoint::AxisRef, Real, Vec3};

/// Smallest duration, speed or acceleration used as a divisor; guards against zero or negative
/// configured limits (which then behave as "very slow" instead of producing NaN).
const TINY: Real = 1e-6;

/// Position, velocity and acceleration of a 3-D reference (m, m/s, m/s²).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RefState3 {
    /// Position, m.
    pub pos: Vec3,
    /// Velocity, m/s.
    pub vel: Vec3,
    /// Acceleration, m/s².
    pub acc: Vec3,
}

impl RefState3 {
    /// At rest at `pos`.
    pub const fn rest(pos: Vec3) -> Self {
        Self {
            pos,
            vel: Vec3::new(0.0, 0.0, 0.0),
            acc: Vec3::new(0.0, 0.0, 0.0),
        }
    }

    /// At rest at the origin.
    pub const ORIGIN: RefState3 = RefState3::rest(Vec3::new(0.0, 0.0, 0.0));

    /// The 1-D reference of axis `i` (0 = x, 1 = y, 2 = z).
    pub fn axis(&self, i: usize) -> AxisRef {
        AxisRef {
            pos: self.pos[i],
            vel: self.vel[i],
            acc: self.acc[i],
        }
    }

    /// All components finite.
    pub fn is_finite(&self) -> bool {
        vec_finite(&self.pos) && vec_finite(&self.vel) && vec_finite(&self.acc)
    }
}

/// Cubic smoothstep 3τ² − 2τ³ on [0, 1], clamped outside.
pub fn smoothstep(tau: Real) -> Real {
    let t = tau.clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

/// A 1-D quintic p(t) = Σ cᵢ tⁱ on [0, T] joining two states; sampling after T returns the end
/// state, before 0 the start state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Quintic {
    c: [Real; 6],
    duration: Real,
    end: AxisRef,
}

impl Quintic {
    /// The quintic from `start` to `end` in `duration` s. A duration ≤ 0 gives a jump to `end`
    /// (the caller must not plan that except for identical states).
    pub fn new(start: AxisRef, end: AxisRef, duration: Real) -> Self {
        if duration.is_nan() || duration <= TINY {
            return Self::at(end);
        }
        let t = duration;
        let t2 = t * t;
        let t3 = t2 * t;
        let h = end.pos - start.pos - start.vel * t - 0.5 * start.acc * t2;
        let dv = end.vel - start.vel - start.acc * t;
        let da = end.acc - start.acc;
        let c3 = (10.0 * h - 4.0 * dv * t + 0.5 * da * t2) / t3;
        let c4 = (-15.0 * h + 7.0 * dv * t - da * t2) / (t3 * t);
        let c5 = (6.0 * h - 3.0 * dv * t + 0.5 * da * t2) / (t3 * t2);
        Self {
            c: [start.pos, start.vel, 0.5 * start.acc, c3, c4, c5],
            duration: t,
            end,
        }
    }

    /// The zero-length quintic that stands at `end` (what [`Quintic::new`] gives for a duration
    /// ≤ 0).
    pub const fn at(end: AxisRef) -> Self {
        Self {
            c: [end.pos, 0.0, 0.0, 0.0, 0.0, 0.0],
            duration: 0.0,
            end,
        }
    }

    /// Like [`Quintic::new`], with the shortest duration (from `min_duration` upward, in steps of
    /// 15 %, at most 40 steps) whose sampled speed stays within `v_max` and acceleration within
    /// `a_max`. Where no duration meets the limits (a start state already beyond them) the last
    /// one tried is used.
    pub fn fitted(
        start: AxisRef,
        end: AxisRef,
        v_max: Real,
        a_max: Real,
        min_duration: Real,
    ) -> Self {
        let v_max = v_max.max(TINY);
        let a_max = a_max.max(TINY);
        let dist = math::abs(end.pos - start.pos);
        let dv = math::abs(end.vel - start.vel);
        let da = math::abs(end.acc - start.acc);
        if dist <= TINY && dv <= TINY && da <= TINY {
            return Self::new(start, end, 0.0);
        }
        // First guess from the rest-to-rest quintic: peak speed 1.875 D/T, peak acc 5.774 D/T².
        let mut t = (1.875 * dist / v_max)
            .max(math::sqrt(5.774 * dist / a_max))
            .max(1.5 * dv / a_max)
            .max(min_duration)
            .max(0.05);
        let mut q = Self::new(start, end, t);
        for _ in 0..40 {
            let (vp, ap) = q.peaks();
            // Small tolerance: a start state already at the limit must not force a longer time.
            if vp <= v_max.max(math::abs(start.vel)) * 1.0001
                && ap <= a_max.max(math::abs(start.acc)) * 1.0001
            {
                break;
            }
            t *= 1.15;
            q = Self::new(start, end, t);
        }
        q
    }

    /// A C² stop from `start` to rest with |acceleration| ≤ `a_max` (when |a₀| is below it): the
    /// 1-D case of [`Quintic3::stop`].
    pub fn stop(start: AxisRef, a_max: Real) -> Self {
        let a_max = a_max.max(TINY);
        let v0 = math::abs(start.vel);
        let a0 = math::abs(start.acc);
        let a_avail = (a_max - a0).max(0.5 * a_max);
        let mut t = 1.5 * v0 / a_avail;
        if v0 > TINY || a0 > TINY {
            t = t.max(STOP_MIN_DURATION_S).max(a0 / a_max);
        }
        let end = AxisRef::hold(start.pos + start.vel * (0.5 * t) + start.acc * (t * t / 12.0));
        Self::new(start, end, t)
    }

    /// Largest |velocity| and |acceleration| over 33 samples of [0, T].
    pub fn peaks(&self) -> (Real, Real) {
        let mut vp: Real = 0.0;
        let mut ap: Real = 0.0;
        for k in 0..=32 {
            let s = self.sample(self.duration * (k as Real) / 32.0);
            vp = vp.max(math::abs(s.vel));
            ap = ap.max(math::abs(s.acc));
        }
        (vp, ap)
    }

    /// Duration T, s.
    pub fn duration(&self) -> Real {
        self.duration
    }

    /// The end state.
    pub fn end(&self) -> AxisRef {
        self.end
    }

    /// Position, velocity and acceleration at local time `t` s.
    pub fn sample(&self, t: Real) -> AxisRef {
        if t.is_nan() || t >= self.duration {
            return self.end;
        }
        let t = t.max(0.0);
        let c = &self.c;
        let pos = c[0] + t * (c[1] + t * (c[2] + t * (c[3] + t * (c[4] + t * c[5]))));
        let vel = c[1] + t * (2.0 * c[2] + t * (3.0 * c[3] + t * (4.0 * c[4] + t * 5.0 * c[5])));
        let acc = 2.0 * c[2] + t * (6.0 * c[3] + t * (12.0 * c[4] + t * 20.0 * c[5]));
        AxisRef { pos, vel, acc }
    }
}

/// Three quintics (x, y, z) sharing one duration.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Quintic3 {
    axes: [Quintic; 3],
}

impl Quintic3 {
    /// Per-axis quintics from `start` to `end` in `duration` s.
    pub fn new(start: &RefState3, end: &RefState3, duration: Real) -> Self {
        Self {
            axes: [0, 1, 2].map(|i| Quintic::new(start.axis(i), end.axis(i), duration)),
        }
    }

    /// A C² stop: from `start` to rest, with acceleration magnitude at most `a_max` (when the
    /// start acceleration is below it).
    ///
    /// Derivation: with end velocity and acceleration zero and the end point left free, choosing
    /// p(T) = p₀ + v₀T/2 + a₀T²/12 makes the quintic's t⁵ term vanish, and then
    /// a(τ) = a₀(1 − 4τ + 3τ²) + (6v₀/T)(τ² − τ) with τ = t/T, so |a| ≤ |a₀| + 1.5|v₀|/T.
    /// T = 1.5|v₀| / (a_max − |a₀|) (with at least half of a_max available) meets the bound. The
    /// velocity never reverses when a₀ = 0: v = v₀(1 − smoothstep(τ)).
    pub fn stop(start: &RefState3, a_max: Real) -> Self {
        let a_max = a_max.max(TINY);
        let v0 = start.vel.norm();
        let a0 = start.acc.norm();
        let a_avail = (a_max - a0).max(0.5 * a_max);
        let mut t = 1.5 * v0 / a_avail;
        if v0 > TINY || a0 > TINY {
            // A floor so a pure acceleration (v₀ = 0) unwinds over a finite time with bounded jerk.
            t = t.max(STOP_MIN_DURATION_S).max(a0 / a_max);
        }
        let end = RefState3::rest(start.pos + start.vel * (0.5 * t) + start.acc * (t * t / 12.0));
        Self::new(start, &end, t)
    }

    /// Duration, s.
    pub fn duration(&self) -> Real {
        self.axes[0].duration()
    }

    /// End state.
    pub fn end(&self) -> RefState3 {
        let [x, y, z] = self.axes.map(|q| q.end());
        RefState3 {
            pos: Vec3::new(x.pos, y.pos, z.pos),
            vel: Vec3::new(x.vel, y.vel, z.vel),
            acc: Vec3::new(x.acc, y.acc, z.acc),
        }
    }

    /// State at local time `t` s.
    pub fn sample(&self, t: Real) -> RefState3 {
        let [x, y, z] = self.axes.map(|q| q.sample(t));
        RefState3 {
            pos: Vec3::new(x.pos, y.pos, z.pos),
            vel: Vec3::new(x.vel, y.vel, z.vel),
            acc: Vec3::new(x.acc, y.acc, z.acc),
        }
    }
}

/// A C² stop from any state in two pieces: first the acceleration is unwound linearly to zero
/// at the jerk `jerk` (a cubic, which is the quintic of those end conditions), then
/// [`Quintic3::stop`] brakes from the resulting velocity with zero initial acceleration, whose
/// peak deceleration is exactly `a_max`. Unwinding first keeps the speed overshoot of an entry
/// that is still accelerating to |a₀|²/(2·jerk) instead of letting a long single quintic carry
/// the acceleration on (a 4.5 m/s entry at 1.5 m/s² would otherwise gain 1.3 m/s).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Stop3 {
    unwind: Quintic3,
    brake: Quintic3,
}

impl Stop3 {
    /// The (empty) stop of a reference already at rest at the origin (what [`Stop3::new`] gives
    /// for it).
    pub const AT_ORIGIN: Stop3 = {
        let q = Quintic3 {
            axes: [Quintic::at(AxisRef::hold(0.0)); 3],
        };
        Stop3 {
            unwind: q,
            brake: q,
        }
    };

    /// The stop from `start` with braking acceleration `a_max` (m/s²) and unwinding jerk `jerk`
    /// (m/s³).
    pub fn new(start: &RefState3, a_max: Real, jerk: Real) -> Self {
        let a0 = start.acc;
        let t1 = a0.norm() / jerk.max(TINY);
        let mid = RefState3 {
            pos: start.pos + start.vel * t1 + a0 * (t1 * t1 / 3.0),
            vel: start.vel + a0 * (0.5 * t1),
            acc: Vec3::zeros(),
        };
        let unwind = Quintic3::new(start, &mid, t1);
        Self {
            unwind,
            brake: Quintic3::stop(&mid, a_max),
        }
    }

    /// Total duration, s.
    pub fn duration(&self) -> Real {
        self.unwind.duration() + self.brake.duration()
    }

    /// The rest state at the end.
    pub fn end(&self) -> RefState3 {
        self.brake.end()
    }

    /// State at local time `t` s.
    pub fn sample(&self, t: Real) -> RefState3 {
        let t1 = self.unwind.duration();
        if t < t1 {
            self.unwind.sample(t)
        } else {
            self.brake.sample(t - t1)
        }
    }
}

/// Shortest duration of a [`Quintic3::stop`] that has something to stop, s (documented choice:
/// 0.3 s keeps the jerk of a pure acceleration unwind at a few m/s³).
pub const STOP_MIN_DURATION_S: Real = 0.3;

/// A rest-to-rest straight leg with smoothstep speed ramps.
///
/// Speed along the path: ramp up v = v_c·smoothstep(t/T_r), cruise at v_c, ramp down
/// symmetrically. Each ramp covers v_c·T_r/2; the peak acceleration is 1.5·v_c/T_r, so
/// T_r = 1.5·v_c/a_max. If the leg is shorter than the two ramps, v_c = √(L·a_max/1.5) and there is
/// no cruise. Position, velocity and acceleration are continuous everywhere, and zero velocity and
/// acceleration at both ends, so legs chain C² through rest points.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Line {
    start: Vec3,
    dir: Vec3,
    length: Real,
    v_c: Real,
    t_ramp: Real,
    t_cruise: Real,
}

impl Line {
    /// The zero-length leg standing at `point`.
    pub const fn at(point: Vec3) -> Self {
        Self {
            start: point,
            dir: Vec3::new(0.0, 0.0, 0.0),
            length: 0.0,
            v_c: 0.0,
            t_ramp: 0.0,
            t_cruise: 0.0,
        }
    }

    /// The leg from `start` to `end` with speed at most `v_max` (m/s) and acceleration at most
    /// `a_max` (m/s²). Non-positive limits are treated as tiny positive ones.
    pub fn new(start: Vec3, end: Vec3, v_max: Real, a_max: Real) -> Self {
        let v_max = v_max.max(TINY);
        let a_max = a_max.max(TINY);
        let d = end - start;
        let length = d.norm();
        if length.is_nan() || length <= 1e-6 || !length.is_finite() {
            return Self::at(end);
        }
        let dir = d / length;
        let v_c = v_max.min(math::sqrt(length * a_max / 1.5));
        let t_ramp = 1.5 * v_c / a_max;
        let t_cruise = ((length - v_c * t_ramp) / v_c).max(0.0);
        Self {
            start,
            dir,
            length,
            v_c,
            t_ramp,
            t_cruise,
        }
    }

    /// Total duration, s.
    pub fn duration(&self) -> Real {
        2.0 * self.t_ramp + self.t_cruise
    }

    /// Length, m.
    pub fn length(&self) -> Real {
        self.length
    }

    /// Cruise (peak) speed actually used, m/s.
    pub fn cruise_speed(&self) -> Real {
        self.v_c
    }

    /// Unit direction (zero for a zero-length leg).
    pub fn direction(&self) -> Vec3 {
        self.dir
    }

    /// End point.
    pub fn end_point(&self) -> Vec3 {
        self.start + self.dir * self.length
    }

    /// Arc length, speed and acceleration along the path at local time `t` (s, m/s, m/s²).
    pub fn profile(&self, t: Real) -> (Real, Real, Real) {
        if self.length == 0.0 || t.is_nan() || t <= 0.0 {
            return (0.0, 0.0, 0.0);
        }
        let total = self.duration();
        if t >= total {
            return (self.length, 0.0, 0.0);
        }
        let ramp = |t: Real| -> (Real, Real, Real) {
            let tau = t / self.t_ramp;
            let tau2 = tau * tau;
            let s = self.v_c * self.t_ramp * (tau2 * tau - 0.5 * tau2 * tau2);
            let v = self.v_c * tau2 * (3.0 - 2.0 * tau);
            let a = self.v_c / self.t_ramp * 6.0 * tau * (1.0 - tau);
            (s, v, a)
        };
        if t < self.t_ramp {
            ramp(t)
        } else if t <= self.t_ramp + self.t_cruise {
            (
                0.5 * self.v_c * self.t_ramp + self.v_c * (t - self.t_ramp),
                self.v_c,
                0.0,
            )
        } else {
            let (s, v, a) = ramp(total - t);
            (self.length - s, v, -a)
        }
    }

    /// State at local time `t` s (rest at the start before 0, at the end after the duration).
    pub fn sample(&self, t: Real) -> RefState3 {
        let (s, v, a) = self.profile(t);
        RefState3 {
            pos: self.start + self.dir * s,
            vel: self.dir * v,
            acc: self.dir * a,
        }
    }
}

/// A critically damped second-order shaper from a velocity command to a C² reference.
///
/// Continuous model: ȧ = (a_t − a)/τ, a_t = clamp((v_cmd − v)/(4τ), |a_t| ≤ a_max), v̇ = a,
/// ṗ = v. Without the clamp the velocity loop τs² + s + 1/(4τ) has a double pole at −1/(2τ):
/// no overshoot of the commanded velocity. The acceleration is a continuous state, so the
/// position reference is C²; its magnitude never exceeds a_max once below it. The clamp acts on the
/// vector's magnitude (x/y share one bound). The first-order acceleration update is exact
/// (a += (a_t − a)(1 − e^{−dt/τ})), so any dt is stable.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Shaper {
    /// Current reference.
    pub state: RefState3,
    /// The (dt, τ) for which `blend` was computed: the step is usually fixed, so 1 − e^{−dt/τ}
    /// is taken once, not at every step.
    blend_for: (Real, Real),
    /// 1 − e^{−dt/τ} for `blend_for`.
    blend: Real,
}

impl Shaper {
    /// A shaper at `state`.
    pub const fn new(state: RefState3) -> Self {
        Self {
            state,
            blend_for: (Real::NAN, Real::NAN),
            blend: 0.0,
        }
    }

    /// Advances by `dt` s toward the velocity `vel_cmd` (m/s) with time constant `tau` (s) and
    /// acceleration bound `a_max` (m/s²); returns the new reference.
    pub fn step(&mut self, vel_cmd: Vec3, tau: Real, a_max: Real, dt: Real) -> RefState3 {
        let tau = tau.max(TINY);
        let a_max = a_max.max(TINY);
        let mut a_t = (vel_cmd - self.state.vel) / (4.0 * tau);
        let n = a_t.norm();
        if n > a_max {
            a_t *= a_max / n;
        }
        if self.blend_for != (dt, tau) {
            self.blend_for = (dt, tau);
            self.blend = 1.0 - libm::Libm::<Real>::exp(-dt / tau);
        }
        let blend = self.blend;
        let s = &mut self.state;
        let a_new = s.acc + (a_t - s.acc) * blend;
        // Trapezoidal integration of the (continuous, piecewise-exponential) acceleration.
        let v_new = s.vel + (s.acc + a_new) * (0.5 * dt);
        s.pos += (s.vel + v_new) * (0.5 * dt);
        s.vel = v_new;
        s.acc = a_new;
        *s
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// Largest jump of position, velocity, acceleration between consecutive samples of `f`
    /// at step `h` over [t0, t1], and the largest |vel|, |acc|.
    fn scan(f: impl Fn(Real) -> RefState3, t0: Real, t1: Real, h: Real) -> ([Real; 3], Real, Real) {
        let mut prev = f(t0);
        let mut jumps: [Real; 3] = [0.0; 3];
        let (mut vmax, mut amax): (Real, Real) = (0.0, 0.0);
        let n = ((t1 - t0) / h) as usize;
        for k in 1..=n {
            let s = f(t0 + h * k as Real);
            jumps[0] = jumps[0].max((s.pos - prev.pos).norm());
            jumps[1] = jumps[1].max((s.vel - prev.vel).norm());
            jumps[2] = jumps[2].max((s.acc - prev.acc).norm());
            vmax = vmax.max(s.vel.norm());
            amax = amax.max(s.acc.norm());
            prev = s;
        }
        (jumps, vmax, amax)
    }

    #[test]
    fn quintic_meets_its_boundary_conditions() {
        let a = AxisRef {
            pos: 1.0,
            vel: -0.5,
            acc: 0.3,
        };
        let b = AxisRef {
            pos: 4.0,
            vel: 0.7,
            acc: -0.2,
        };
        let q = Quintic::new(a, b, 2.5);
        let s0 = q.sample(0.0);
        let s1 = q.sample(2.5 - 1e-9);
        for (x, y) in [(s0.pos, a.pos), (s0.vel, a.vel), (s0.acc, a.acc)] {
            assert!((x - y).abs() < 1e-9);
        }
        for (x, y) in [(s1.pos, b.pos), (s1.vel, b.vel), (s1.acc, b.acc)] {
            assert!((x - y).abs() < 1e-6);
        }
    }

    #[test]
    fn quintic_derivatives_match_finite_differences() {
        let q = Quintic::new(AxisRef::hold(0.0), AxisRef::hold(3.0), 2.0);
        let h = 1e-5;
        for k in 1..20 {
            let t = 0.1 * k as Real;
            let (m, p) = (q.sample(t - h), q.sample(t + h));
            let s = q.sample(t);
            assert!(((p.pos - m.pos) / (2.0 * h) - s.vel).abs() < 1e-6);
            assert!(((p.vel - m.vel) / (2.0 * h) - s.acc).abs() < 1e-5);
        }
    }

    #[test]
    fn stop_is_c2_and_bounded_and_ends_at_rest() {
        let start = RefState3 {
            pos: Vec3::new(1.0, 2.0, 3.0),
            vel: Vec3::new(2.0, -1.0, 0.5),
            acc: Vec3::new(0.3, 0.2, -0.1),
        };
        let q = Quintic3::stop(&start, 1.5);
        let s0 = q.sample(0.0);
        assert!((s0.pos - start.pos).norm() < 1e-12);
        assert!((s0.vel - start.vel).norm() < 1e-12);
        assert!((s0.acc - start.acc).norm() < 1e-12);
        let (jumps, _vmax, amax) = scan(|t| q.sample(t), 0.0, q.duration() + 0.5, 1e-3);
        assert!(amax <= 1.5 + 1e-9, "peak acceleration {amax}");
        assert!(jumps[1] < 2e-3 && jumps[2] < 2e-2, "{jumps:?}");
        let e = q.sample(q.duration() + 1.0);
        assert_eq!(e.vel, Vec3::zeros());
        assert_eq!(e.acc, Vec3::zeros());
    }

    #[test]
    fn two_piece_stop_limits_the_speed_overshoot() {
        let start = RefState3 {
            pos: Vec3::zeros(),
            vel: Vec3::new(2.8, 3.6, 0.0),
            acc: Vec3::new(0.93, 1.17, 0.0),
        };
        let v0 = start.vel.norm();
        let a0 = start.acc.norm();
        let s = Stop3::new(&start, 1.5, 4.0);
        let s0 = s.sample(0.0);
        assert!((s0.vel - start.vel).norm() < 1e-12 && (s0.acc - start.acc).norm() < 1e-12);
        let (jumps, vmax, amax) = scan(|t| s.sample(t), 0.0, s.duration() + 0.5, 1e-3);
        assert!(vmax <= v0 + a0 * a0 / 8.0 + 1e-9, "speed {vmax} from {v0}");
        assert!(amax <= 1.5 + 1e-9, "acceleration {amax}");
        assert!(jumps[2] <= 4.0 * 1e-3 * 1.01, "jerk bounded: {:?}", jumps);
        assert_eq!(s.sample(s.duration() + 1.0).vel, Vec3::zeros());
    }

    #[test]
    fn stop_from_rest_is_immediate() {
        let q = Quintic3::stop(&RefState3::rest(Vec3::new(1.0, 1.0, 1.0)), 1.5);
        assert_eq!(q.duration(), 0.0);
        assert_eq!(q.sample(0.0).pos, Vec3::new(1.0, 1.0, 1.0));
    }

    #[test]
    fn long_line_cruises_at_the_cruise_speed() {
        let l = Line::new(Vec3::zeros(), Vec3::new(30.0, 40.0, 0.0), 2.0, 1.5);
        assert_eq!(l.cruise_speed(), 2.0);
        // Ramps of 2 s (1.5·2/1.5), each covering 2 m; cruise 46 m at 2 m/s = 23 s.
        assert!((l.duration() - 27.0).abs() < 1e-9);
        let mid = l.sample(13.5);
        assert!((mid.vel.norm() - 2.0).abs() < 1e-12);
        assert!((l.sample(27.0).pos - Vec3::new(30.0, 40.0, 0.0)).norm() < 1e-12);
    }

    #[test]
    fn short_line_shortens_the_cruise_speed() {
        let l = Line::new(Vec3::zeros(), Vec3::new(1.0, 0.0, 0.0), 2.0, 1.5);
        assert!((l.cruise_speed() - (1.0 * 1.5 / 1.5 as Real).sqrt()).abs() < 1e-12);
        let (_, vmax, amax) = scan(|t| l.sample(t), 0.0, l.duration(), 1e-3);
        assert!(vmax <= l.cruise_speed() + 1e-9);
        assert!(amax <= 1.5 + 1e-9);
    }

    #[test]
    fn shaper_brakes_without_overshoot_within_the_bound() {
        let mut s = Shaper::new(RefState3 {
            pos: Vec3::zeros(),
            vel: Vec3::new(2.0, 0.0, 0.0),
            acc: Vec3::zeros(),
        });
        let mut amax: Real = 0.0;
        let mut prev = s.state;
        for _ in 0..10_000 {
            let st = s.step(Vec3::zeros(), 0.25, 1.5, 1e-3);
            amax = amax.max(st.acc.norm());
            assert!(st.vel.x >= -1e-9, "velocity reversed: {}", st.vel.x);
            assert!((st.acc - prev.acc).norm() < 1e-2, "acceleration jumped");
            prev = st;
        }
        assert!(amax <= 1.5 + 1e-9);
        assert!(s.state.vel.norm() < 1e-3);
        // Linear-region distance would be 4τ·v0 = 2 m; the clamp makes it a little longer.
        assert!(
            s.state.pos.x > 1.9 && s.state.pos.x < 2.6,
            "{}",
            s.state.pos.x
        );
    }

    #[test]
    fn shaper_is_stable_at_a_large_step() {
        let mut s = Shaper::new(RefState3::rest(Vec3::zeros()));
        for _ in 0..1000 {
            s.step(Vec3::new(1.0, 0.0, 0.0), 0.05, 10.0, 0.1);
        }
        assert!((s.state.vel.x - 1.0).abs() < 1e-6);
    }

    proptest! {
        #[test]
        fn lines_are_c2_and_respect_their_limits(
            dx in -50.0..50.0f64, dy in -50.0..50.0f64, dz in -10.0..10.0f64,
            v in 0.2..5.0f64, a in 0.3..4.0f64,
        ) {
            let end = Vec3::new(dx as Real, dy as Real, dz as Real);
            let l = Line::new(Vec3::zeros(), end, v as Real, a as Real);
            let h: Real = 2e-3;
            let (jumps, vmax, amax) = scan(|t| l.sample(t), -0.1, l.duration() + 0.1, h);
            prop_assert!(vmax <= v as Real * (1.0 + 1e-9));
            prop_assert!(amax <= a as Real * (1.0 + 1e-9));
            // Continuity: per-step changes bounded by (bound on the next derivative) × h.
            prop_assert!(jumps[0] <= vmax * h * 1.01 + 1e-9);
            prop_assert!(jumps[1] <= amax * h * 1.01 + 1e-9);
            let jerk_max = 6.0 * l.cruise_speed() / (l.t_ramp * l.t_ramp).max(1e-12);
            prop_assert!(jumps[2] <= jerk_max * h * 1.01 + 1e-9);
            prop_assert!((l.sample(l.duration()).pos - end).norm() < 1e-6);
        }

        #[test]
        fn fitted_quintics_respect_their_limits(
            p0 in -5.0..5.0f64, v0 in -1.0..1.0f64, p1 in -5.0..5.0f64,
        ) {
            let q = Quintic::fitted(
                AxisRef { pos: p0 as Real, vel: v0 as Real, acc: 0.0 },
                AxisRef::hold(p1 as Real),
                1.0,
                2.0,
                0.0,
            );
            let (vp, ap) = q.peaks();
            prop_assert!(vp <= 1.0001 && ap <= 2.0002, "v {} a {}", vp, ap);
        }
    }
}
