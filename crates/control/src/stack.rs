//! The one shared controller stack that executes any [`Setpoint`]: PX4's `PositionControl` +
//! attitude control + allocator, for the paper's laws.
//!
//! One [`ControlStack::update`] runs, in this order:
//! 1. **Vertical**: manual thrust eq. (18) ([`laws::thrust`]) for [`VerticalSetpoint::Thrust`], or
//!    the altitude sigmoid STA eq. (19)–(22) ([`laws::altitude`]) for
//!    [`VerticalSetpoint::Altitude`]. Gives U1.
//! 2. **Horizontal**: for [`HorizontalSetpoint::Position`], the x/y sigmoid STA eq. (23)–(29)
//!    ([`laws::position`]) gives V1, V3, then U_xd, U_yd with this step's U1, then the desired
//!    roll and pitch by the exact inversion of eq. (28). For [`HorizontalSetpoint::Attitude`] the
//!    roll and pitch references are taken as given (clamped to the tilt limit).
//! 3. **Attitude** (always): the sign STA eq. (9)–(17) ([`laws::attitude`]) gives U2, U3, U4.
//! 4. **Mixer** ([`crate::mixer`]): rotor speeds, achieved U, per-channel saturation.
//! 5. **Motor lead** ([`crate::motor_lead`]), with [`AttitudeLaw::ActuatorAware`] and
//!    [`AttitudeLaw::Predictive`]: the rotor-speed commands go through the inversion of the
//!    nominal motor model. With [`AttitudeLaw::Predictive`] the σ predictor then integrates the
//!    torque the modelled rotor speeds have not delivered ([`crate::motor_lead::TorquePredictor`]);
//!    step 3 of the next update feeds the attitude STA σ − p (also what `sigma` reports).
//! 6. **STA integrals** advance one explicit-Euler step, conditioned on this step's saturation:
//!    U1 → z (or the law's own thrust bound), U2/U3/U4 → φ/θ/ψ, the tilt limit and the thrust
//!    floor → x/y. So there is no one-step delay between saturation and anti-windup.
//!
//! # Channels that are not active
//! x/y in attitude setpoints and z in thrust setpoints are **reset** (integral 0, σ reported 0)
//! every step they are inactive: an integral that is not in the loop has no meaning to keep.
//! On re-entry, [`ControlStack::preload_for_continuity`] sets them from the previous output.
//!
//! # Attitude reference derivatives
//! - Stick angles ([`HorizontalSetpoint::Attitude`]): φ̇_r = θ̇_r = 0, φ̈_r = θ̈_r = 0. The pilot's
//!   stick is a step-like input; differentiating it would put a torque spike on every stick move
//!   (PX4 likewise feeds no attitude-setpoint rate in Stabilized). The surface slope k shapes the
//!   response: on the sliding surface φ̇ = k(φ_r − φ). (After a switch from a position
//!   setpoint, the position loop's reference rate decays to zero through its filter, in about
//!   60 ms, rather than stepping to zero.)
//! - Position-loop angles ([`HorizontalSetpoint::Position`]): φ̇_r, θ̇_r are a backward difference,
//!   low-pass filtered with time constant [`REF_RATE_FILTER_TAU_S`], of the roll and pitch that
//!   the *reference* acceleration alone requires (the inversion of eq. (28) applied to ẍ_r, ÿ_r
//!   and g + z̈_r); φ̈_r = θ̈_r = 0. The feedback part of φ_d, θ_d is deliberately not
//!   differentiated: it contains λ|σ|^½, whose derivative is unbounded at σ = 0, and its rate
//!   depends on the vehicle's own attitude through ẍ. Differentiating it closed a high-gain loop
//!   that went unstable on the forest-fire mission (a growing 5 Hz pitch oscillation at 59 s,
//!   pinned by the sim crate's acceptance tests). What is not fed forward is left to the STA.
//! - Yaw: ψ̇_r and ψ̈_r come from the setpoint.
//!
//! # The PID law
//! With `law = "pid"` ([`crate::ControlLaw::Pid`]) the stack runs [`crate::pid::PidStack`] in place
//! of steps 1–3, 5 and 6 on the same setpoint, with the same mixer (step 4), and its
//! [`ControlStack::preload_for_continuity`] preloads the PID's integrators instead. The STA
//! states are then left at rest. [`StackOutput`] has the same fields for both laws; the PID
//! fills σ, the integrals, the known parts and the virtual controls with its analogues
//! ([`crate::pid`], # Telemetry).
//!
//! # dt
//! A `dt` that is not positive and finite runs the laws but advances no integral or filter.
//!
//! # Configuration
//! The gains, the mixer and the tilt limit's sine are pushed in by [`ControlStack::configure`]
//! when the configuration changes (PX4's pattern), not recomputed at every update. The
//! configuration passed to [`ControlStack::update`] supplies the nominal parameters and limits
//! the laws read; it must be the one last given to `configure`.

use crate::{
    estimate::Estimate,
    laws::{self, altitude, attitude, position, thrust},
    math::{valid_dt, Trig},
    mixer::Mixer,
    motor_lead::{AttitudeLaw, MotorLead, TorquePredictor},
    params::{ControlLaw, ControllerConfig, Gains},
    pid::PidStack,
    setpoint::{HorizontalSetpoint, Setpoint, VerticalSetpoint},
    sta::{Saturation, SuperTwisting, Switching},
    Real, Vec3,
};

