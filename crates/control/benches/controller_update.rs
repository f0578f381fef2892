//! One full controller update (mode manager, mode, all laws, mixer), per flight mode. The goal
//! for the autonomous mode is ≤ 80 ns median in f64 on the development machine.
//!
//! The estimate is fed back as the reference each iteration (perfect tracking), so the mission
//! keeps progressing through its legs and the measured path is the ordinary in-flight one.

use divan::{black_box, Bencher};
use supertwist_control::{
    Controller, ControllerConfig, Estimate, FlightMode, HorizontalSetpoint, Inputs, MissionItem,
    Real, Sticks, Vec3, VerticalSetpoint, YawSetting, MAX_MISSION_ITEMS,
};

fn main() {
    divan::main();
}

fn inputs() -> Inputs {
    Inputs {
        estimate: Estimate {
            position: Vec3::new(0.0, 0.0, 10.0),
            ..Estimate::default()
        },
        sticks: Sticks {
            roll: 0.1,
            pitch: -0.05,
            yaw: 0.1,
            throttle: 0.55,
            valid: true,
        },
        mode_request: None,
        dt: 0.001,
    }
}

fn run(bencher: Bencher, mode: FlightMode) {
    run_law(bencher, mode, supertwist_control::ControlLaw::Sta);
}

fn run_law(bencher: Bencher, mode: FlightMode, law: supertwist_control::ControlLaw) {
    run_config(
        bencher,
        mode,
        ControllerConfig {
            law,
            ..ControllerConfig::default()
        },
    );
}

fn run_config(bencher: Bencher, mode: FlightMode, cfg: ControllerConfig) {
    let mut ctl = Controller::new(cfg, mode);
    let items: Vec<MissionItem> = (0..MAX_MISSION_ITEMS)
        .map(|i| {
            let x = if i % 2 == 0 { 40.0 } else { 0.0 };
            MissionItem::waypoint(x, (i / 2) as Real * 5.0, 10.0, YawSetting::FaceTravel)
        })
        .collect();
    ctl.set_mission(&items).unwrap();
    ctl.arm();
    let mut inp = inputs();
    let step = |ctl: &mut Controller, inp: &mut Inputs| {
        let out = ctl.update(black_box(inp));
        // Perfect tracking: the references become the estimate (read by reference, as a
        // flight loop that does not publish telemetry this step would).
        let sp = ctl.last_setpoint();
        if let HorizontalSetpoint::Position { x, y } = sp.horizontal {
            inp.estimate.position.x = x.pos;
            inp.estimate.position.y = y.pos;
            inp.estimate.velocity.x = x.vel;
            inp.estimate.velocity.y = y.vel;
        }
        if let VerticalSetpoint::Altitude(z) = sp.vertical {
            inp.estimate.position.z = z.pos;
            inp.estimate.velocity.z = z.vel;
        }
        inp.estimate.euler = ctl.stack().last().euler_ref;
        out
    };
    // Warm up into cruise.
    for _ in 0..3000 {
        step(&mut ctl, &mut inp);
    }
    bencher.bench_local(|| black_box(step(&mut ctl, &mut inp)));
}

#[divan::bench(sample_count = 200, sample_size = 1000)]
fn autonomous(bencher: Bencher) {
    run(bencher, FlightMode::Autonomous);
}

/// The autonomous update with the paper's explicit attitude STA (`AttitudeLaw::Paper`), against
/// which the default predictive law's cost is judged.
#[divan::bench(sample_count = 200, sample_size = 1000)]
fn autonomous_paper_attitude_law(bencher: Bencher) {
    run_config(
        bencher,
        FlightMode::Autonomous,
        ControllerConfig {
            attitude_law: supertwist_control::AttitudeLaw::Paper,
            ..ControllerConfig::default()
        },
    );
}

/// The autonomous update with the motor lead alone (`AttitudeLaw::ActuatorAware`), without the
/// default's σ predictor.
#[divan::bench(sample_count = 200, sample_size = 1000)]
fn autonomous_lead_attitude_law(bencher: Bencher) {
    run_config(
        bencher,
        FlightMode::Autonomous,
        ControllerConfig {
            attitude_law: supertwist_control::AttitudeLaw::ActuatorAware,
            ..ControllerConfig::default()
        },
    );
}

#[divan::bench(sample_count = 200, sample_size = 1000)]
fn gps_fixed(bencher: Bencher) {
    run(bencher, FlightMode::GpsFixed);
}

#[divan::bench(sample_count = 200, sample_size = 1000)]
fn altitude(bencher: Bencher) {
    run(bencher, FlightMode::Altitude);
}

#[divan::bench(sample_count = 200, sample_size = 1000)]
fn manual(bencher: Bencher) {
    run(bencher, FlightMode::Manual);
}

