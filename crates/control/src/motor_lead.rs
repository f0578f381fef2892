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
//! L(s) = (s²/ω_n² + 2ζ s/ω_n + 1) · ω_f³ / (s + ω_f)³,    ω_f = r ω_n
//! ```
//!
//! with the controller's nominal ω_n, ζ ([`crate::NominalParams::motor_natural_freq`],
//! [`crate::NominalParams::motor_damping`]) and r = [`LEAD_BANDWIDTH_RATIO`]. With a motor that
//! matches the nominal, actual speed = ω_f³/(s + ω_f)³ ω_d: the STA sees a critically damped
//! actuator r times faster than the motor. L has unit DC gain, so steady states, the anti-windup
//! (which reads the mixer's saturation of ω_d) and the bumpless preloads are those of the paper's
//! law; the STA, its surfaces, gains and robustness argument are unchanged (the lead only
//! shortens the actuator in front of it). The lead's correction is limited (# Limits) and its
//! output clamped to [ω_min, ω_max].
//!
//! The filter ω_f³/(s + ω_f)³ is integrated by the trapezoidal rule (A-stable: any dt), holding
//! ω_d over the step, with its coefficients computed once per (dt, ω_n, ζ); L ω_d is read from its
//! state (y, ẏ, ÿ) at the end of the step.
//!
//! # Why third order
//! The first version used ω_f²/(s + ω_f)²: L was then biproper, with a high-frequency gain r² =
//! 25 that passes measurement noise straight to the rotors. On the ideal-sensor mission it left
//! less of the cycle (hover U2/U3 0.0038 N m, rotors 0.53 rad/s; 25/25: 0.0087 N m), but on the
//! sensor-noise campaign (`scenarios/forest_fire_campaign.toml`: attitude noise up to 0.002 rad,
//! GPS up to 0.1 m, motors ±20 % off the nominal; `supertwist compare ... --laws
//! sta,sta_paper,pid --runs 200`) 6 of 200 runs crashed and 5 flew away (paper law: 1 flyaway),
//! success 58.5 % against 72 %, 95th percentile of the largest error 4.1 m against 0.56 m. The
//! noise drove the lead into its correction limit, the roll loop lost authority and its
//! integral wound up into slow oscillations of 0.3 rad. With ω_f³/(s + ω_f)³, L is strictly
//! proper and its gain falls above ω_f: the same campaign has no failed run, success 66.5 %,
//! 95th percentile 0.59 m. Tried and worse: a second-order filter with the correction limited
//! to 15 or 25 rad/s (67 %, 63 %, and the 25/50 case above 0.3°), r = 3 (70 %, 25/50 at 0.2°),
//! a third-order filter with r = 6.5 or 8 (62 %, 62.5 %, 95th percentiles 1.3 m and 3.4 m).
//!
//! Measured again after the bumpless-preload fix (`crate::stack`: switches no longer wind the
//! attitude integrals on noisy estimates), which removed most of those failures: this law
//! 200/200 flown, success 72.5 % (paper law 70.5 %, no failure); the second-order lead 3
//! failures (two touchdowns at 1.01 m/s, one flyaway on a motor 18 % faster than the nominal,
//! over-led), 70.5 %; the third order with its third pole at 3 ω_f instead of ω_f 0 failures,
//! 72 %, and less hover cycle (0.0061 N m, 1.2 rad/s at 50/50; 0.0135 N m at 25/25), but on the
//! same campaign with 25 rad/s motors (plant and nominal) 46 of 200 runs crashed against 16
//! with this law (paper law: 152); a filter bandwidth held at 250 rad/s for slow motors met the
//! 25/25 torque target (0.0071 N m) but failed 97 of those 200 (before the fix, when this law
//! failed 14); a third-order Butterworth
//! filter at 250 rad/s left more cycle at 50/50 (0.0091 N m, 2.3 rad/s). This lead stays, and
//! the default predictive law builds on it: the robust end of that trade.
//!
//! # Why this candidate, and r = 5
//! The limit cycle comes from the actuator's phase lag, so the remedy is to take the lag out of
//! the loop; the others do not touch it. An implicit (backward-Euler) discretisation removes the
//! discretisation's own chattering (the 10 ms cycle at ω_n = 1000), not the actuator's. The
//! generalized STA's linear term k₁σ cannot remove a cycle whose harmonic balance is set by the
//! |σ|^½ term's describing-function gain, which grows without bound as the amplitude shrinks,
//! unless k₁ alone destabilises the linear loop. A lead built from the nominal model needs no
//! rotor-speed measurement, keeps the paper's law as it is, and costs 4 small filters.
//!
//! Forest-fire mission, hover 33–37.5 s, HF RMS about a centred 0.25 s moving average (largest of
//! roll/pitch, of U2/U3, of the four rotors):
//!
//! | plant ω_n / nominal ω_n (rad/s) | law | roll, pitch (°) | U2, U3 (N m) | rotor (rad/s) |
//! |---|---|---|---|---|
//! | 50 / 50  | paper | 0.29   | 0.050  | 7.3  |
//! | 50 / 50  | third order, r = 5 (the lead used) | 0.0056 | 0.0083 | 1.7 |
//! | 50 / 50  | third order, r = 6.5 | 0.0029 | 0.0065 | 1.4 |
//! | 50 / 50  | second order, r = 5 | 0.0025 | 0.0038 | 0.53 |
//! | 25 / 25  | paper | 2.7    | 0.10   | 13.7 |
//! | 25 / 25  | third order, r = 5 (the lead used) | 0.048 | 0.020 | 3.4 |
//! | 25 / 25  | second order, r = 5 | 0.0066 | 0.0088 | 1.2 |
//! | 25 / 50  | third order, r = 5 (the lead used) | 0.028 | 0.014 | 1.2 |
//! | 25 / 50  | second order, r = 5 | 0.16   | 0.031  | 2.8 |
//!
//! r = 5 keeps ω_f under a quarter of the 1 kHz control rate's Nyquist frequency at the default
//! ω_n, and was the most robust on the campaign. Against issue 10's targets it meets the
//! attitude ones (≤ 0.02° at 50 rad/s, ≤ 0.1° at 25, ≤ 0.3° with a 2× model error) but not the
//! torque and rotor ones at 50 rad/s (≤ 0.005 N m, ≤ 1 rad/s) nor the torque at 25 (≤ 0.01
//! N m): the second-order lead met those and was not robust to sensor noise.
//!
//! # The predictor ([`AttitudeLaw::Predictive`])
//! What the lead leaves was measured on the 50/50 hover (log.csv at every step, HF part as
//! above): U2 0.0083 N m at 18.8 Hz with a third harmonic at 57 Hz (a relay's square wave), of
//! which the STA's λ|σ|^½ sign σ + v carries 0.0075 and the known part (k ż and the gyroscopic
//! feed-forward on the last rotor commands) 0.0009; the roll reference's HF part is 3·10⁻⁵ rad
//! (the position loop does not drive it). The lead's commands swing by 11 rad/s RMS while the
//! rotors swing by 1.6. So it is the STA's limit cycle through the residual actuator F =
//! ω_f³/(s + ω_f)³ and the sampling: the harmonic balance of a relay on F/s puts it where F's
//! phase is −90° less the sample-and-hold's, 3 atan(ω/250) ≈ 80° at 120 rad/s = 19 Hz. Not the
//! discretisation (that is at 500 Hz, below), not the gyroscopic feed-forward, not the
//! references.
//!
//! The lag of F cannot be led away further without passing noise to the rotors (# Why third
//! order), but it is known: behind the lead, a motor that matches the nominal runs at F ω_d, the
//! lead's own filter output y ([`MotorLead::modelled_speeds`]). The predictive law feeds the STA
//! σ* = σ − p with p = ∫ (V_achieved − V_delivered) dt, V_achieved the virtual controls of the
//! mixer's achieved U2..U4 and V_delivered those of eq. (5) applied to y (trapezoid over the
//! step) ([`TorquePredictor`]). As σ̇ = f̄ − V_delivered (eq. 15 with the actuator), σ̇* = f̄ −
//! V_achieved: the STA sees the plant without actuator lag (a Smith predictor, built on the
//! integrator σ̇ = f̄ − V), so the harmonic balance that made the cycle has no solution.
//! p = (1 − F)/s · V_achieved is bounded (its DC gain is 3/ω_f: with the STA holding σ* at 0, σ
//! settles at 0.012 s · V, a roll-rate error of 0.01 rad/s per rad/s² of steady V). The STA, its
//! gains and surfaces are those of eq. (17); the anti-windup and the bumpless preload act on σ*
//! (the preload's old-reference output too). It costs 4 averages, eq. (5) once and 3 integrals
//! per step; no filter of its own.
//!
//! Tried first: the same predictor with its own F filter on the commanded V (12 states) and a
//! washout ε on p: ε = 0, 1, 3 rad/s gave the same hover; ε = 10 and 30 rad/s let the 25/50 case
//! cycle again (0.039°, 0.27°) and failed more campaign runs (25 rad/s campaign: 20 and 25 of
//! 200). The predictor alone, without the lead and with the motor model M(s) in place of F, was
//! worse on every campaign (50: 4 failures, 69 % success; 25: 26 failures) and at 25/50 (0.20°).
//!
//! Measured (hover HF RMS, largest of roll/pitch, of U2/U3, of the rotors; campaign: `supertwist
//! compare scenarios/forest_fire_campaign.toml --laws sta,sta_lead,sta_paper --runs 200`, and
//! `supertwist campaign` on that file with `[controller] attitude_law` and `[vehicle]` and
//! `[controller.nominal]` `motor_natural_freq = 25.0` appended; a failure is a crash or flyaway,
//! success as in compare_runs.csv; with the landing tilt limit of [`crate::Limits`]):
//!
//! | law | 50/50 roll (°), U2/U3 (N m), rotor (rad/s) | 25/25 roll, U2/U3 | 25/50 roll, U2/U3 | campaign 50: failed, success | campaign 25: failed, success |
//! |---|---|---|---|---|---|
//! | paper | 0.29, 0.051, 7.3 | 2.7, 0.10 | — | 0, 70.5 % | 146, 10 % |
//! | actuator_aware | 0.0055, 0.0083, 1.68 | 0.048, 0.020 | 0.028, 0.014 | 0, 72.5 % | 14, 65.5 % |
//! | predictive (default) | 0.0025, 0.0005, 0.003 | 0.0029, 0.0005 | 0.0036, 0.0005 | 0, 81 % | 1, 79 % |
//!
//! Away from the nominal (same hover, roll °, U2/U3 N m, rotor rad/s; actuator_aware →
//! predictive): motors faster than the nominal, 100/50: 0.011, 0.017, 8.9 → 0.0021, 0.0005,
//! 0.003; 50/25: 0.061, 0.033, 10.5 → 0.0025, 0.0005, 0.003; slower, 35/50: 0.0057, 0.0078,
//! 0.91 → 0.0029, 0.0005, 0.003. An ideal actuator, 1000/50, is over-led by both (rotors 39 and
//! 38 rad/s): fly the paper's law there (# Limits). With sensor noise
//! (`scenarios/forest_fire_sensors.toml`) the hover's roll/pitch is set by the estimate's noise
//! (0.13° and 0.135°), U2/U3 0.017 → 0.012 N m, rotors 3.0 → 1.9 rad/s.
//!
//! The predictive law meets every hover target of issue 10 (the 50/50 and 25/25 torques and
//! rotors that no lead met), and the tracking RMSE at 25/25 is 0.005 m. Before the landing tilt
//! limit it failed 2 runs of the 50 rad/s campaign (104 and 110: touchdowns at 1.04 and 1.02 m/s
//! against the 1.00 m/s limit): at 0.2 m a 10 Hz fix stepped the held-fix estimate, the
//! position STA asked for 33° of roll and the vehicle touched down tilted by 24° and sliding at
//! 0.7 m/s, with either law. With the tilt held to 12° while landing (PX4's
//! `MPC_TILTMAX_LND`) both touch down at 0.7 m/s; the default limit is 20°
//! ([`crate::Limits::land_tilt_max_rad`]), which keeps that and holds the landing point in the
//! final descent's wind. The campaign counts move by a few runs under
//! rounding-level changes of a law (the lead stepped in another state basis moved the
//! actuator-aware law's 25 rad/s failures from 8 to 14 and the predictive law's from 2 to 1),
//! so read them as the robust ordering paper ≪ actuator_aware < predictive, not to the run.
//!
//! # Limits
//! A motor much *faster* than the nominal is over-led. Set the nominal to the motors' measured
//! response, or fly [`AttitudeLaw::Paper`] on a vehicle whose motors are not characterised
//! (1000 rad/s motors under the default 50 rad/s nominal: rotor ripple 38 rad/s).
//! ω_f must also stay well below the control rate's Nyquist frequency π/h (3142 rad/s at 1 ms).
//! Measured on the hover with matched plant and nominal (largest rotor HF RMS, predictive
//! against paper): 150 rad/s 0.013 against 1.2; 200: 0.035, 0.96; 300: 0.19, 0.76; 400: 0.80,
//! 0.78; 500: 3.4, 0.82; 700: 12, 0.70; 1000: 43, 0.53. So beyond ω_f h =
//! [`LEAD_MAX_BANDWIDTH_STEP`] (nominal ω_n > 400 rad/s at 1 ms) the lead switches itself off
//! and the lead-using laws fly the paper's law, whose residual cycle is small there (0.002° at
//! 1000 rad/s).
//!
//! A large command step moves the lead's output far beyond the step. Unbounded, that put
//! aggressive manoeuvres against the rotor limits, past the mixer's priority (the clamp after
//! the mixer is not its desaturation), and some random-switching runs flipped over. So the
//! lead's correction, L ω_d − ω_d, is limited to ±[`LEAD_CORRECTION_LIMIT`] (40 rad/s) per
//! rotor, well outside the ±10 rad/s swing of the cycle it removes at ω_n = 50 rad/s. Leading
//! the torques U2..U4 before the mixer instead (so that the mixer's priority acts on the led
//! commands) was tried and is worse.
//!
//! # The default
//! [`AttitudeLaw::Predictive`] is the default: with it the paper's claim of chattering-free
//! control holds with these motors, it is the most robust of the three on both campaigns, and
//! its switches are smoother (the default mission's largest ΔU2 at a switch 0.0047 N m, against
//! 0.010 with the lead alone). It costs 9 % more instructions per update than the paper's law
//! (callgrind, `controller_update::autonomous`: 2,355 against 2,154; the lead alone 2,280).
//! `attitude_law = "actuator_aware"` flies the lead alone; `attitude_law = "paper"` flies eq.
//! (17) as printed, limit cycle included (`supertwist chatter-predict` predicts it).