/// Channel indices of the stack's arrays ([x, y, z, φ, θ, ψ], the paper's i = 1, 3, …, 11).
pub mod channel {
    /// x (east).
    pub const X: usize = 0;
    /// y (north).
    pub const Y: usize = 1;
    /// z (up).
    pub const Z: usize = 2;
    /// Roll φ.
    pub const ROLL: usize = 3;
    /// Pitch θ.
    pub const PITCH: usize = 4;
    /// Yaw ψ.
    pub const YAW: usize = 5;
}
use channel::{PITCH, ROLL, X, Y, YAW, Z};

/// Time constant of the low-pass filter on the finite-difference rate of the position loop's
/// roll/pitch references, s. Documented choice: 20 ms, about a fifth of the attitude error time
/// constant 1/k = 0.1 s, so that the feed-forward lags little and 1 kHz noise is attenuated.
pub const REF_RATE_FILTER_TAU_S: Real = 0.02;

/// Time constant over which the bumpless preload's share of the old law's own step change is
/// faded out of the attitude integrals after a switch, s ([`ControlStack::preload_for_continuity`]).
pub const TRANSFER_FADE_S: Real = 0.05;

/// What one stack update produced.
///
/// Under `law = "pid"`, `sigma`, `sta_integral`, `known` and `virtual_control` hold the PID's
/// analogues in the same units: velocity and body-rate errors, velocity and rate integrators,
/// feed-forwards, and the acceleration and angular-acceleration commands ([`crate::pid`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StackOutput {
    /// Rotor-speed commands ω_1..ω_4, rad/s, within [ω_min, ω_max].
    pub rotor_speed_cmd: [Real; 4],
    /// U1..U4 commanded by the laws (N, N m, N m, N m), before the mixer. U1 is already bounded
    /// to [0, 4 b ω_max²].
    pub u_cmd: [Real; 4],
    /// U1..U4 achieved by the rotor commands after mixer saturation.
    pub u_mixed: [Real; 4],
    /// The mixer saturated a channel this step.
    pub saturated: bool,
    /// σ_i of [x, y, z, φ, θ, ψ] (m/s, rad/s); 0 for channels not active this step. With
    /// [`AttitudeLaw::Predictive`], φ, θ, ψ hold the predicted σ − p that their STA is fed.
    pub sigma: [Real; 6],
    /// STA integral states v_i after this step's update (m/s² for x, y, z; rad/s² for φ, θ, ψ).
    pub sta_integral: [Real; 6],
    /// Known parts f̂_i of [x, y, z, φ, θ, ψ] applied as feed-forward (m/s², rad/s²); 0 for
    /// channels not active this step.
    pub known: [Real; 6],
    /// Virtual controls V_i = STA_i(σ_i) + f̂_i of [x, y, z, φ, θ, ψ] (m/s², rad/s²), before the
    /// input maps; 0 for channels not active this step.
    pub virtual_control: [Real; 6],
    /// Attitude references (φ_r, θ_r, ψ_r) fed to the attitude STA this step, rad.
    pub euler_ref: Vec3,
}

impl StackOutput {
    /// All zeros: what [`ControlStack::last`] returns before the first update.
    pub const ZERO: StackOutput = StackOutput {
        rotor_speed_cmd: [0.0; 4],
        u_cmd: [0.0; 4],
        u_mixed: [0.0; 4],
        saturated: false,
        sigma: [0.0; 6],
        sta_integral: [0.0; 6],
        known: [0.0; 6],
        virtual_control: [0.0; 6],
        euler_ref: Vec3::new(0.0, 0.0, 0.0),
    };
}

impl Default for StackOutput {
    fn default() -> Self {
        Self::ZERO
    }
}

/// Filtered finite-difference rate of the roll/pitch references.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
struct RefRate {
    prev: [Real; 2],
    rate: [Real; 2],
    valid: bool,
}

impl RefRate {
    /// One step of a position setpoint with feed-forward attitude `refs` (rad). The first step
    /// after a reset or an attitude setpoint differences nothing: it takes `refs` as the
    /// previous value and carries the rate on.
    fn step(&self, refs: [Real; 2], dt: Real) -> RefRate {
        if !self.valid {
            return RefRate {
                prev: refs,
                rate: self.rate,
                valid: true,
            };
        }
        if !valid_dt(dt) {
            return *self;
        }
        let a = dt / (REF_RATE_FILTER_TAU_S + dt);
        let rate = core::array::from_fn(|i| {
            self.rate[i] + a * ((refs[i] - self.prev[i]) / dt - self.rate[i])
        });
        RefRate {
            prev: refs,
            rate,
            valid: true,
        }
    }

    /// One step of an attitude setpoint: no feed-forward attitude to difference, and the rate
    /// decays through the filter as if its input were constant (to 5 % in 3τ = 60 ms).
    fn decay(&self, dt: Real) -> RefRate {
        let a = if valid_dt(dt) {
            dt / (REF_RATE_FILTER_TAU_S + dt)
        } else {
            0.0
        };
        RefRate {
            prev: self.prev,
            rate: self.rate.map(|r| r * (1.0 - a)),
            valid: false,
        }
    }
}

