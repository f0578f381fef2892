//! `supertwist.Simulation`: one run advanced step by step from Python, flown by the built-in
//! controller, by a Python controller through rotor commands, or by a Python setpoint executed
//! by the controller's shared stack (the paper's laws and the mixer).

use std::ptr::NonNull;

use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyByteArray, PyByteArrayMethods, PyDict, PyList};
use supertwist_control::{
    stack::ControlStack, AxisRef, Estimate, FlightMode, HorizontalSetpoint, Setpoint, Sticks,
    VerticalSetpoint,
};
use supertwist_sim::{RunResult, RunStatus, Scenario, SensorSuite, Simulation};

use crate::convert::{load, Loaded};
use crate::errors::{scenario_error, MissionError};
use crate::flight::{rows_of, summary, ColumnLog};

/// Layout of `Simulation.estimate_array`: the controller's estimate (m, m/s, rad, rad/s ENU;
/// the flags 0 or 1).
pub const ESTIMATE_FIELDS: [&str; 14] = [
    "x",
    "y",
    "z",
    "vx",
    "vy",
    "vz",
    "roll",
    "pitch",
    "yaw",
    "roll_rate",
    "pitch_rate",
    "yaw_rate",
    "position_valid",
    "altitude_valid",
];

/// Layout of `Simulation.state_array`: the plant's true state (m, m/s, rad, rad/s ENU, rotor
/// speeds rad/s, on_ground 0 or 1).
pub const STATE_FIELDS: [&str; 17] = [
    "x",
    "y",
    "z",
    "vx",
    "vy",
    "vz",
    "roll",
    "pitch",
    "yaw",
    "roll_rate",
    "pitch_rate",
    "yaw_rate",
    "w1",
    "w2",
    "w3",
    "w4",
    "on_ground",
];

/// A [`Simulation`] with the scenario and sensors it borrows, owned together.
///
/// The simulation borrows its scenario and sensor model for its whole life; both live on the
/// heap behind raw pointers, so that they do not move and are not aliased by a `Box`, and are
/// freed only after the simulation is dropped ([`Drop`]).
struct Owned {
    sim: Option<Simulation<'static>>,
    scenario: NonNull<Scenario>,
    sensors: NonNull<SensorSuite>,
}

// SAFETY: `Owned` is the unique owner of the scenario and the sensor suite its simulation
// borrows (nothing else holds the pointers), and those types are Send and Sync (asserted
// below); the simulation is !Send only because it holds `&mut dyn SensorModel`, which points at
// that suite. Moving or sharing the whole moves or shares them together; `&Owned` gives only
// shared reads (no interior mutability in any of them).
unsafe impl Send for Owned {}
unsafe impl Sync for Owned {}

const _: () = {
    const fn send_sync<T: Send + Sync>() {}
    send_sync::<Scenario>();
    send_sync::<SensorSuite>();
    send_sync::<supertwist_control::Controller>();
    send_sync::<supertwist_model::Plant>();
};

impl Owned {
    fn new(scenario: Scenario) -> Result<Self, RunStatus> {
        let scenario = NonNull::from(Box::leak(Box::new(scenario)));
        // SAFETY: just allocated, valid until freed in `drop` (or below on error).
        let suite = SensorSuite::for_scenario(unsafe { scenario.as_ref() });
        let sensors = NonNull::from(Box::leak(Box::new(suite)));
        // SAFETY: both pointers are valid and unaliased until `Drop`, which drops the
        // simulation (the only holder of these references) before freeing them.
        let sim = unsafe { Simulation::with_sensors(&*scenario.as_ptr(), &mut *sensors.as_ptr()) };
        match sim {
            Ok(sim) => Ok(Owned {
                sim: Some(sim),
                scenario,
                sensors,
            }),
            Err(status) => {
                // SAFETY: no simulation was built, so nothing borrows them.
                unsafe {
                    drop(Box::from_raw(sensors.as_ptr()));
                    drop(Box::from_raw(scenario.as_ptr()));
                }
                Err(status)
            }
        }
    }

    fn scenario(&self) -> &Scenario {
        // SAFETY: valid until `drop`.
        unsafe { self.scenario.as_ref() }
    }
}

impl Drop for Owned {
    fn drop(&mut self) {
        self.sim = None;
        // SAFETY: the simulation that borrowed them is gone; each was leaked from a Box once.
        unsafe {
            drop(Box::from_raw(self.sensors.as_ptr()));
            drop(Box::from_raw(self.scenario.as_ptr()));
        }
    }
}

