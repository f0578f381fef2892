//! The attitude-law selection and the motor lead of [`AttitudeLaw::ActuatorAware`]: an inversion
//! of the nominal second-order motor model on the rotor-speed commands.
//!
//! # Why
//! The sign STA of eq. (17) is chattering-free only with an ideal actuator. Our motors follow
//! their command through ω̈ + 2ζω_n ω̇ + ω_n² ω = ω_n² ω_cmd (ω_n = 50 rad/s, ζ = 1 by default).
//! In series with that lag the STA has a limit cycle (Boiko & Fridman 2005): on the forest-fire
//! hover about 5.6 Hz, ±0.4° of roll, ±10 rad/s of rotor speed; 2.7° at ω_n = 25 rad/s. Its
//! amplitude falls steeply with the actuator's bandwidth (0.015° at 100 rad/s, 0.002° at 1000).
//!
//! # What runs
//! Each rotor's speed command ω_d from the mixer goes through
//!
//! ```text
//! L(s) = (s²/ω_n² + 2ζ s/ω_n + 1) · ω_f² / (s + ω_f)²,    ω_f = r ω_n
//! ```
//!
//! with the controller's nominal ω_n, ζ ([`crate::NominalParams::motor_natural_freq`],
//! [`crate::NominalParams::motor_damping`]) and r = [`LEAD_BANDWIDTH_RATIO`]. With a motor that
//! matches the nominal, actual speed = ω_f²/(s + ω_f)² ω_d: the STA sees a critically damped
//! actuator r times faster than the motor. L has unit DC gain, so steady states, the anti-windup
//! (which reads the mixer's saturation of ω_d) and the bumpless preloads are those of the paper's
//! law; the STA, its surfaces, gains and robustness argument are unchanged (the lead only
//! shortens the actuator in front of it). The lead's output is clamped to [ω_min, ω_max].
//!
//! The filter ω_f²/(s + ω_f)² is integrated by the trapezoidal rule (A-stable: any dt), holding
//! ω_d over the step; L ω_d is read from its state and its second derivative at the end of the
//! step. Held over the next step, that command lags the continuous inversion by about h, so a
//! matched motor follows the filter's step only to ~85 % at first and then creeps in with the
//! motor's own time constant. Reading the state at the middle of the step inverts a step
//! more exactly, but measured on the mission it chattered more at matched motors (U2, U3 HF RMS
//! 0.0052 N m at r = 5, 0.0049 at r = 6, against 0.0038 below), so the end of the step is kept.
//!
//! # Why this candidate, and r = 5
//! The limit cycle comes from the actuator's phase lag, so the remedy is to take the lag out of
//! the loop; the others do not touch it. An implicit (backward-Euler) discretisation removes the
//! discretisation's own chattering (the 10 ms cycle at ω_n = 1000), not the actuator's. The
//! generalized STA's linear term k₁σ cannot remove a cycle whose harmonic balance is set by the
//! |σ|^½ term's describing-function gain, which grows without bound as the amplitude shrinks,
//! unless k₁ alone destabilises the linear loop. A lead built from the nominal model needs no
//! rotor-speed measurement, keeps the paper's law as it is, and costs 4 second-order filters.
//!
//! r trades the residual cycle (smaller with a larger r) against robustness to a motor slower
//! than the nominal (the lead's high-frequency gain r² is the cost). Forest-fire mission, hover
//! 33–37.5 s, HF RMS about a centred 0.25 s moving average (largest of roll/pitch, of U2/U3, of
//! the four rotors):
//!
//! | plant ω_n / nominal ω_n (rad/s) | law | roll, pitch (°) | U2, U3 (N m) | rotor (rad/s) |
//! |---|---|---|---|---|
//! | 50 / 50  | paper | 0.29   | 0.050  | 7.3  |
//! | 50 / 50  | r = 4 | 0.0027 | 0.0051 | 0.77 |
//! | 50 / 50  | r = 5 | 0.0026 | 0.0038 | 0.54 |
//! | 50 / 50  | r = 6 | 0.0028 | 0.0028 | 0.37 |
//! | 25 / 25  | paper | 2.7    | 0.10   | 13.6 |
//! | 25 / 25  | r = 4 | 0.014  | 0.012  | 1.7  |
//! | 25 / 25  | r = 5 | 0.0067 | 0.0090 | 1.3  |
//! | 25 / 25  | r = 6 | 0.0039 | 0.0063 | 0.88 |
//! | 25 / 50  | r = 4 | 0.097  | 0.026  | 2.2  |
//! | 25 / 50  | r = 5 | 0.16   | 0.031  | 2.8  |
//! | 25 / 50  | r = 6 | 0.42   | 0.047  | 4.8  |
//!
//! r = 5 is the one that meets every target of issue 10 (matched: ≤ 0.02°, ≤ 0.005 N m,
//! ≤ 1 rad/s at 50 rad/s; ≤ 0.1° and ≤ 0.01 N m at 25 rad/s; a 2× slower motor than the
//! nominal: ≤ 0.3°).
//!
//! # Limits
//! A motor much *faster* than the nominal is over-led: the actuator the STA sees then has a
//! high-frequency gain up to r² = 25. At 2× (plant 100, nominal 50) the attitude stays quiet
//! (0.003°) but the rotors chatter at 3.5 rad/s; at 20× (plant 1000, nominal 50) the forest-fire
//! mission crashes. Set the nominal to the motors' measured response, or fly
//! [`AttitudeLaw::Paper`] on a vehicle whose motors are not characterised.
//!
//! ω_f = 5 ω_n must also stay well below the control rate's Nyquist frequency π/h (3142 rad/s
//! at 1 ms): with a matched ω_n = 100 rad/s (ω_f = 500) the hover is at 0.003°, 0.0014 N m,
//! 0.17 rad/s, but with a matched ω_n = 1000 rad/s (ω_f = 5000) the discrete lead amplifies the
//! 1 kHz chattering and the rotors swing at 283 rad/s HF RMS (0.21° of roll). No cap on ω_f is
//! applied yet: for motors that fast, fly [`AttitudeLaw::Paper`].
//!
//! A command step of Δ moves the lead's output by up to r²Δ = 25Δ. Unbounded, that put aggressive
//! manoeuvres against the rotor limits, past the mixer's priority (the clamp after the mixer is
//! not its desaturation): 2 of 16 runs of the random-switching campaign
//! (`random_switching_campaign_is_stable`) flipped over. So the lead's correction, L ω_d − ω_d,
//! is limited to ±[`LEAD_CORRECTION_LIMIT`] (40 rad/s) per rotor: the limit cycle it removes
//! swings the rotors by ±10 rad/s at ω_n = 50 rad/s (±20 at 25), well inside, while a large step
//! gets no more than 40 rad/s of lead. With it, 200 random-switching runs of that campaign
//! (`supertwist campaign`, seed 7) have no crash, as with the paper's law, and the hover figures
//! above hold (50/50: 0.0025°, 0.0038 N m, 0.53 rad/s; 25/25: 0.0073°, 0.0087 N m; 25/50:
//! 0.16°). Leading the torques U2..U4 before the mixer instead (so that the mixer's priority
//! acts on the led commands) was tried and is worse: 9 of the same 16 runs crashed.
//!
//! A motor 20× faster than the nominal (1000 against 50 rad/s) is over-led: the rotors then
//! chatter at the correction limit and the landing is not detected. Set the nominal to the
//! motors' measured response, or fly [`AttitudeLaw::Paper`].
//!
//! # The default
//! [`AttitudeLaw::ActuatorAware`] is the default: it is what makes the paper's claim of
//! chattering-free control hold with these motors. `attitude_law = "paper"` flies eq. (17) as
//! printed, limit cycle included (`supertwist chatter-predict` predicts it).