use crate::{math::valid_dt, params::NominalParams, Real};

/// Ratio r = ω_f/ω_n of the bandwidth of the filter that makes the motor inversion strictly
/// proper to the nominal motor's natural frequency. Documented choice: 5, measured (module docs):
/// 250 rad/s at the default ω_n = 50 rad/s, under a quarter of the 1 kHz control rate's Nyquist
/// frequency (π/h = 3142 rad/s), so the trapezoidal filter's frequency warping stays small.
pub const LEAD_BANDWIDTH_RATIO: Real = 5.0;

/// Largest ω_f · dt (dimensionless) at which the lead runs: beyond it the lead passes the
/// commands through and the predictor stays at zero, so both lead-using laws fly the paper's
/// law. Documented choice: 2, i.e. nominal motors up to ω_n = 400 rad/s at a 1 ms step
/// (module docs, # Limits): matched motors of 300 rad/s hover with 0.19 rad/s of rotor ripple
/// through the lead against 0.76 with the paper's law, 400 rad/s about even (0.80 against
/// 0.78), 500 rad/s worse (3.4 against 0.82), 1000 rad/s far worse (43 against 0.53): ω_f
/// then nears the Nyquist frequency π/dt, where the trapezoidal filter's warping is large.
pub const LEAD_MAX_BANDWIDTH_STEP: Real = 2.0;