/// Everything the laws compute for one step, before the mixer and without changing any state.
#[derive(Clone, Copy, Debug, Default)]
struct Eval {
    sigma: [Real; 6],
    switch_value: [Real; 6],
    known: [Real; 6],
    v: [Real; 6],
    active: [bool; 6],
    u_cmd: [Real; 4],
    euler_ref: Vec3,
    ref_rate: RefRate,
    att_refs: attitude::AttitudeRefs,
    law_saturation: [Saturation; 6],
}

/// The shared controller stack: six STA states, the reference-rate filter, the last rotor
/// commands (for the gyroscopic feed-forward) and the last output; and what
/// [`ControlStack::configure`] derived from the configuration (gains, mixer, tilt limit).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ControlStack {
    sta: [SuperTwisting; 6],
    mixer: Mixer,
    tilt: position::TiltLimit,
    /// The tilt limit of a landing descent ([`Setpoint::landing`]).
    land_tilt: position::TiltLimit,
    ref_rate: RefRate,
    last_dt: Real,
    last: StackOutput,
    last_saturation: [Saturation; 6],
    lead: MotorLead,
    pred: TorquePredictor,
    pid: PidStack,
    /// The attitude references of the last STA update (None after a reset or a PID update):
    /// what the old setpoint asks of the attitude law, for the bumpless preload.
    last_att_refs: Option<attitude::AttitudeRefs>,
    /// The part of the roll, pitch and yaw integrals that the last preload put in for the old
    /// law's own step change (rad/s²), faded out over [`TRANSFER_FADE_S`].
    transfer: [Real; 3],
}

impl Default for ControlStack {
    fn default() -> Self {
        Self::new()
    }
}

impl ControlStack {
    /// A stack at rest configured with [`ControllerConfig::default`]: zero integrals, empty
    /// filters, [`StackOutput::ZERO`] as last output. Use [`Self::configure`] for another
    /// configuration.
    pub fn new() -> Self {
        let cfg = ControllerConfig::default();
        let g = &cfg.gains;
        Self {
            sta: core::array::from_fn(|i| {
                SuperTwisting::new(
                    g.lambda[i],
                    g.alpha[i],
                    g.integral_limit[i],
                    switching(g, i),
                )
            }),
            mixer: Mixer::new(&cfg.vehicle),
            tilt: position::TiltLimit::of(&cfg.limits),
            land_tilt: position::TiltLimit::landing(&cfg.limits),
            ref_rate: RefRate::default(),
            last_dt: 0.0,
            last: StackOutput::ZERO,
            last_saturation: [Saturation::None; 6],
            lead: MotorLead::NEW,
            pred: TorquePredictor::NEW,
            pid: PidStack::default(),
            last_att_refs: None,
            transfer: [0.0; 3],
        }
    }

    /// A stack at rest that [`Self::configure`] has not configured yet: every gain zero, the
    /// mixer of [`crate::NominalParams::DEFAULT`], no tilt. A `const`, so that a controller can be
    /// built in a `static`; configure it before its first update.
    pub const UNCONFIGURED: ControlStack = ControlStack {
        sta: [SuperTwisting::new(0.0, 0.0, 0.0, Switching::Sign); 6],
        mixer: Mixer::new(&crate::NominalParams::DEFAULT),
        tilt: position::TiltLimit::NONE,
        land_tilt: position::TiltLimit::NONE,
        ref_rate: RefRate {
            prev: [0.0; 2],
            rate: [0.0; 2],
            valid: false,
        },
        last_dt: 0.0,
        last: StackOutput::ZERO,
        last_saturation: [Saturation::None; 6],
        lead: MotorLead::NEW,
        pred: TorquePredictor::NEW,
        pid: PidStack::UNCONFIGURED,
        last_att_refs: None,
        transfer: [0.0; 3],
    };

    /// Zeroes the integrals and filters; the last output becomes [`StackOutput::ZERO`] (no rotor
    /// speeds, so no gyroscopic feed-forward).
    pub fn reset(&mut self) {
        for s in &mut self.sta {
            s.reset();
        }
        self.ref_rate = RefRate::default();
        self.last_dt = 0.0;
        self.last = StackOutput::ZERO;
        self.last_saturation = [Saturation::None; 6];
        self.lead.reset();
        self.pred.reset();
        self.pid.reset();
        self.last_att_refs = None;
        self.transfer = [0.0; 3];
    }

    /// Pushes the configuration in: the STA gains, the mixer of the nominal parameters and the
    /// tilt limit. Call it when the configuration changes; the integral states are kept.
    pub fn configure(&mut self, cfg: &ControllerConfig) {
        let g = &cfg.gains;
        for (i, s) in self.sta.iter_mut().enumerate() {
            s.lambda = g.lambda[i];
            s.alpha = g.alpha[i];
            s.integral_limit = g.integral_limit[i];
            s.switching = switching(g, i);
        }
        self.mixer = Mixer::new(&cfg.vehicle);
        self.tilt = position::TiltLimit::of(&cfg.limits);
        self.land_tilt = position::TiltLimit::landing(&cfg.limits);
        self.pid.configure(cfg);
    }