use crate::{math::valid_dt, params::NominalParams, Real};

/// Ratio r = ω_f/ω_n of the bandwidth of the filter that makes the motor inversion proper to the
/// nominal motor's natural frequency. Documented choice: 5, measured (module docs): 250 rad/s at
/// the default ω_n = 50 rad/s, under a quarter of the 1 kHz control rate's Nyquist frequency
/// (π/h = 3142 rad/s), so the trapezoidal filter's frequency warping stays small.
pub const LEAD_BANDWIDTH_RATIO: Real = 5.0;

/// Largest correction L ω_d − ω_d the lead adds to a rotor-speed command, rad/s. Documented
/// choice (module docs, # Limits): 4× the ±10 rad/s rotor swing of the limit cycle it removes
/// at the default ω_n; 20 and 80 measured the same on the hover and the campaign.
pub const LEAD_CORRECTION_LIMIT: Real = 40.0;

/// Which attitude law the stack runs (`[controller] attitude_law` in a scenario).
///
/// The default is [`AttitudeLaw::ActuatorAware`] (module docs, # The default). It inverts the
/// nominal motor model it is given: a motor much faster than that model is over-led (an ideal
/// actuator is the extreme), so fly [`AttitudeLaw::Paper`] on motors that are not characterised.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(rename_all = "snake_case")
)]
pub enum AttitudeLaw {
    /// The paper's explicit STA, eq. (9)–(17), with the rotor commands of the mixer sent as they
    /// are.
    Paper,
    /// The same STA, with the rotor commands passed through the inversion of the nominal motor
    /// model ([`MotorLead`], module docs). The default.
    #[default]
    ActuatorAware,
}