/// Largest correction L ω_d − ω_d the lead adds to a rotor-speed command, rad/s. Documented
/// choice (module docs, # Limits): 4× the ±10 rad/s rotor swing of the limit cycle it removes
/// at the default ω_n.
pub const LEAD_CORRECTION_LIMIT: Real = 40.0;

/// Which attitude law the stack runs (`[controller] attitude_law` in a scenario).
///
/// The default is [`AttitudeLaw::Predictive`] (module docs, # The default). It inverts the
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
    /// model ([`MotorLead`], module docs).
    ActuatorAware,
    /// [`AttitudeLaw::ActuatorAware`]'s lead, and the attitude STA fed the σ of an actuator
    /// without the lead's residual lag ([`TorquePredictor`], module docs, # The predictor). The
    /// default.
    #[default]
    Predictive,
}

impl AttitudeLaw {
    /// The default law (the [`Default`]): [`AttitudeLaw::Predictive`].
    pub const DEFAULT: AttitudeLaw = AttitudeLaw::Predictive;

    /// The scenario spelling: `paper`, `actuator_aware` or `predictive`.
    pub const fn name(self) -> &'static str {
        match self {
            AttitudeLaw::Paper => "paper",
            AttitudeLaw::ActuatorAware => "actuator_aware",
            AttitudeLaw::Predictive => "predictive",
        }
    }
}

