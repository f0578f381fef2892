"""The steppable `supertwist.Simulation`: the built-in controller gives `run`'s flight; a
Python PD controller flies a 10 s hover through `step_with_rotor_commands` and `fly`; setpoints
fed to the shared stack, mode requests, missions and sticks act on the flight."""

import math

import numpy as np
import pytest

import supertwist

HOVER = {"name": "hover", "sim": {"duration_s": 10.0, "initial_position_m": [0.0, 0.0, 2.0]}}


def test_stepping_the_built_in_controller_is_run(tmp_path):
    sim = supertwist.Simulation(None, log_every=100)
    assert sim.step_index == 0 and sim.t == 0.0 and not sim.finished
    status = None
    while status is None:
        status = sim.step(997)  # not a divisor of the run: the last call is cut short
    assert status == "completed" and sim.finished and sim.step_index == sim.steps == 80000
    # Stepping a finished run does nothing (and logs nothing more).
    assert sim.step(5) == "completed" and sim.step_with_rotor_commands([0.0] * 4) == "completed"
    assert sim.step_index == 80000
    flight = sim.finish()
    ref = supertwist.run(None, log_every=100)
    drop = lambda m: {k: v for k, v in m.items() if k != "steps_per_s"}
    assert drop(flight.metrics) == drop(ref.metrics)
    assert flight.outcome == ref.outcome and flight.outcome["mission_complete"]
    for k in supertwist.LOG_COLUMNS:
        np.testing.assert_array_equal(flight.log[k], ref.log[k])


class PD:
    """A cascaded PD hover controller on the estimate, written from the model's equations:
    position PD -> desired accelerations -> roll/pitch (small angles at yaw 0) and thrust U1,
    attitude PD -> U2..U4, then the inverse of eq. (5) ("+" layout, docs/conventions.md)."""

    def __init__(self, scenario, target):
        v = scenario.to_dict()["vehicle"]
        self.m, self.g, self.d = v["mass"], v["gravity"], v["arm_length"]
        self.I = np.array([v["ixx"], v["iyy"], v["izz"]])
        self.b, self.c = v["thrust_coeff"], v["torque_coeff"]
        self.target = np.asarray(target, dtype=float)

    def __call__(self, est, out=None):
        p, vel, eul, rate = est[0:3], est[3:6], est[6:9], est[9:12]
        acc = 1.0 * (self.target - p) - 1.6 * vel
        pitch_ref = np.clip(acc[0] / self.g, -0.3, 0.3)
        roll_ref = np.clip(-acc[1] / self.g, -0.3, 0.3)
        u1 = self.m * (self.g + acc[2]) / (math.cos(eul[0]) * math.cos(eul[1]))
        ref = np.array([roll_ref, pitch_ref, 0.0])
        u = self.I * (16.0 * (ref - eul) - 8.0 * rate)
        s, r, q, y = u1, u[0] / self.d, u[1] / self.d, u[2] * self.b / self.c
        f = np.array([((s - y) / 2 - q) / 2, ((s + y) / 2 - r) / 2,
                      ((s - y) / 2 + q) / 2, ((s + y) / 2 + r) / 2])
        w = np.sqrt(np.maximum(f, 0.0) / self.b)
        if out is None:
            return w
        out[:] = w
        return None


def test_a_python_pd_controller_flies_a_hover_through_rotor_commands():
    sc = supertwist.Scenario(HOVER)
    sim = supertwist.Simulation(sc, initial_position=[0.5, -0.5, 1.5])
    ctrl = PD(sc, [0.0, 0.0, 2.0])
    est = sim.estimate_array
    status = None
    while status is None:
        status = sim.step_with_rotor_commands(ctrl(est))
    assert status == "completed" and sim.t == pytest.approx(10.0)
    s = sim.state
    assert np.linalg.norm(s["position"] - [0.0, 0.0, 2.0]) < 0.05
    assert np.linalg.norm(s["velocity"]) < 0.05
    assert max(abs(s["euler"][:2])) < 0.01
    flight = sim.finish()
    assert flight.status == "completed" and flight.outcome["ended_airborne"]