impl AttitudeLaw {
    /// The default law (the [`Default`]): [`AttitudeLaw::ActuatorAware`].
    pub const DEFAULT: AttitudeLaw = AttitudeLaw::ActuatorAware;

    /// The scenario spelling: `paper` or `actuator_aware`.
    pub const fn name(self) -> &'static str {
        match self {
            AttitudeLaw::Paper => "paper",
            AttitudeLaw::ActuatorAware => "actuator_aware",
        }
    }
}

/// The state of the motor lead: the filter F's output y and rate ẏ per rotor (rad/s, rad/s²),
/// and the step's coefficients, computed once per (dt, ω_n, ζ).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MotorLead {
    y: [Real; 4],
    y_dot: [Real; 4],
    valid: bool,
    coef: LeadCoefficients,
}

/// The lead's step as a linear map, for one (dt, ω_n, ζ): the trapezoidal step of F,
/// x⁺ = Q x + R u with x = (y, ẏ), and the output L u = o_y y + o_yd ẏ + o_u u.
#[derive(Clone, Copy, Debug, PartialEq)]
struct LeadCoefficients {
    /// (dt s, ω_n rad/s, ζ) these were computed for; NaN before the first step.
    key: [Real; 3],
    q: [[Real; 2]; 2],
    r: [Real; 2],
    o_y: Real,
    o_yd: Real,
    o_u: Real,
}

impl LeadCoefficients {
    const UNSET: LeadCoefficients = LeadCoefficients {
        key: [Real::NAN; 3],
        q: [[0.0; 2]; 2],
        r: [0.0; 2],
        o_y: 0.0,
        o_yd: 0.0,
        o_u: 0.0,
    };

    /// The coefficients for step `h` (s; valid) and the nominal motor ω_n `wn` (rad/s,
    /// positive), damping `zeta`.
    ///
    /// F is y'' = ω_f² (u − y) − 2 ω_f y', x' = M x + N u with M = [[0, 1], [−ω_f², −2ω_f]],
    /// N = (0, ω_f²). Its trapezoidal step with u held: x⁺ = P (I + h/2 M) x + P h N u, with
    /// P = (I − h/2 M)⁻¹ = [[1 + hω_f, h/2], [−h/2 ω_f², 1]] / (1 + hω_f/2)². The output
    /// y + c1 y' + c2 y'' (c1 = 2ζ/ω_n, c2 = 1/ω_n²) with y'' from F.
    fn new(h: Real, wn: Real, zeta: Real) -> Self {
        let wf = LEAD_BANDWIDTH_RATIO * wn;
        let wf2 = wf * wf;
        let inv = 1.0 / ((1.0 + 0.5 * h * wf) * (1.0 + 0.5 * h * wf));
        let p = [
            [(1.0 + h * wf) * inv, 0.5 * h * inv],
            [-0.5 * h * wf2 * inv, inv],
        ];
        // I + h/2 M.
        let e = [[1.0, 0.5 * h], [-0.5 * h * wf2, 1.0 - h * wf]];
        let q = core::array::from_fn(|i| {
            core::array::from_fn(|j| p[i][0] * e[0][j] + p[i][1] * e[1][j])
        });
        let c1 = 2.0 * zeta / wn;
        let c2 = 1.0 / (wn * wn);
        LeadCoefficients {
            key: [h, wn, zeta],
            q,
            r: [p[0][1] * h * wf2, p[1][1] * h * wf2],
            o_y: 1.0 - c2 * wf2,
            o_yd: c1 - 2.0 * c2 * wf,
            o_u: c2 * wf2,
        }
    }
}