/// The state of the motor lead: per rotor, F's output y = x₃ and the differences d₁ = x₁ − x₂,
/// d₂ = x₂ − x₃ of the outputs x₁, x₂, x₃ of the three first-order stages ω_f/(s + ω_f) whose
/// cascade is F (rad/s), and the step's coefficients, computed once per (dt, ω_n, ζ).
///
/// Two leads are equal when their states are: the coefficient cache is not compared.
#[derive(Clone, Copy, Debug)]
pub struct MotorLead {
    /// y per rotor, rad/s.
    y: [Real; 4],
    /// d₁ (`diff[0]`) and d₂ (`diff[1]`) per rotor, rad/s.
    diff: [[Real; 4]; 2],
    valid: bool,
    coef: LeadCoefficients,
}

/// The lead's step for one (dt, ω_n, ζ): F as three cascaded stages ẋ₁ = ω_f (u − x₁),
/// ẋ₂ = ω_f (x₁ − x₂), ẋ₃ = ω_f (x₂ − x₃), y = x₃, integrated by the trapezoidal rule with u
/// held over the step:
///
/// ```text
/// x₁⁺ = x₁ + δ₁,  δ₁ = 2c (u − x₁);   x₂⁺ = x₂ + δ₂,  δ₂ = c (2 d₁ + δ₁);
/// x₃⁺ = x₃ + δ₃,  δ₃ = c (2 d₂ + δ₂);   c = (h ω_f/2) / (1 + h ω_f/2),
/// ```
///
/// kept as y⁺ = y + δ₃, d₁⁺ = d₁ + δ₁ − δ₂, d₂⁺ = d₂ + δ₂ − δ₃ with u − x₁ = (u − y) − d₂ − d₁.
/// This is the trapezoidal step of the whole cascade (each stage's implicit equation only
/// involves the one before it), so in exact arithmetic it is the same step as that of F's
/// companion form in (y, ẏ, ÿ), which the first version ran with a 3×3 matrix: the trapezoidal
/// rule commutes with a linear change of state. It takes 15 arithmetic operations per rotor
/// (and 5 for the output), where the matrix step took 21. The output is the motor inverse
/// applied to y: y + (2ζ/ω_n) ẏ + ÿ/ω_n², with ẏ = ω_f d₂ and ÿ = ω_f² (d₁ − d₂), so
/// L u = y + b₁ d₂ + b₂ (d₁ − d₂), b₁ = 2ζ ω_f/ω_n = 2ζr,
/// b₂ = (ω_f/ω_n)² = r². Keeping the differences, not x₁, x₂, x₃, matters in f32: increments
/// below half an ulp of x ≈ 500 rad/s would stall each stage a few 10⁻⁵ rad/s short of the one
/// before it, an offset the output multiplies by r² = 25; the differences settle at 0.
#[derive(Clone, Copy, Debug, PartialEq)]
struct LeadCoefficients {
    /// (dt s, ω_n rad/s, ζ) these were computed for: a valid dt and a usable motor model only;
    /// NaN before the first step.
    key: [Real; 3],
    /// 2c and c of the step (dimensionless).
    gain: [Real; 2],
    /// b₁, b₂ of the output (dimensionless).
    out: [Real; 2],
}