    /// The output of the last [`Self::update`].
    pub fn last(&self) -> &StackOutput {
        &self.last
    }

    /// Per-channel saturation [x, y, z, φ, θ, ψ] seen by the STA anti-windup at the last update.
    pub fn last_saturation(&self) -> [Saturation; 6] {
        self.last_saturation
    }

    /// The PID law's state (integrators, torque scale), used with `law = "pid"`.
    pub fn pid(&self) -> &PidStack {
        &self.pid
    }

    /// The STA of `channel` (see [`channel`]), e.g. to read its gains. Panics if `channel ≥ 6`.
    pub fn sta(&self, channel: usize) -> &SuperTwisting {
        &self.sta[channel]
    }

    /// One control step: executes `sp` on estimate `est` with configuration `cfg` (the one last
    /// given to [`Self::configure`]), `dt` s after the previous step. Returns the step's output,
    /// kept as [`Self::last`].
    pub fn update(
        &mut self,
        cfg: &ControllerConfig,
        est: &Estimate,
        sp: &Setpoint,
        dt: Real,
    ) -> &StackOutput {
        if cfg.law == ControlLaw::Pid {
            self.last = self.pid.update(cfg, &self.mixer, est, sp, dt);
            self.last_att_refs = None;
            self.transfer = [0.0; 3];
            if valid_dt(dt) {
                self.last_dt = dt;
            }
            return &self.last;
        }
        let e = self.evaluate(cfg, est, sp, dt);
        let mix = self.mixer.mix(e.u_cmd);
        let rotor_speed_cmd = match cfg.attitude_law {
            AttitudeLaw::Paper => {
                self.lead.reset();
                self.pred.reset();
                mix.rotor_speed
            }
            AttitudeLaw::ActuatorAware => {
                self.pred.reset();
                self.lead.step(&cfg.vehicle, mix.rotor_speed, dt)
            }
            AttitudeLaw::Predictive => {
                let before = self.lead.modelled_speeds();
                let cmd = self.lead.step(&cfg.vehicle, mix.rotor_speed, dt);
                match (before, self.lead.modelled_speeds()) {
                    (Some(y0), Some(y1)) => {
                        // The torques of the modelled rotor speeds over the step (trapezoid),
                        // against the ones the mixer achieved.
                        let y: [Real; 4] = core::array::from_fn(|i| 0.5 * (y0[i] + y1[i]));
                        let u = self.mixer.forward(&y);
                        let du = [mix.u[1] - u[1], mix.u[2] - u[2], mix.u[3] - u[3]];
                        let dv = attitude::virtual_controls(&cfg.vehicle, du);
                        self.pred.integrate(dv, dt);
                    }
                    _ => self.pred.reset(),
                }
                cmd
            }
        };

        let sat = [
            e.law_saturation[X],
            e.law_saturation[Y],
            e.law_saturation[Z].or(mix.saturation[0]),
            mix.saturation[1],
            mix.saturation[2],
            mix.saturation[3],
        ];
        for (i, sta) in self.sta.iter_mut().enumerate() {
            if e.active[i] {
                sta.integrate_with(e.switch_value[i], dt, sat[i]);
            } else {
                sta.reset();
            }
        }
        if valid_dt(dt) {
            // Nothing to fade (the usual case, long after a switch): the integrals stay as the
            // step left them.
            if self.transfer != [0.0; 3] {
                let a = dt / (TRANSFER_FADE_S + dt);
                for (j, i) in [ROLL, PITCH, YAW].into_iter().enumerate() {
                    let d = self.transfer[j] * a;
                    let v = self.sta[i].integral() - d;
                    self.sta[i].preload(v);
                    self.transfer[j] -= d;
                }
            }
            self.last_dt = dt;
        }
        self.ref_rate = e.ref_rate;
        self.last_att_refs = Some(e.att_refs);
        self.last_saturation = sat;
        self.last = StackOutput {
            rotor_speed_cmd,
            u_cmd: e.u_cmd,
            u_mixed: mix.u,
            saturated: mix.saturated(),
            sigma: e.sigma,
            sta_integral: core::array::from_fn(|i| self.sta[i].integral()),
            known: e.known,
            virtual_control: e.v,
            euler_ref: e.euler_ref,
        };
        &self.last
    }

