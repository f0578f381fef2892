"""Steps per second of the steppable API: a 10 s hover (10,000 plant steps at dt = 1 ms), best
of 5. Run with the package installed: `python python/benches/steps_per_s.py`."""
import time, supertwist
sc = supertwist.Scenario({"sim": {"duration_s": 10.0, "initial_position_m": [0, 0, 2], "initial_mode": "gps_fixed"}})
hover = sc.hover_rotor_speed
def best(f, reps=5):
    out = []
    for _ in range(reps):
        sim = supertwist.Simulation(sc)
        t0 = time.perf_counter(); f(sim); dt = time.perf_counter() - t0
        assert sim.finished and sim.status == "completed"
        out.append(sim.steps / dt)
    return max(out)
def builtin_one_call(sim): sim.step(sim.steps)
def builtin_per_step(sim):
    step = sim.step
    for _ in range(sim.steps): step()
def cb(est, act): act[:] = hover
def fly(sim): sim.fly(cb)
w = [hover] * 4
def loop(sim):
    step = sim.step_with_rotor_commands
    for _ in range(sim.steps): step(w)
def loop_callback(sim):
    step = sim.step_with_rotor_commands; est = sim.estimate_array
    f = lambda e: w
    for _ in range(sim.steps): step(f(est))
def loop_dict(sim):
    step = sim.step_with_rotor_commands
    f = lambda e: w
    while step(f(sim.estimate)) is None:
        pass
def builtin_state_dict(sim):
    while sim.step() is None:
        _ = sim.state
for name, f in [("built-in controller, one step(n) call", builtin_one_call),
                ("built-in controller, step() per plant step", builtin_per_step),
                ("fly(callback), trivial callback per step", fly),
                ("Python loop: step_with_rotor_commands(w)", loop),
                ("Python loop: trivial policy(estimate) + step_with_rotor_commands", loop_callback),
                ("Python loop: trivial policy(sim.estimate dict) + step_with_rotor_commands", loop_dict),
                ("built-in controller, step() and the sim.state dict per step", builtin_state_dict)]:
    print(f"{name}: {best(f):,.0f} steps/s")