impl LeadCoefficients {
    const UNSET: LeadCoefficients = LeadCoefficients {
        key: [Real::NAN; 3],
        gain: [0.0; 2],
        out: [0.0; 2],
    };

    /// The coefficients for step `h` (s; valid) and the nominal motor ω_n `wn` (rad/s,
    /// positive), damping `zeta`.
    fn new(h: Real, wn: Real, zeta: Real) -> Self {
        let wf = LEAD_BANDWIDTH_RATIO * wn;
        let half = 0.5 * h * wf;
        let c = half / (1.0 + half);
        LeadCoefficients {
            key: [h, wn, zeta],
            gain: [2.0 * c, c],
            out: Self::output(zeta),
        }
    }

    /// b₁, b₂ of the output for damping `zeta`: with ω_f = r ω_n they depend on neither h
    /// nor ω_n.
    fn output(zeta: Real) -> [Real; 2] {
        let r = LEAD_BANDWIDTH_RATIO;
        [2.0 * zeta * r, r * r]
    }
}

impl PartialEq for MotorLead {
    fn eq(&self, other: &Self) -> bool {
        self.y == other.y && self.diff == other.diff && self.valid == other.valid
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
        diff: [[0.0; 4]; 2],
        valid: false,
        coef: LeadCoefficients::UNSET,
    };