    /// Bumpless transfer: called at a mode switch with the new mode's first setpoint, BEFORE
    /// [`Self::update`]. Preloads the STA integral states (within their limits) so that the
    /// U1..U4 that `update` gives for this setpoint and estimate equal `last().u_cmd`:
    /// - z (altitude setpoint): v5 such that U1 is unchanged;
    /// - x/y (position setpoint): v1, v3 such that the roll/pitch references the position law
    ///   produces equal the previous `euler_ref` (within the tilt limit);
    /// - φ, θ, ψ: v7, v9, v11 such that U2..U4 are unchanged. The share of that which is the old
    ///   law's own change over the step (what its references give on this estimate, against
    ///   the previous step's output) is faded out of the integrals over [`TRANSFER_FADE_S`]
    ///   after the switch, so that estimate noise does not accumulate in them over switches.
    ///
    /// Equality is exact (to rounding) when no integral bound or tilt limit is hit and `update`
    /// is given the same `dt` as the previous step; the first integration step then moves U by
    /// O(α·dt). Channels inactive in `sp` are reset. For a thrust setpoint U1 is fixed by Th_r;
    /// use [`Self::thrust_ref_for_continuity`] to choose it.
    ///
    /// The preload puts into the integral whatever the new setpoint's σ and feed-forward do not
    /// explain. It is meant for setpoints that start consistent with the current motion: a hold
    /// captured at the current position **and velocity** (then braking along a smooth
    /// reference), as PX4 and ArduPilot capture them. A hold at rest captured while moving has
    /// σ ≠ 0 at entry; the preload then (a) is cut at `integral_limit`, leaving a jump, and
    /// (b) leaves a transient in the integral that the STA unwinds at rate ≤ α (slow for z,
    /// α = 1 m/s³).
    pub fn preload_for_continuity(
        &mut self,
        cfg: &ControllerConfig,
        est: &Estimate,
        sp: &Setpoint,
    ) {
        if cfg.law == ControlLaw::Pid {
            self.pid.preload(cfg, est, sp, &self.last, self.last_dt);
            return;
        }
        let (p, lim, g) = (&cfg.vehicle, &cfg.limits, &cfg.gains);
        let dt = self.last_dt;
        let target = self.last.u_cmd;
        let prev_ref = self.last.euler_ref;
        // The feed-forward attitude is not differenced across the switch: the new setpoint's
        // reference acceleration may differ from the old one's (a hold has none), and the step
        // between them, through the 20 ms rate filter, was a roll/pitch rate impulse of up to
        // 0.5 rad/s (a 0.01 rad step) that the attitude preload then absorbed into the
        // integrals, as a bump to unwind at α. The position law's own integrals take up the
        // step (the x/y preload below), so the reference attitude is continuous; its rate
        // carries on from the filter's.
        if self.ref_rate.valid {
            self.ref_rate.prev = self.feed_forward_attitude(p, sp, &Trig::of(&est.euler));
        }

        match sp.vertical {
            VerticalSetpoint::Thrust { .. } => self.sta[Z].reset(),
            VerticalSetpoint::Altitude(r) => {
                let s = altitude::surface(p, g.k[Z], est, &r);
                let v5 = altitude::v5_for_thrust(p, lim, est, target[0]);
                self.sta[Z].preload_for_output(s.sigma, v5 - s.known);
            }
        }

        match sp.horizontal {
            HorizontalSetpoint::Attitude { .. } => {
                self.sta[X].reset();
                self.sta[Y].reset();
            }
            HorizontalSetpoint::Position { x, y } => {
                let u1 = self.evaluate(cfg, est, sp, dt).u_cmd[0];
                let v = position::accel_for_attitude(p, prev_ref.x, prev_ref.y, est.euler.z, u1);
                let s = position::surfaces(p, [g.k[X], g.k[Y]], est, &x, &y);
                self.sta[X].preload_for_output(s[0].sigma, v[0] - s[0].known);
                self.sta[Y].preload_for_output(s[1].sigma, v[1] - s[1].known);
            }
        }

        // U2..U4 are kept exactly, as U1. But part of what that puts into the integrals is the
        // old law's own change over this step, U(previous step) − U(old references, this
        // estimate), which is not the switch's: on a noisy estimate σ chatters about 0, and the
        // flip of λ|σ|^½ sign(σ) alone is up to 2λ|σ|^½ (4 rad/s² at |σ| = 0.02 rad/s); the
        // gyroscopic feed-forward, on the last rotor commands, moved by up to 20 rad/s² in one
        // step. Kept in the integral, where it unwinds only at α (5 rad/s³), it added up over
        // random switching on the navigation filter (roll integral up to 34 rad/s² in
        // `theorem3_sensors.toml`, 42 with an earlier filter). That part is faded
        // out of the integrals over TRANSFER_FADE_S after the switch (`transfer`); the switch's
        // own part, the references' change, stays. After a reset or a PID step there are no
        // old references, and nothing to fade.
        let e = self.evaluate(cfg, est, sp, dt);
        let exact = attitude::virtual_controls(p, [target[1], target[2], target[3]]);
        let old_now = self.last_att_refs.map(|refs| {
            let old = self.attitude_surfaces(cfg, est, &refs);
            let out = |j: usize, i: usize| self.sta[i].output(old[j].sigma) + old[j].known;
            [out(0, ROLL), out(1, PITCH), out(2, YAW)]
        });
        for (j, i) in [ROLL, PITCH, YAW].into_iter().enumerate() {
            self.sta[i].preload_for_output(e.sigma[i], exact[j] - e.known[i]);
            self.transfer[j] = old_now.map_or(0.0, |o| exact[j] - o[j]);
        }
    }