/// A setpoint from Python, executed by a stack of its own.
struct External {
    stack: Box<ControlStack>,
    setpoint: Setpoint,
    /// The rotor commands of the latest stack update, rad/s.
    rotor: [f64; 4],
}

/// `supertwist.Simulation`.
#[pyclass(name = "Simulation", module = "supertwist._core", subclass)]
pub struct PySimulation {
    owned: Owned,
    loaded: Loaded,
    result: Option<RunResult>,
    log: Option<ColumnLog>,
    log_every: u64,
    log_seen: u64,
    last_logged: bool,
    external: Option<External>,
    estimate_buf: Py<PyByteArray>,
    state_buf: Py<PyByteArray>,
    action_buf: Py<PyByteArray>,
    estimate_view: Py<PyAny>,
    state_view: Py<PyAny>,
    action_view: Py<PyAny>,
    every: u64,
    dt_ctrl: f64,
}

fn write_f64s(buf: &Bound<'_, PyByteArray>, values: &[f64]) {
    // SAFETY: the bytearray is ours, of fixed size (numpy's view of it holds a buffer export,
    // which forbids resizing), and no Python code runs during this copy (we hold the GIL).
    let bytes = unsafe { buf.as_bytes_mut() };
    for (o, v) in bytes.chunks_exact_mut(8).zip(values) {
        o.copy_from_slice(&v.to_ne_bytes());
    }
}

fn read_f64s<const N: usize>(buf: &Bound<'_, PyByteArray>) -> [f64; N] {
    let mut out = [0.0; N];
    // SAFETY: as in `write_f64s`; read only.
    let bytes = unsafe { buf.as_bytes() };
    for (o, b) in out.iter_mut().zip(bytes.chunks_exact(8)) {
        let mut a = [0u8; 8];
        a.copy_from_slice(b);
        *o = f64::from_ne_bytes(a);
    }
    out
}

fn view<'py>(
    py: Python<'py>,
    buf: &Bound<'py, PyByteArray>,
    writeable: bool,
) -> PyResult<Bound<'py, PyAny>> {
    let np = py.import("numpy")?;
    let a = np
        .getattr("frombuffer")?
        .call1((buf, np.getattr("float64")?))?;
    if !writeable {
        a.getattr("flags")?.setattr("writeable", false)?;
    }
    Ok(a)
}

fn estimate_values(e: &Estimate) -> [f64; 14] {
    let f = |b: bool| f64::from(u8::from(b));
    [
        e.position.x,
        e.position.y,
        e.position.z,
        e.velocity.x,
        e.velocity.y,
        e.velocity.z,
        e.euler.x,
        e.euler.y,
        e.euler.z,
        e.euler_rate.x,
        e.euler_rate.y,
        e.euler_rate.z,
        f(e.position_valid),
        f(e.altitude_valid),
    ]
}

fn mode_of(name: &str) -> PyResult<FlightMode> {
    FlightMode::from_name(name).ok_or_else(|| {
        PyValueError::new_err(format!(
            "unknown mode `{name}`: expected one of manual, altitude, gps_fixed, autonomous"
        ))
    })
}

fn finite(name: &str, v: f64) -> PyResult<f64> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(PyValueError::new_err(format!(
            "{name} must be finite, got {v}"
        )))
    }
}