    /// The filter's outputs y = F ω_d (rad/s): the rotor speeds that a motor matching the
    /// nominal model reaches behind the lead (before the lead's limits); `None` before the first
    /// step and after a restart.
    #[inline]
    pub fn modelled_speeds(&self) -> Option<[Real; 4]> {
        if self.valid {
            Some(self.y)
        } else {
            None
        }
    }

    /// Forgets the state: the next step starts at its command.
    pub fn reset(&mut self) {
        self.y = [0.0; 4];
        self.diff = [[0.0; 4]; 2];
        self.valid = false;
    }

    /// One step: the rotor-speed commands (rad/s) to send for the mixer's `desired` (rad/s),
    /// `dt` s after the previous step, within [ω_min, ω_max] of `p`. A `dt` that is not
    /// positive and finite advances nothing; non-finite commands or a non-positive nominal ω_n
    /// restart the lead at `desired`.
    #[inline(always)]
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

    /// L applied to `desired` (the step of [`Self::step`] before its clamps), told whether
    /// `desired` is finite.
    #[inline(always)]
    fn lead(&mut self, p: &NominalParams, desired: [Real; 4], finite: bool, dt: Real) -> [Real; 4] {
        let key = &self.coef.key;
        // The usual step: a running lead, finite commands, the dt and motor of the cache (which
        // holds only a valid dt and a usable motor; NaN compares unequal).
        let cached = key[0] == dt && key[1] == p.motor_natural_freq && key[2] == p.motor_damping;
        if finite && self.valid && cached {
            self.advance(&desired);
            return self.output(self.coef.out);
        }
        self.lead_uncached(p, desired, finite, dt)
    }