    /// The throttle reference Th_r (N) for which a [`VerticalSetpoint::Thrust`] setpoint gives
    /// the last commanded U1 in state `est` (inverse of eq. 18): for a bumpless switch into
    /// manual thrust.
    pub fn thrust_ref_for_continuity(&self, cfg: &ControllerConfig, est: &Estimate) -> Real {
        thrust::throttle_ref_for_thrust(&cfg.vehicle, &cfg.limits, est, self.last.u_cmd[0])
    }

    fn evaluate(&self, cfg: &ControllerConfig, est: &Estimate, sp: &Setpoint, dt: Real) -> Eval {
        let (p, lim, g) = (&cfg.vehicle, &cfg.limits, &cfg.gains);
        let mut e = Eval::default();
        // Sines and cosines of the estimated attitude, once for every law.
        let trig = Trig::of(&est.euler);
        let tilt_cos = trig.cf * trig.ct;

        // 1. Vertical.
        let u1 = match sp.vertical {
            VerticalSetpoint::Thrust { th_r } => {
                thrust::manual_thrust_at_tilt(p, lim, est, tilt_cos, th_r).u1
            }
            VerticalSetpoint::Altitude(r) => {
                let s = altitude::surface(p, g.k[Z], est, &r);
                e.switch_value[Z] = self.sta[Z].switching_value(s.sigma);
                let v5 = self.sta[Z].output_with(s.sigma, e.switch_value[Z]) + s.known;
                let cmd = altitude::thrust_at_tilt(p, lim, tilt_cos, v5);
                e.sigma[Z] = s.sigma;
                e.known[Z] = s.known;
                e.v[Z] = v5;
                e.active[Z] = true;
                e.law_saturation[Z] = cmd.saturation;
                cmd.u1
            }
        };

        // 2. Horizontal.
        let tilt_limit = self.tilt.limit;
        let (roll_ref, pitch_ref, rate) = match sp.horizontal {
            HorizontalSetpoint::Attitude { roll, pitch } => {
                let r = laws::clamp(finite_or_zero(roll), -tilt_limit, tilt_limit);
                let q = laws::clamp(finite_or_zero(pitch), -tilt_limit, tilt_limit);
                // No position-loop feed-forward to differentiate; the stick angles are taken
                // as constants. A rate left by the position loop decays through the filter
                // instead of vanishing: dropping it at once was a step in σ at the switch
                // into a stick mode (up to 1 rad/s, from an acceleration step of the
                // mission's trajectory), which the bumpless preload put into the attitude
                // integrals (33 rad/s² on the roll in `theorem3_sensors.toml` run 11), to
                // unwind at α over seconds. The next position setpoint starts its
                // differencing afresh, from the rate left.
                e.ref_rate = self.ref_rate.decay(dt);
                (r, q, e.ref_rate.rate)
            }
            HorizontalSetpoint::Position { x, y } => {
                let s = position::surfaces(p, [g.k[X], g.k[Y]], est, &x, &y);
                e.switch_value[X] = self.sta[X].switching_value(s[0].sigma);
                e.switch_value[Y] = self.sta[Y].switching_value(s[1].sigma);
                let v = [
                    self.sta[X].output_with(s[0].sigma, e.switch_value[X]) + s[0].known,
                    self.sta[Y].output_with(s[1].sigma, e.switch_value[Y]) + s[1].known,
                ];
                let limit = if sp.landing {
                    &self.land_tilt
                } else {
                    &self.tilt
                };
                let tilt = position::desired_attitude_at(p, limit, v, u1, trig.sp, trig.cp);
                for (j, i) in [X, Y].into_iter().enumerate() {
                    e.sigma[i] = s[j].sigma;
                    e.known[i] = s[j].known;
                    e.v[i] = v[j];
                    e.active[i] = true;
                    e.law_saturation[i] = tilt.saturation[j];
                }
                // Feed-forward rate: differentiate only the attitude that the *reference*
                // acceleration needs, never the feedback part (see the module docs).
                let ff = self.feed_forward_attitude(p, sp, &trig);
                e.ref_rate = self.ref_rate.step(ff, dt);
                (tilt.roll, tilt.pitch, e.ref_rate.rate)
            }
        };

        // 3. Attitude.
        let yaw_ref = if sp.yaw.pos.is_finite() {
            sp.yaw.pos
        } else {
            est.euler.z
        };
        let refs = attitude::AttitudeRefs {
            euler: Vec3::new(roll_ref, pitch_ref, yaw_ref),
            rate: Vec3::new(rate[0], rate[1], finite_or_zero(sp.yaw.vel)),
            acc: Vec3::new(0.0, 0.0, finite_or_zero(sp.yaw.acc)),
        };
        let s = self.attitude_surfaces(cfg, est, &refs);
        let mut v = [0.0; 3];
        for (j, i) in [ROLL, PITCH, YAW].into_iter().enumerate() {
            e.sigma[i] = s[j].sigma;
            e.known[i] = s[j].known;
            e.active[i] = true;
            e.switch_value[i] = self.sta[i].switching_value(s[j].sigma);
            v[j] = self.sta[i].output_with(s[j].sigma, e.switch_value[i]) + s[j].known;
            e.v[i] = v[j];
        }
        let tau = attitude::torques(p, v);
        e.u_cmd = [u1, tau[0], tau[1], tau[2]];
        e.euler_ref = refs.euler;
        e.att_refs = refs;
        e
    }
}