def test_fly_calls_the_controller_at_every_update_and_fills_its_action():
    sc = supertwist.Scenario({**HOVER, "sim": {**HOVER["sim"], "controller_every": 4}})
    sim = supertwist.Simulation(sc, initial_position=[-0.5, 0.5, 2.5])
    ctrl = PD(sc, [0.0, 0.0, 2.0])
    calls = []

    def controller(est, action):
        calls.append(sim.step_index)
        ctrl(est, action)

    assert sim.fly(controller) == "completed"
    assert calls == list(range(0, 10000, 4))
    assert np.linalg.norm(sim.state["position"] - [0.0, 0.0, 2.0]) < 0.05
    # A returned action works as well as a filled one; an exception stops the flight.
    sim = supertwist.Simulation(sc)
    assert sim.fly(lambda est, act: ctrl(est), steps=100) is None and sim.step_index == 100

    def boom(est, act):
        raise KeyError("policy")

    with pytest.raises(KeyError):
        sim.fly(boom)
    assert sim.step_index == 100


def test_the_live_arrays_are_views_updated_in_place():
    sim = supertwist.Simulation(HOVER)
    est, st = sim.estimate_array, sim.state_array
    assert est.shape == (len(supertwist.ESTIMATE_FIELDS),) and not est.flags.writeable
    assert st.shape == (len(supertwist.STATE_FIELDS),)
    z0 = st[2]
    sim.step_with_rotor_commands([0.0] * 4, 200)  # motors at omega_min: it falls
    assert sim.state_array is not None and st[2] < z0 and est[2] < z0
    assert st[12] == pytest.approx(sim.state["rotor_speed"][0])


def test_an_attitude_setpoint_through_the_shared_stack_holds_an_altitude():
    sim = supertwist.Simulation(HOVER)
    sim.set_attitude_setpoint(0.0, 0.0, 0.0, altitude_m=3.0)
    assert sim.step(5000) is None
    s = sim.state
    assert abs(s["position"][2] - 3.0) < 0.05 and max(abs(s["euler"][:2])) < 0.01
    # A pitch reference tilts the vehicle and moves it east (+x); thrust_n climbs.
    sim.set_attitude_setpoint(0.0, 0.1, 0.0, altitude_m=3.0)
    sim.step(1000)
    assert sim.state["euler"][1] == pytest.approx(0.1, abs=0.01)
    assert sim.state["velocity"][0] > 0.3
    sim.set_position_setpoint(1.0, 1.0, 2.0, 0.0)
    sim.step(3000)
    assert np.linalg.norm(sim.state["position"] - [1.0, 1.0, 2.0]) < 0.3
    sim.clear_setpoint()
    assert sim.step(10) is None


def test_a_mission_set_from_python_is_flown_in_autonomous_mode():
    sim = supertwist.Simulation({"sim": {"duration_s": 30.0}})  # landed at home, manual
    assert sim.state["on_ground"]
    sim.set_mission([{"kind": "takeoff", "z": 2.0},
                     {"kind": "waypoint", "x": 2.0, "y": 1.0, "z": 2.0},
                     {"kind": "land"}])
    sim.request_mode("autonomous")
    assert sim.step(30000) == "completed"
    assert sim.telemetry["mission_complete"]
    flight = sim.finish()
    assert flight.outcome["mission_complete"] and flight.outcome["landed"]
    assert any("autonomous" in s["to"] for s in flight.switches)


def test_sticks_fly_manual_mode_and_a_refused_mode_is_an_event():
    sim = supertwist.Simulation({"sim": {"duration_s": 5.0, "initial_position_m": [0, 0, 2]}})
    sim.request_mode("autonomous")  # no mission: refused
    sim.step()
    assert sim.mode == "manual"
    assert any("autonomous" in text for _, text in sim.events)
    sim.set_sticks(throttle=0.8)
    sim.step(1000)
    assert sim.state["velocity"][2] > 0.3
    sim.set_sticks()
    assert sim.telemetry["armed"] and sim.status == "completed" and sim.failure is None