    /// [`Self::lead`] when the cache does not apply: a (re)start, a new dt or motor, a bad dt.
    #[cold]
    #[inline(never)]
    fn lead_uncached(
        &mut self,
        p: &NominalParams,
        desired: [Real; 4],
        finite: bool,
        dt: Real,
    ) -> [Real; 4] {
        let wn = p.motor_natural_freq;
        let zeta = p.motor_damping;
        // A motor too fast for the step (ω_f dt beyond LEAD_MAX_BANDWIDTH_STEP): no lead.
        let too_fast = valid_dt(dt) && LEAD_BANDWIDTH_RATIO * wn * dt > LEAD_MAX_BANDWIDTH_STEP;
        let usable = finite && wn.is_finite() && wn > 0.0 && zeta.is_finite() && !too_fast;
        if !usable || !self.valid {
            self.y = desired;
            self.diff = [[0.0; 4]; 2];
            self.valid = usable;
            return desired;
        }
        if valid_dt(dt) {
            self.coef = LeadCoefficients::new(dt, wn, zeta);
            self.advance(&desired);
            self.output(self.coef.out)
        } else {
            // No step; the output of this motor from the state.
            self.output(LeadCoefficients::output(zeta))
        }
    }

    /// The trapezoidal step of the three stages with the cached gains ([`LeadCoefficients`]).
    #[inline(always)]
    fn advance(&mut self, u: &[Real; 4]) {
        let [k1, c] = self.coef.gain;
        let [d1, d2] = &mut self.diff;
        for i in 0..4 {
            let e1 = k1 * ((u[i] - self.y[i]) - d2[i] - d1[i]);
            let e2 = c * (2.0 * d1[i] + e1);
            let e3 = c * (2.0 * d2[i] + e2);
            d1[i] += e1 - e2;
            d2[i] += e2 - e3;
            self.y[i] += e3;
        }
    }

    /// L ω_d from the state at the end of the step, with the output coefficients b₁, b₂.
    #[inline(always)]
    fn output(&self, [b1, b2]: [Real; 2]) -> [Real; 4] {
        let [d1, d2] = &self.diff;
        core::array::from_fn(|i| self.y[i] + b1 * d2[i] + b2 * (d1[i] - d2[i]))
    }
}

/// The predictor of [`AttitudeLaw::Predictive`] (module docs, # The predictor): per attitude
/// channel, p = ∫ (V_achieved − V_delivered) dt (rad/s), the integral of the virtual control the
/// mixer achieved (rad/s²) less the one that the nominal model's rotor speeds behind the lead,
/// [`MotorLead::modelled_speeds`], deliver. The STA is fed σ − p: the σ it would have with an
/// actuator without lag. p stays bounded: V_achieved − V_delivered is the input of the filter
/// (1 − F), and (1 − F)/s is proper and stable (its DC gain is 3/ω_f).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct TorquePredictor {
    p: [Real; 3],
}

impl TorquePredictor {
    /// At rest: no correction.
    pub const NEW: TorquePredictor = TorquePredictor { p: [0.0; 3] };

    /// Forgets the state: no correction.
    pub fn reset(&mut self) {
        self.p = [0.0; 3];
    }

    /// The corrections p (rad/s) to subtract from the roll, pitch and yaw σ.
    #[inline]
    pub fn correction(&self) -> [Real; 3] {
        self.p
    }