impl ControlStack {
    /// The attitude surfaces [φ, θ, ψ] for `refs` on `est`, with the gyroscopic feed-forward on
    /// the last rotor commands; under [`AttitudeLaw::Predictive`] their σ is the predicted
    /// σ − p the STA is fed.
    fn attitude_surfaces(
        &self,
        cfg: &ControllerConfig,
        est: &Estimate,
        refs: &attitude::AttitudeRefs,
    ) -> [laws::Surface; 3] {
        let g = &cfg.gains;
        let omega_r = attitude::residual_rotor_speed(&self.last.rotor_speed_cmd);
        let k_att = [g.k[ROLL], g.k[PITCH], g.k[YAW]];
        let mut s = attitude::surfaces(&cfg.vehicle, k_att, est, refs, omega_r);
        if cfg.attitude_law == AttitudeLaw::Predictive {
            let c = self.pred.correction();
            for (sj, cj) in s.iter_mut().zip(c) {
                sj.sigma -= cj;
            }
        }
        s
    }

    /// The roll and pitch (rad) that the reference acceleration of a position setpoint `sp`
    /// alone requires (the inversion of eq. (28) applied to ẍ_r, ÿ_r and g + z̈_r), at the
    /// estimated attitude `trig`: what the reference-rate filter differentiates. Level for
    /// other setpoints and without a horizontal reference acceleration.
    fn feed_forward_attitude(
        &self,
        p: &crate::NominalParams,
        sp: &Setpoint,
        trig: &Trig,
    ) -> [Real; 2] {
        let HorizontalSetpoint::Position { x, y } = sp.horizontal else {
            return [0.0; 2];
        };
        let z_acc = match sp.vertical {
            VerticalSetpoint::Altitude(r) => finite_or_zero(r.acc),
            VerticalSetpoint::Thrust { .. } => 0.0,
        };
        let a = [finite_or_zero(x.acc), finite_or_zero(y.acc)];
        // With no horizontal reference acceleration the feed-forward attitude is level
        // (exactly: asin(0) = 0), so it is not computed.
        if a[0] == 0.0 && a[1] == 0.0 {
            return [0.0; 2];
        }
        let a_norm = crate::math::sqrt(
            a[0] * a[0] + a[1] * a[1] + (p.gravity + z_acc) * (p.gravity + z_acc),
        );
        let t = position::desired_attitude_at(p, &self.tilt, a, p.mass * a_norm, trig.sp, trig.cp);
        [t.roll, t.pitch]
    }
}

fn switching(g: &Gains, i: usize) -> Switching {
    if i < ROLL {
        Switching::Sigmoid {
            epsilon: g.epsilon[i],
        }
    } else {
        Switching::Sign
    }
}