impl PySimulation {
    fn sim(&self) -> PyResult<&Simulation<'static>> {
        self.owned
            .sim
            .as_ref()
            .ok_or_else(|| PyRuntimeError::new_err("the simulation has been finished"))
    }

    fn sim_mut(&mut self) -> PyResult<&mut Simulation<'static>> {
        self.owned
            .sim
            .as_mut()
            .ok_or_else(|| PyRuntimeError::new_err("the simulation has been finished"))
    }

    /// Logs the current row if due (every `log_every`-th row seen, and the last).
    fn log_row(&mut self) {
        let (Some(log), Some(sim)) = (self.log.as_mut(), self.owned.sim.as_ref()) else {
            return;
        };
        let due = self.log_seen.is_multiple_of(self.log_every);
        self.log_seen += 1;
        self.last_logged = due;
        if due || sim.is_finished() {
            log.push(sim.row());
            self.last_logged = true;
        }
    }

    /// Refreshes the live arrays from the simulation.
    fn refresh(&self, py: Python<'_>) {
        let Some(sim) = self.owned.sim.as_ref() else {
            return;
        };
        write_f64s(self.estimate_buf.bind(py), &estimate_values(sim.estimate()));
        let s = sim.plant().state();
        let w = s.rotor_speed;
        write_f64s(
            self.state_buf.bind(py),
            &[
                s.position.x,
                s.position.y,
                s.position.z,
                s.velocity.x,
                s.velocity.y,
                s.velocity.z,
                s.euler.x,
                s.euler.y,
                s.euler.z,
                s.euler_rate.x,
                s.euler_rate.y,
                s.euler_rate.z,
                w[0],
                w[1],
                w[2],
                w[3],
                f64::from(u8::from(s.on_ground)),
            ],
        );
    }

    /// One plant step as the simulation is set to fly (built-in controller, or the external
    /// setpoint through its stack); the row is logged.
    fn one_step(&mut self) -> Option<RunStatus> {
        let sim = self.owned.sim.as_mut()?;
        if sim.is_finished() {
            // Nothing advances, and the last row is logged already.
            return Some(sim.status());
        }
        let out = match self.external.as_mut() {
            None => sim.step(),
            Some(x) => {
                if sim.step_index().is_multiple_of(self.every) {
                    let cfg = sim.scenario().controller_config();
                    x.rotor = x
                        .stack
                        .update(&cfg, sim.estimate(), &x.setpoint, self.dt_ctrl)
                        .rotor_speed_cmd;
                }
                sim.step_with_rotor_commands(x.rotor)
            }
        };
        self.log_row();
        out
    }

    /// One plant step with rotor commands `w` (rad/s), the row logged.
    fn rotor_step(&mut self, w: [f64; 4]) -> Option<RunStatus> {
        let sim = self.owned.sim.as_mut()?;
        if sim.is_finished() {
            return Some(sim.status());
        }
        let out = sim.step_with_rotor_commands(w);
        self.log_row();
        out
    }

    fn status_name(s: Option<RunStatus>) -> Option<&'static str> {
        s.map(|s| s.name())
    }

    fn set_external(&mut self, sp: Setpoint) -> PyResult<()> {
        let cfg = self.sim()?.scenario().controller_config();
        match self.external.as_mut() {
            Some(x) => x.setpoint = sp,
            None => {
                let mut stack = Box::new(ControlStack::new());
                stack.configure(&cfg);
                self.external = Some(External {
                    stack,
                    setpoint: sp,
                    rotor: [0.0; 4],
                });
            }
        }
        Ok(())
    }
}