    /// Advances p by `dt` · `undelivered`: the virtual controls of roll, pitch, yaw (rad/s²)
    /// that the mixer achieved less those the modelled rotor speeds deliver, averaged over the
    /// step. A `dt` that is not positive and finite advances nothing; a non-finite value
    /// restarts its channel at 0.
    #[inline]
    pub fn integrate(&mut self, undelivered: [Real; 3], dt: Real) {
        if !valid_dt(dt) {
            return;
        }
        for (p, d) in self.p.iter_mut().zip(&undelivered) {
            let step = dt * d;
            *p = if step.is_finite() { *p + step } else { 0.0 };
        }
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

    /// The first version's step: F in companion form x = (y, ẏ, ÿ), x⁺ = Q x + R u with the
    /// trapezoidal Q, R of its 3×3 matrix, and L u = y + (2ζ/ω_n) ẏ + ÿ/ω_n².
    fn companion_lead(p: &NominalParams, x: &mut [Real; 3], u: Real, h: Real) -> Real {
        use nalgebra::{Matrix3, Vector3};
        let (wn, zeta) = (p.motor_natural_freq, p.motor_damping);
        let wf = LEAD_BANDWIDTH_RATIO * wn;
        let a = Matrix3::new(
            0.0,
            1.0,
            0.0,
            0.0,
            0.0,
            1.0,
            -wf * wf * wf,
            -3.0 * wf * wf,
            -3.0 * wf,
        );
        let b = Vector3::new(0.0, 0.0, wf * wf * wf);
        let i = Matrix3::identity();
        let pinv = (i - a * (0.5 * h)).try_inverse().expect("invertible");
        let next = pinv * ((i + a * (0.5 * h)) * Vector3::from(*x) + b * (h * u));
        *x = [next[0], next[1], next[2]];
        x[0] + 2.0 * zeta / wn * x[1] + x[2] / (wn * wn)
    }

    #[test]
    fn the_cascade_step_is_the_companion_forms_trapezoidal_step() {
        // GIVEN the lead and the companion-form trapezoid of the same F, started at rest at
        // 500 rad/s WHEN both follow the same varied commands (inside the correction limit)
        // THEN the outputs and modelled speeds agree to rounding, at 1 ms and at a coarse 6 ms
        // (ω_f dt = 1.5, within LEAD_MAX_BANDWIDTH_STEP).
        let p = NominalParams::default();
        for h in [0.001, 0.006] {
            let mut lead = MotorLead::NEW;
            lead.step(&p, [500.0; 4], h);
            let mut x = [500.0, 0.0, 0.0];
            let mut worst: Real = 0.0;
            for k in 0..3000 {
                let t = k as Real * h;
                let u = 500.0
                    + 3.0 * crate::math::sin(7.0 * t)
                    + if k % 400 < 200 { 1.0 } else { -1.0 };
                let led = lead.step(&p, [u; 4], h)[0];
                let want = companion_lead(&p, &mut x, u, h);
                worst = worst.max((led - want).abs());
                let y = lead.modelled_speeds().expect("running")[0];
                worst = worst.max((y - x[0]).abs());
            }
            let tol = if cfg!(feature = "f32") { 5e-3 } else { 1e-9 };
            assert!(worst < tol, "h = {h}: worst difference {worst} rad/s");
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

    #[test]
    fn the_predictor_integrates_what_is_not_delivered_and_stays_bounded_behind_the_lead() {
        // GIVEN a rotor-speed step through the lead WHEN the predictor integrates the command
        // less the modelled speed THEN it ends at the lag's area, 3/ω_f per unit of step (the DC
        // gain of (1 − F)/s), and a bad step restarts it.
        let p = NominalParams::default();
        let dt = 0.001;
        let mut lead = MotorLead::NEW;
        let mut pred = TorquePredictor::NEW;
        lead.step(&p, [500.0; 4], dt);
        for _ in 0..2000 {
            let y0 = lead.modelled_speeds().expect("started")[0];
            lead.step(&p, [501.0; 4], dt);
            let y1 = lead.modelled_speeds().expect("started")[0];
            let d = 501.0 - 0.5 * (y0 + y1);
            pred.integrate([d, -d, 0.0], dt);
        }
        let area = 3.0 / (LEAD_BANDWIDTH_RATIO * p.motor_natural_freq);
        let c = pred.correction();
        assert!(
            (c[0] - area).abs() < 1e-3 * area,
            "p = {} against {area}",
            c[0]
        );
        assert!((c[1] + area).abs() < 1e-3 * area);
        assert_eq!(c[2], 0.0);
        pred.integrate([Real::NAN, 1.0, 1.0], Real::NAN);
        assert_eq!(pred.correction(), c, "no step for a bad dt");
        pred.integrate([Real::NAN, 0.0, 0.0], dt);
        assert_eq!(pred.correction()[0], 0.0);
        pred.reset();
        assert_eq!(pred, TorquePredictor::NEW);
    }
}