impl Default for MotorLead {
    fn default() -> Self {
        Self::NEW
    }
}

impl MotorLead {
    /// A lead at rest: its first step starts it at the given command (output = command).
    pub const NEW: MotorLead = MotorLead {
        y: [0.0; 4],
        y_dot: [0.0; 4],
        valid: false,
        coef: LeadCoefficients::UNSET,
    };

    /// Forgets the state: the next step starts at its command.
    pub fn reset(&mut self) {
        self.y = [0.0; 4];
        self.y_dot = [0.0; 4];
        self.valid = false;
    }

    /// One step: the rotor-speed commands (rad/s) to send for the mixer's `desired` (rad/s),
    /// `dt` s after the previous step, within [ω_min, ω_max] of `p`. A `dt` that is not
    /// positive and finite advances nothing; non-finite commands or a non-positive nominal ω_n
    /// restart the lead at `desired`.
    pub fn step(&mut self, p: &NominalParams, desired: [Real; 4], dt: Real) -> [Real; 4] {
        let finite = desired.iter().all(|w| w.is_finite());
        let led = self.lead(p, desired, finite, dt);
        if !finite {
            return led; // a restart at the command: nothing to clamp it against
        }
        // Finite numbers only here, so `a < b ? a : b` is min (one MINSD) without the NaN
        // handling of `Real::min`.
        let min = |a: Real, b: Real| if a < b { a } else { b };
        let max = |a: Real, b: Real| if a > b { a } else { b };
        let lim = LEAD_CORRECTION_LIMIT;
        core::array::from_fn(|i| {
            let w = desired[i] + min(max(led[i] - desired[i], -lim), lim);
            min(max(w, p.omega_min), p.omega_max)
        })
    }

    /// [`Self::step`] without the clamp to the rotor-speed range: L applied to any four
    /// signals (the stack leads U2..U4 with it, before the mixer).
    pub fn step_unclamped(&mut self, p: &NominalParams, desired: [Real; 4], dt: Real) -> [Real; 4] {
        self.lead(p, desired, desired.iter().all(|w| w.is_finite()), dt)
    }