#[pymethods]
impl PySimulation {
    /// A simulation of `scenario` (as for `supertwist.run`) at step 0: the controller has run
    /// its first update. Options override the scenario: `seed` ([sim] seed: sensor noise),
    /// `initial_position` (m ENU; z = 0 starts landed, z > 0 hovering), `initial_yaw_deg`,
    /// `duration_s`, `initial_mode`. With `log_every`, rows are kept for `finish()`.
    #[new]
    #[pyo3(signature = (scenario=None, *, seed=None, initial_position=None, initial_yaw_deg=None, duration_s=None, initial_mode=None, log_every=None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        scenario: Option<&Bound<'_, PyAny>>,
        seed: Option<u64>,
        initial_position: Option<[f64; 3]>,
        initial_yaw_deg: Option<f64>,
        duration_s: Option<f64>,
        initial_mode: Option<String>,
        log_every: Option<i64>,
    ) -> PyResult<Self> {
        let loaded = load(py, scenario)?;
        let mut s = loaded.scenario.clone();
        if let Some(v) = seed {
            s.sim.seed = v;
        }
        if let Some(p) = initial_position {
            s.sim.initial_position_m = p;
        }
        if let Some(y) = initial_yaw_deg {
            s.sim.initial_yaw_deg = y;
        }
        if let Some(d) = duration_s {
            s.sim.duration_s = d;
        }
        if let Some(m) = initial_mode {
            mode_of(&m)?;
            s.sim.initial_mode = toml::Value::String(m)
                .try_into()
                .map_err(|e| PyValueError::new_err(format!("initial_mode: {e}")))?;
        }
        s.validate().map_err(|mut e| {
            e.origin = format!("{} (with the Simulation's options)", loaded.origin).into();
            scenario_error(py, &e)
        })?;
        if let Some(n) = log_every {
            if n < 1 {
                return Err(PyValueError::new_err(format!(
                    "log_every must be at least 1 (every plant step), got {n}"
                )));
            }
        }
        let every = s.sim.controller_every.max(1);
        let dt_ctrl = s.sim.dt_s * every as f64;
        let log = log_every
            .map(|n| ColumnLog::with_capacity(rows_of(s.steps(), n as usize), s.csv_layout()));
        let owned = Owned::new(s).map_err(|st| {
            let cause = st.failure().map_or(String::new(), |f| f.1.to_string());
            crate::errors::scenario_message(py, &loaded.origin, cause)
        })?;
        let estimate_buf = PyByteArray::new(py, &[0u8; 14 * 8]);
        let state_buf = PyByteArray::new(py, &[0u8; 17 * 8]);
        let action_buf = PyByteArray::new(py, &[0u8; 4 * 8]);
        let estimate_view = view(py, &estimate_buf, false)?.unbind();
        let state_view = view(py, &state_buf, false)?.unbind();
        let action_view = view(py, &action_buf, true)?.unbind();
        let mut me = Self {
            owned,
            loaded,
            result: None,
            log,
            log_every: log_every.unwrap_or(1) as u64,
            log_seen: 0,
            last_logged: false,
            external: None,
            estimate_buf: estimate_buf.unbind(),
            state_buf: state_buf.unbind(),
            action_buf: action_buf.unbind(),
            estimate_view,
            state_view,
            action_view,
            every,
            dt_ctrl,
        };
        me.log_row();
        me.refresh(py);
        Ok(me)
    }

    /// Advances `n` plant steps (default 1) with the built-in controller, or with the setpoint
    /// of `set_attitude_setpoint` / `set_position_setpoint` executed by the shared stack. The
    /// GIL is released for long calls. Returns the final status ("completed", "crashed", ...)
    /// once the run has ended, else None.
    #[pyo3(signature = (n=1))]
    fn step(&mut self, py: Python<'_>, n: u64) -> PyResult<Option<&'static str>> {
        self.sim()?;
        let mut out = None;
        if n >= 256 {
            out = py.detach(|| {
                let mut out = None;
                for _ in 0..n {
                    out = self.one_step();
                    if out.is_some() {
                        break;
                    }
                }
                out
            });
        } else {
            for _ in 0..n {
                out = self.one_step();
                if out.is_some() {
                    break;
                }
            }
        }
        self.refresh(py);
        Ok(Self::status_name(out))
    }

    /// `n` plant steps (default 1) driven by the rotor-speed commands `w` (4 values, rad/s,
    /// rotor numbering of docs/conventions.md; the plant saturates them to [omega_min,
    /// omega_max]).
    /// The built-in controller does not run; the estimate is still refreshed at its update
    /// steps. Returns the final status once the run has ended, else None.
    #[pyo3(signature = (w, n=1))]
    fn step_with_rotor_commands(
        &mut self,
        py: Python<'_>,
        w: [f64; 4],
        n: u64,
    ) -> PyResult<Option<&'static str>> {
        self.sim()?;
        let mut out = None;
        for _ in 0..n {
            out = self.rotor_step(w);
            if out.is_some() {
                break;
            }
        }
        self.refresh(py);
        Ok(Self::status_name(out))
    }

    /// Flies with a Python controller for `steps` plant steps (default: to the end of the
    /// run): at every controller update (every `controller_every` plant steps),
    /// `controller(estimate, action)` is called with the live estimate array
    /// (`estimate_array`) and a 4-value float64 array to fill with rotor-speed commands,
    /// rad/s; it may instead return the 4 commands. The plant holds them until the next update.
    /// The controller may read the simulation (not step it). Nothing is allocated per call
    /// beyond Python's own call. Returns the final status once
    /// the run has ended, else None. An exception from the controller stops the flight and
    /// propagates.
    #[pyo3(signature = (controller, steps=None))]
    fn fly(
        slf: &Bound<'_, Self>,
        controller: &Bound<'_, PyAny>,
        steps: Option<u64>,
    ) -> PyResult<Option<&'static str>> {
        let py = slf.py();
        let (total, every, est, act, act_buf) = {
            let me = slf.borrow();
            let sim = me.sim()?;
            (
                steps.unwrap_or(sim.steps() - sim.step_index()),
                me.every,
                me.estimate_view.bind(py).clone(),
                me.action_view.bind(py).clone(),
                me.action_buf.bind(py).clone(),
            )
        };
        let mut w = [0.0; 4];
        let mut out = None;
        for _ in 0..total {
            // The simulation is not borrowed while the controller runs: it may read it.
            let due = {
                let me = slf.borrow();
                let due = me.sim()?.step_index().is_multiple_of(every);
                if due {
                    me.refresh(py);
                }
                due
            };
            if due {
                let r = controller.call1((&est, &act))?;
                w = if r.is_none() {
                    read_f64s::<4>(&act_buf)
                } else {
                    r.extract::<[f64; 4]>()?
                };
            }
            out = slf.borrow_mut().rotor_step(w);
            if out.is_some() {
                break;
            }
        }
        slf.borrow().refresh(py);
        Ok(Self::status_name(out))
    }

    /// Feeds the shared stack an attitude setpoint from now on, in place of the flight modes:
    /// roll and pitch references (rad) straight to the attitude STA, a yaw reference (rad),
    /// and either `thrust_n` (N, added to the hover thrust m(g + A_z) before the tilt
    /// compensation, eq. 18; default 0) or `altitude_m` (m, held by the altitude sigmoid STA,
    /// eq. 19-22). The stack (the paper's laws and the mixer) runs at the controller's rate on
    /// the estimate and flies the plant through `step`. `clear_setpoint()` hands back to the
    /// built-in controller.
    #[pyo3(signature = (roll, pitch, yaw, thrust_n=None, *, altitude_m=None))]
    fn set_attitude_setpoint(
        &mut self,
        roll: f64,
        pitch: f64,
        yaw: f64,
        thrust_n: Option<f64>,
        altitude_m: Option<f64>,
    ) -> PyResult<()> {
        let vertical = match (thrust_n, altitude_m) {
            (Some(_), Some(_)) => {
                return Err(PyValueError::new_err(
                    "give thrust_n or altitude_m, not both",
                ))
            }
            (_, Some(z)) => VerticalSetpoint::Altitude(AxisRef::hold(finite("altitude_m", z)?)),
            (t, None) => VerticalSetpoint::Thrust {
                th_r: finite("thrust_n", t.unwrap_or(0.0))?,
            },
        };
        self.set_external(Setpoint {
            horizontal: HorizontalSetpoint::Attitude {
                roll: finite("roll", roll)?,
                pitch: finite("pitch", pitch)?,
            },
            vertical,
            yaw: AxisRef::hold(finite("yaw", yaw)?),
            landing: false,
        })
    }

    /// Feeds the shared stack a position setpoint (x, y, z in m ENU, yaw in rad) from now on:
    /// the block-control law eq. (23)-(29) and the altitude STA hold it.
    fn set_position_setpoint(&mut self, x: f64, y: f64, z: f64, yaw: f64) -> PyResult<()> {
        self.set_external(Setpoint {
            horizontal: HorizontalSetpoint::Position {
                x: AxisRef::hold(finite("x", x)?),
                y: AxisRef::hold(finite("y", y)?),
            },
            vertical: VerticalSetpoint::Altitude(AxisRef::hold(finite("z", z)?)),
            yaw: AxisRef::hold(finite("yaw", yaw)?),
            landing: false,
        })
    }

    /// Back to the built-in controller (its modes) from the next step on.
    fn clear_setpoint(&mut self) {
        self.external = None;
    }

    /// Sticks for the controller from its next update on (roll, pitch, yaw in -1..1, throttle
    /// 0..1, `valid` False for an RC outage), in place of the scenario's pilot script; with
    /// `None` for every argument the script is back.
    #[pyo3(signature = (roll=None, pitch=None, yaw=None, throttle=None, valid=true))]
    fn set_sticks(
        &mut self,
        roll: Option<f64>,
        pitch: Option<f64>,
        yaw: Option<f64>,
        throttle: Option<f64>,
        valid: bool,
    ) -> PyResult<()> {
        let sim = self.sim_mut()?;
        if roll.is_none() && pitch.is_none() && yaw.is_none() && throttle.is_none() && valid {
            sim.set_sticks(None);
            return Ok(());
        }
        sim.set_sticks(Some(Sticks {
            roll: roll.unwrap_or(0.0),
            pitch: pitch.unwrap_or(0.0),
            yaw: yaw.unwrap_or(0.0),
            throttle: throttle.unwrap_or(0.5),
            valid,
        }));
        Ok(())
    }

    /// Asks for a mode at the next controller update: "manual", "altitude", "gps_fixed" or
    /// "autonomous". A request the controller refuses is an event with its reason.
    fn request_mode(&mut self, mode: &str) -> PyResult<()> {
        let m = mode_of(mode)?;
        self.sim_mut()?.request_mode(m);
        Ok(())
    }

    /// Arms the motors.
    fn arm(&mut self) -> PyResult<()> {
        self.sim_mut()?.controller_mut().arm();
        Ok(())
    }

    /// Disarms the motors.
    fn disarm(&mut self) -> PyResult<()> {
        self.sim_mut()?.controller_mut().disarm();
        Ok(())
    }

    /// Loads a mission into the controller: a list of dicts with the fields of a scenario's
    /// `[[mission.items]]` (kind, x, y, z or lat, lon, alt, yaw, yaw_deg, acceptance_radius_m,
    /// hold_s, speed_mps), or a path to a QGroundControl `.plan` or `QGC WPL 110` file. It is
    /// checked as in a scenario (take-offs and lands without a position start from the current
    /// position); autonomous mode flies it. Raises MissionError.
    fn set_mission(&mut self, py: Python<'_>, mission: &Bound<'_, PyAny>) -> PyResult<()> {
        let mut s = self.owned.scenario().clone();
        let p = self.sim()?.plant().state().position;
        s.sim.initial_position_m = [p.x, p.y, p.z];
        if let Ok(list) = mission.cast::<PyList>() {
            let d = PyDict::new(py);
            let m = PyDict::new(py);
            m.set_item("items", list)?;
            d.set_item("mission", m)?;
            let table = match crate::convert::load(py, Some(d.as_any())) {
                Ok(l) => l.scenario.mission,
                Err(e) => return Err(MissionError::new_err(e.value(py).str()?.to_string())),
            };
            s.mission.items = table.items;
            s.validate()
                .map_err(|e| MissionError::new_err(format!("mission: {e}")))?;
        } else {
            let path: std::path::PathBuf = mission.extract()?;
            s.set_mission_from_file(&path)
                .map_err(|e| MissionError::new_err(e.to_string()))?;
        }
        let items = s.mission_items();
        self.sim_mut()?
            .controller_mut()
            .set_mission(&items)
            .map_err(|e| {
                MissionError::new_err(format!("mission rejected by the controller: {e:?}"))
            })
    }

    /// Simulation time of the current step, s.
    #[getter]
    fn t(&self) -> PyResult<f64> {
        Ok(self.sim()?.time())
    }

    /// The current plant step k.
    #[getter]
    fn step_index(&self) -> PyResult<u64> {
        Ok(self.sim()?.step_index())
    }

    /// The last step of the run, ceil(duration / dt).
    #[getter]
    fn steps(&self) -> PyResult<u64> {
        Ok(self.sim()?.steps())
    }

    /// Plant step dt, s.
    #[getter]
    fn dt(&self) -> PyResult<f64> {
        Ok(self.sim()?.dt())
    }

    /// The controller runs every this many plant steps.
    #[getter]
    fn controller_every(&self) -> u64 {
        self.every
    }

    /// True once the run has ended (its duration reached, or a failure).
    #[getter]
    fn finished(&self) -> bool {
        self.owned.sim.as_ref().is_none_or(|s| s.is_finished())
    }

    /// How the run stands: "completed" (also while running), "crashed", "diverged",
    /// "flyaway", "io_error", "invalid".
    #[getter]
    fn status(&self) -> PyResult<&'static str> {
        Ok(match (&self.result, self.owned.sim.as_ref()) {
            (Some(r), _) => r.status.name(),
            (None, Some(s)) => s.status().name(),
            (None, None) => "completed",
        })
    }

    /// (t_s, cause) of the failure, or None.
    #[getter]
    fn failure(&self) -> PyResult<Option<(f64, String)>> {
        let st = match &self.result {
            Some(r) => r.status.clone(),
            None => self.sim()?.status(),
        };
        Ok(st.failure().map(|(t, c)| (t, c.to_string())))
    }

    /// The active flight mode's name.
    #[getter]
    fn mode(&self) -> PyResult<&'static str> {
        Ok(self.sim()?.telemetry().mode.name())
    }

    /// The live estimate: a read-only float64 array laid out as ESTIMATE_FIELDS, updated in
    /// place after every call that steps (copy it to keep a value).
    #[getter]
    fn estimate_array(&self, py: Python<'_>) -> Py<PyAny> {
        self.estimate_view.clone_ref(py)
    }

    /// The live true state: a read-only float64 array laid out as STATE_FIELDS, updated in
    /// place after every call that steps.
    #[getter]
    fn state_array(&self, py: Python<'_>) -> Py<PyAny> {
        self.state_view.clone_ref(py)
    }

    /// The telemetry of the controller's latest update, as a dict (mode, intended_mode,
    /// mode_reason, armed, position_ref, velocity_ref, acceleration_ref, euler_ref, sigma,
    /// sta_integral, known, virtual_control, u_cmd, u_mixed, saturated, mission_index,
    /// mission_complete; SI units, rad).
    #[getter]
    fn telemetry<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let t = self.sim()?.telemetry();
        let d = PyDict::new(py);
        let v3 = |v: &supertwist_control::Vec3| [v.x, v.y, v.z];
        d.set_item("mode", t.mode.name())?;
        d.set_item("intended_mode", t.intended_mode.name())?;
        d.set_item("mode_reason", t.mode_reason.text())?;
        d.set_item("armed", t.armed)?;
        d.set_item("position_ref", v3(&t.position_ref))?;
        d.set_item("velocity_ref", v3(&t.velocity_ref))?;
        d.set_item("acceleration_ref", v3(&t.acceleration_ref))?;
        d.set_item("euler_ref", v3(&t.euler_ref))?;
        d.set_item("sigma", t.sigma)?;
        d.set_item("sta_integral", t.sta_integral)?;
        d.set_item("known", t.known)?;
        d.set_item("virtual_control", t.virtual_control)?;
        d.set_item("u_cmd", t.u_cmd)?;
        d.set_item("u_mixed", t.u_mixed)?;
        d.set_item("saturated", t.saturated)?;
        d.set_item("mission_index", t.mission_index)?;
        d.set_item("mission_complete", t.mission_complete)?;
        Ok(d)
    }

    /// The rotor-speed commands the plant is driven with now, rad/s.
    #[getter]
    fn rotor_commands(&self) -> PyResult<[f64; 4]> {
        Ok(match &self.external {
            Some(x) => x.rotor,
            None => self.sim()?.last_command().rotor_speed_cmd,
        })
    }

    /// Events so far: a list of (t_s, text).
    #[getter]
    fn events(&self) -> PyResult<Vec<(f64, String)>> {
        Ok(self
            .sim()?
            .events()
            .iter()
            .map(|e| (e.t_s, e.text.clone()))
            .collect())
    }

    /// Mode switches so far: a list of (t_s, from, to, reason).
    #[getter]
    fn switches(&self) -> PyResult<Vec<(f64, &'static str, &'static str, String)>> {
        Ok(self
            .sim()?
            .switches()
            .iter()
            .map(|s| (s.t_s, s.from.name(), s.to.name(), s.reason.to_string()))
            .collect())
    }

    /// Ends the run where it stands: (summary JSON text, log bytes, rows, column names) as `_core.run`
    /// returns them (the log is empty without `log_every`). The simulation cannot step
    /// afterwards.
    fn finish<'py>(
        &mut self,
        py: Python<'py>,
    ) -> PyResult<(String, Bound<'py, pyo3::types::PyBytes>, usize, Vec<String>)> {
        if !self.last_logged {
            if let (Some(log), Some(sim)) = (self.log.as_mut(), self.owned.sim.as_ref()) {
                log.push(sim.row());
                self.last_logged = true;
            }
        }
        let sim = self
            .owned
            .sim
            .take()
            .ok_or_else(|| PyRuntimeError::new_err("the simulation has been finished"))?;
        let result = sim.finish();
        let log = self
            .log
            .take()
            .unwrap_or_else(|| ColumnLog::with_capacity(0, self.loaded.scenario.csv_layout()));
        let rows = log.rows();
        let s = summary(&result, &self.loaded, self.log_every as usize, rows as u64);
        self.result = Some(result);
        let text = serde_json::to_string_pretty(&s).unwrap_or_default();
        Ok((text, log.to_bytes(py)?, rows, log.names()))
    }
}