#[inline]
fn finite_or_zero(x: Real) -> Real {
    if x.is_finite() {
        x
    } else {
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::setpoint::AxisRef;

    #[test]
    fn inactive_channels_are_reset_and_report_zero_sigma() {
        let cfg = ControllerConfig::default();
        let mut stack = ControlStack::new();
        let est = Estimate {
            position: Vec3::new(0.01, -0.02, 2.05),
            ..Default::default()
        };
        let pos = Setpoint {
            horizontal: HorizontalSetpoint::Position {
                x: AxisRef::hold(0.0),
                y: AxisRef::hold(0.0),
            },
            vertical: VerticalSetpoint::Altitude(AxisRef::hold(2.0)),
            yaw: AxisRef::hold(0.0),
            landing: false,
        };
        for _ in 0..50 {
            stack.update(&cfg, &est, &pos, 0.001);
        }
        let out = stack.last();
        assert!(out.sigma[X] != 0.0 && out.sta_integral[X] != 0.0);
        assert!(out.sigma[Z] != 0.0 && out.sta_integral[Z] != 0.0);
        let out = stack.update(&cfg, &est, &Setpoint::level(0.0), 0.001);
        for i in [X, Y, Z] {
            assert_eq!(out.sigma[i], 0.0);
            assert_eq!(out.sta_integral[i], 0.0);
        }
    }

    #[test]
    fn reset_clears_everything() {
        let cfg = ControllerConfig::default();
        let mut stack = ControlStack::new();
        let mut est = Estimate::default();
        est.euler.x = 0.3;
        for _ in 0..10 {
            stack.update(&cfg, &est, &Setpoint::level(0.0), 0.001);
        }
        assert_ne!(*stack.last(), StackOutput::ZERO);
        stack.reset();
        assert_eq!(*stack.last(), StackOutput::ZERO);
        assert_eq!(stack, ControlStack::new());
    }

    #[test]
    fn attitude_setpoint_is_clamped_to_tilt_limit_and_nan_safe() {
        let cfg = ControllerConfig::default();
        let mut stack = ControlStack::new();
        let est = Estimate::default();
        let sp = Setpoint {
            horizontal: HorizontalSetpoint::Attitude {
                roll: 2.0,
                pitch: Real::NAN,
            },
            ..Setpoint::level(Real::NAN)
        };
        let out = stack.update(&cfg, &est, &sp, 0.001);
        assert!((out.euler_ref.x - cfg.limits.tilt_max_rad).abs() < 1e-6);
        assert_eq!(out.euler_ref.y, 0.0);
        assert_eq!(out.euler_ref.z, 0.0);
        assert!(out.rotor_speed_cmd.iter().all(|w| w.is_finite()));
    }

    #[test]
    fn motors_too_fast_for_the_lead_fly_the_papers_law() {
        // GIVEN a nominal motor of 1000 rad/s (ω_f dt = 5 at 1 ms, beyond the lead's limit)
        // WHEN the lead-using laws and the paper's law fly the same varied inputs THEN their
        // rotor commands are the same, bit for bit; at the default 50 rad/s they are not.
        for (wn, same) in [(1000.0, true), (50.0, false)] {
            let mut base = ControllerConfig::default();
            base.vehicle.motor_natural_freq = wn;
            let mut stacks = [
                AttitudeLaw::Paper,
                AttitudeLaw::ActuatorAware,
                AttitudeLaw::Predictive,
            ]
            .map(|law| {
                let cfg = ControllerConfig {
                    attitude_law: law,
                    ..base
                };
                let mut stack = ControlStack::new();
                stack.configure(&cfg);
                (cfg, stack)
            });
            let mut differs = false;
            for k in 0..300 {
                let t = k as Real * 0.001;
                let est = Estimate {
                    euler: Vec3::new(0.02 * crate::math::sin(9.0 * t), -0.01, 0.0),
                    ..Estimate::default()
                };
                let sp = Setpoint::level(0.1);
                let out = stacks
                    .each_mut()
                    .map(|(cfg, s)| s.update(cfg, &est, &sp, 0.001).rotor_speed_cmd);
                differs |= out[1] != out[0] || out[2] != out[0];
            }
            assert_eq!(!differs, same, "ω_n = {wn}");
        }
    }

    #[test]
    fn a_landing_position_setpoint_tilts_at_most_the_land_tilt_limit() {
        // 3 m south of the reference at hover height, moving away at 3 m/s: the position STA
        // asks for more than either limit. Landing, the largest roll/pitch reference is
        // MPC_TILTMAX_LND; otherwise the tilt limit.
        let mut cfg = ControllerConfig::default();
        for law in [ControlLaw::Sta, ControlLaw::Pid] {
            cfg.law = law;
            for landing in [false, true] {
                let mut stack = ControlStack::new();
                stack.configure(&cfg);
                let est = Estimate {
                    position: Vec3::new(0.0, 0.0, 0.5),
                    velocity: Vec3::new(0.0, -3.0, 0.0),
                    ..Estimate::default()
                };
                let sp = Setpoint {
                    horizontal: HorizontalSetpoint::Position {
                        x: AxisRef::hold(0.0),
                        y: AxisRef::hold(3.0),
                    },
                    vertical: VerticalSetpoint::Altitude(AxisRef::hold(0.5)),
                    yaw: AxisRef::hold(0.0),
                    landing,
                };
                let mut largest: Real = 0.0;
                for _ in 0..50 {
                    let out = stack.update(&cfg, &est, &sp, 0.001);
                    largest = largest.max(out.euler_ref.x.abs().max(out.euler_ref.y.abs()));
                }
                let limit = if landing {
                    cfg.limits.land_tilt_max_rad
                } else {
                    cfg.limits.tilt_max_rad
                };
                assert!(
                    largest <= limit + 1e-9,
                    "{law:?} landing {landing}: {largest}"
                );
                assert!(
                    largest > 0.9 * limit,
                    "{law:?} landing {landing}: {largest}"
                );
            }
        }
    }

    #[test]
    fn gyroscopic_feed_forward_uses_last_rotor_commands() {
        // With a yaw torque the rotors spin unevenly (ω_r ≠ 0); a pitch rate then calls for a
        // roll torque −J q ω_r... compensated: U2 = −(−J θ̇ ω_r) = +J θ̇ ω_r with σ = 0.
        let cfg = ControllerConfig::default();
        let p = cfg.vehicle;
        let mut stack = ControlStack::new();
        let est = Estimate::default();
        let sp = Setpoint {
            yaw: AxisRef {
                pos: 0.0,
                vel: 0.0,
                acc: 2.0,
            },
            ..Setpoint::level(0.0)
        };
        stack.update(&cfg, &est, &sp, 0.001);
        let omega_r = attitude::residual_rotor_speed(&stack.last().rotor_speed_cmd);
        assert!(omega_r.abs() > 1.0, "ω_r = {omega_r}");
        let mut est2 = est;
        est2.euler_rate.y = 0.5;
        let level = Setpoint::level(0.0);
        let mut probe = stack;
        let u = probe.update(&cfg, &est2, &level, 0.001).u_cmd;
        // σ_θ = −k θ̇ ≠ 0 here, so check only the roll channel, whose σ is 0.
        let expected_u2 = p.rotor_inertia * 0.5 * omega_r;
        assert!(
            (u[1] - expected_u2).abs() < 1e-6 + 1e-4 * expected_u2.abs(),
            "U2 = {}, expected {expected_u2}",
            u[1]
        );
    }
}