    /// [`Self::step_unclamped`], told whether `desired` is finite.
    #[inline]
    fn lead(&mut self, p: &NominalParams, desired: [Real; 4], finite: bool, dt: Real) -> [Real; 4] {
        let wn = p.motor_natural_freq;
        let zeta = p.motor_damping;
        let usable = finite && wn.is_finite() && wn > 0.0 && zeta.is_finite();
        if !usable || !self.valid {
            self.y = desired;
            self.y_dot = [0.0; 4];
            self.valid = usable;
            return desired;
        }
        if valid_dt(dt) {
            let c = &mut self.coef;
            if c.key[0] != dt || c.key[1] != wn || c.key[2] != zeta {
                *c = LeadCoefficients::new(dt, wn, zeta);
            }
            let (q, r) = (c.q, c.r);
            for ((y, y_dot), &u) in self.y.iter_mut().zip(&mut self.y_dot).zip(&desired) {
                let (y0, yd0) = (*y, *y_dot);
                *y = q[0][0] * y0 + q[0][1] * yd0 + r[0] * u;
                *y_dot = q[1][0] * y0 + q[1][1] * yd0 + r[1] * u;
            }
        } else if self.coef.key[1] != wn || self.coef.key[2] != zeta {
            // No step, but the output needs the coefficients of this motor: any valid dt.
            self.coef = LeadCoefficients::new(1e-3, wn, zeta);
        }
        let c = &self.coef;
        // L ω_d from the state at the end of the step (module docs: why not its middle).
        core::array::from_fn(|i| c.o_y * self.y[i] + c.o_yd * self.y_dot[i] + c.o_u * desired[i])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The nominal motor ω̈ + 2ζω_n ω̇ + ω_n²ω = ω_n² u, by semi-implicit Euler at a fine step.
    fn motor(p: &NominalParams, w: &mut [Real; 2], u: Real, dt: Real) {
        let n = 20;
        let h = dt / n as Real;
        let wn = p.motor_natural_freq;
        for _ in 0..n {
            w[1] += h * (wn * wn * (u - w[0]) - 2.0 * p.motor_damping * wn * w[1]);
            w[0] += h * w[1];
        }
    }

    #[test]
    fn starts_at_its_command_and_holds_a_constant() {
        let p = NominalParams::default();
        let mut lead = MotorLead::NEW;
        let d = [500.0, 510.0, 520.0, 530.0];
        assert_eq!(lead.step(&p, d, 0.001), d);
        for _ in 0..100 {
            let out = lead.step(&p, d, 0.001);
            for i in 0..4 {
                assert!((out[i] - d[i]).abs() < 1e-9);
            }
        }
    }

    #[test]
    fn a_matched_motor_rises_several_times_faster_through_the_lead() {
        // GIVEN a nominal motor of 50 rad/s WHEN the command steps by 2 rad/s (small enough
        // that the lead's output stays in range) THEN the motor driven through the lead reaches
        // half the step in under a third of the bare motor's time (1.68/ω_n = 34 ms), and both
        // settle at the command.
        let p = NominalParams::default();
        let dt = 0.001;
        let mut lead = MotorLead::NEW;
        let mut m = [500.0, 0.0];
        let mut bare = [500.0, 0.0];
        lead.step(&p, [500.0; 4], dt);
        let mut t50 = None;
        let mut bare50 = None;
        for k in 1..1000 {
            let cmd = lead.step(&p, [502.0; 4], dt)[0];
            assert!(cmd < p.omega_max);
            motor(&p, &mut m, cmd, dt);
            motor(&p, &mut bare, 502.0, dt);
            if t50.is_none() && m[0] >= 501.0 {
                t50 = Some(k as Real * dt);
            }
            if bare50.is_none() && bare[0] >= 501.0 {
                bare50 = Some(k as Real * dt);
            }
        }
        let t50 = t50.expect("the led motor reaches 50 %");
        let bare50 = bare50.expect("the bare motor too");
        assert!(3.0 * t50 < bare50, "t50 = {t50} s, bare {bare50} s");
        assert!(
            (m[0] - 502.0).abs() < 1e-3,
            "settles at the command: {}",
            m[0]
        );
    }

    #[test]
    fn output_is_within_the_speed_range_and_bad_inputs_restart() {
        let p = NominalParams::default();
        let mut lead = MotorLead::NEW;
        lead.step(&p, [500.0; 4], 0.001);
        // A step to the top: the output stays in range and its lead is at most the limit.
        let out = lead.step(&p, [870.0; 4], 0.001);
        assert!(out.iter().all(|&w| w <= p.omega_max));
        assert!(out.iter().all(|&w| w <= 870.0 + LEAD_CORRECTION_LIMIT));
        let out = lead.step(&p, [1000.0; 4], 0.001);
        assert!(out.iter().all(|&w| w == p.omega_max));
        let out = lead.step(&p, [Real::NAN; 4], 0.001);
        assert!(out.iter().all(|w| w.is_nan()));
        assert_eq!(lead.step(&p, [400.0; 4], 0.001), [400.0; 4]);
        assert_eq!(lead.step(&p, [400.0; 4], Real::NAN), [400.0; 4]);
    }
}