/// The PID law (`law = "pid"`): one full controller update in autonomous, beside the STA's
/// `autonomous`.
#[divan::bench(sample_count = 200, sample_size = 1000)]
fn pid_autonomous(bencher: Bencher) {
    run_law(
        bencher,
        FlightMode::Autonomous,
        supertwist_control::ControlLaw::Pid,
    );
}

/// The PID law in GPS fixed, beside the STA's `gps_fixed`.
#[divan::bench(sample_count = 200, sample_size = 1000)]
fn pid_gps_fixed(bencher: Bencher) {
    run_law(
        bencher,
        FlightMode::GpsFixed,
        supertwist_control::ControlLaw::Pid,
    );
}

/// The PID law in manual, beside the STA's `manual`.
#[divan::bench(sample_count = 200, sample_size = 1000)]
fn pid_manual(bencher: Bencher) {
    run_law(
        bencher,
        FlightMode::Manual,
        supertwist_control::ControlLaw::Pid,
    );
}

/// The shared stack alone under the PID law, on the setpoint of `stack_only`.
#[divan::bench(sample_count = 200, sample_size = 1000)]
fn pid_stack_only(bencher: Bencher) {
    use supertwist_control::{
        stack::ControlStack, AxisRef, ControlLaw, HorizontalSetpoint, Setpoint, VerticalSetpoint,
    };
    let cfg = ControllerConfig {
        law: ControlLaw::Pid,
        ..ControllerConfig::default()
    };
    let mut stack = ControlStack::new();
    stack.configure(&cfg);
    let est = inputs().estimate;
    let sp = Setpoint {
        horizontal: HorizontalSetpoint::Position {
            x: AxisRef::hold(0.1),
            y: AxisRef::hold(-0.1),
        },
        vertical: VerticalSetpoint::Altitude(AxisRef::hold(10.1)),
        yaw: AxisRef::hold(0.1),
        landing: false,
    };
    bencher.bench_local(|| {
        black_box(stack.update(&cfg, black_box(&est), black_box(&sp), 0.001));
    });
}

/// The shared stack alone (laws + mixer) on a GPS-fixed-like setpoint, for attribution.
#[divan::bench(sample_count = 200, sample_size = 1000)]
fn stack_only(bencher: Bencher) {
    use supertwist_control::{
        stack::ControlStack, AxisRef, HorizontalSetpoint, Setpoint, VerticalSetpoint,
    };
    let cfg = ControllerConfig::default();
    let mut stack = ControlStack::new();
    let est = inputs().estimate;
    let sp = Setpoint {
        horizontal: HorizontalSetpoint::Position {
            x: AxisRef::hold(0.1),
            y: AxisRef::hold(-0.1),
        },
        vertical: VerticalSetpoint::Altitude(AxisRef::hold(10.1)),
        yaw: AxisRef::hold(0.1),
        landing: false,
    };
    bencher.bench_local(|| {
        black_box(stack.update(&cfg, black_box(&est), black_box(&sp), 0.001));
    });
}

/// The mode manager and the autonomous mode alone (no stack), for attribution.
#[divan::bench(sample_count = 200, sample_size = 1000)]
fn manager_and_autonomous_mode_only(bencher: Bencher) {
    use supertwist_control::{
        manager::ModeManager,
        mode::{Availability, RcFailsafe},
        modes::{Autonomous, FlightTask, ModeInput},
        telemetry::Events,
    };
    let cfg = ControllerConfig::default();
    let items: Vec<MissionItem> = (0..MAX_MISSION_ITEMS)
        .map(|i| {
            let x = if i % 2 == 0 { 40.0 } else { 0.0 };
            MissionItem::waypoint(x, (i / 2) as Real * 5.0, 10.0, YawSetting::FaceTravel)
        })
        .collect();
    let mut inp = inputs();
    let mut manager = ModeManager::new(FlightMode::Autonomous);
    let mut mode = Autonomous::new();
    let avail = Availability {
        position_fix: true,
        altitude_estimate: true,
        mission: true,
    };
    {
        let mi = ModeInput {
            config: &cfg,
            estimate: &inp.estimate,
            sticks: &inp.sticks,
            mission: &items,
            rc_failsafe: RcFailsafe::None,
            dt: 0.001,
        };
        mode.activate(&mi, None);
    }
    bencher.bench_local(|| {
        let mut ev = Events::default();
        let d = manager.update(None, &avail, true, 0.001, &mut ev);
        let mi = ModeInput {
            config: &cfg,
            estimate: &inp.estimate,
            sticks: &inp.sticks,
            mission: &items,
            rc_failsafe: RcFailsafe::None,
            dt: 0.001,
        };
        let sp = mode.update(black_box(&mi));
        let r = mode.reference();
        inp.estimate.position = r.pos;
        inp.estimate.velocity = r.vel;
        black_box((d, sp, ev))
    });
}
