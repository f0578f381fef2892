"""MAVSDK (the native `mavsdk` 4.x binding) sees a healthy, armable vehicle with a battery that
drains, and flies it with `goto_location`: `health_all_ok` within 10 s of discovery (gyro, accel,
magnetometer, position, home, armable); `get_gps_global_origin` is home; `set_rate_battery`
(SET_MESSAGE_INTERVAL) is accepted; the 4S battery shows a plausible voltage; `arm`,
`set_takeoff_altitude(10)`, `takeoff` climbs to 10 ± 0.5 m; `goto_location` 15 m north and
10 m east arrives within 1 m in HOLD; the battery's remaining charge has fallen and it draws
current; `land` lands and the vehicle disarms.

Usage: mavsdk_health_battery_goto.py. Prints `PORT <n>` first; `PASS` or `FAIL: <why>` last.
"""
import math
import socket
import sys
import time


def fail(why):
    print(f"FAIL: {why}", flush=True)
    sys.exit(1)


def free_port():
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    s.bind(("127.0.0.1", 0))
    port = s.getsockname()[1]
    s.close()
    return port


from mavsdk import Mavsdk, Configuration, ComponentType  # noqa: E402
from mavsdk.plugins.action.action import Action  # noqa: E402
from mavsdk.plugins.telemetry.telemetry import FlightMode, Telemetry  # noqa: E402

port = free_port()
sdk = Mavsdk(Configuration.create_with_component_type(ComponentType.GROUND_STATION))
sdk.add_any_connection(f"udpin://127.0.0.1:{port}")
print(f"PORT {port}", flush=True)
system = sdk.first_autopilot(30.0)
if system is None:
    fail("no autopilot within 30 s")
found = time.monotonic()
action = Action(system)
telemetry = Telemetry(system)


def until(cond, timeout, what):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if cond():
            return
        time.sleep(0.05)
    p = telemetry.position()
    fail(f"timed out after {timeout} s waiting for {what} (mode {telemetry.flight_mode()}, "
         f"{p.relative_altitude_m:.2f} m above home, armed {telemetry.armed()})")


def call(f, what, tries=20):
    last = None
    for _ in range(tries):
        try:
            return f()
        except Exception as e:  # noqa: BLE001 - MAVSDK raises its own error types
            last = e
            time.sleep(0.5)
    fail(f"{what}: {last}")


until(telemetry.health_all_ok, 10, f"health_all_ok (health {telemetry.health()})")
print(f"health all ok after {time.monotonic() - found:.1f} s: {telemetry.health()}", flush=True)
home = telemetry.home()
origin = call(telemetry.get_gps_global_origin, "get_gps_global_origin")
if abs(origin.latitude_deg - home.latitude_deg) > 1e-6 or abs(
        origin.longitude_deg - home.longitude_deg) > 1e-6 or abs(
        origin.altitude_m - home.absolute_altitude_m) > 0.01:
    fail(f"GPS global origin {origin} is not home {home}")
call(lambda: telemetry.set_rate_battery(2.0), "set_rate_battery")
until(lambda: telemetry.battery().voltage_v > 0.0, 10, "a battery voltage")
b0 = telemetry.battery()
print(f"battery at start: {b0}", flush=True)
if not (14.0 < b0.voltage_v < 16.9):
    fail(f"battery {b0.voltage_v} V is not a 4S pack's")
if not (90.0 < b0.remaining_percent <= 100.0):
    fail(f"battery remaining {b0.remaining_percent} %, expected a full pack")

call(action.arm, "arm")
call(lambda: action.set_takeoff_altitude(10.0), "set_takeoff_altitude")
call(action.takeoff, "takeoff")
until(lambda: abs(telemetry.position().relative_altitude_m - 10.0) < 0.5
      and telemetry.flight_mode() == FlightMode.HOLD, 60, "take-off to 10 m, then HOLD")

dlat = 15.0 / 111_320.0
dlon = 10.0 / (111_320.0 * math.cos(math.radians(home.latitude_deg)))
lat, lon = home.latitude_deg + dlat, home.longitude_deg + dlon
alt_amsl = home.absolute_altitude_m + 10.0
call(lambda: action.goto_location(lat, lon, alt_amsl, float("nan")), "goto_location")


def distance():
    p = telemetry.position()
    n = (p.latitude_deg - lat) * 111_320.0
    e = (p.longitude_deg - lon) * 111_320.0 * math.cos(math.radians(home.latitude_deg))
    return math.sqrt(n * n + e * e + (p.absolute_altitude_m - alt_amsl) ** 2)


until(lambda: distance() < 1.0 and telemetry.velocity_ned().north_m_s ** 2 < 0.01,
      60, "arrival at the goto_location target")
if telemetry.flight_mode() != FlightMode.HOLD:
    fail(f"at the goto_location target in {telemetry.flight_mode()}, expected HOLD")
print(f"arrived within {distance():.2f} m of the goto_location target", flush=True)
b1 = telemetry.battery()
print(f"battery after flying: {b1}", flush=True)
if not b1.remaining_percent < b0.remaining_percent:
    fail(f"battery remaining did not fall: {b0.remaining_percent} -> {b1.remaining_percent} %")
if not (b1.current_battery_a > 5.0 and b1.voltage_v < b0.voltage_v):
    fail(f"in flight the battery draws {b1.current_battery_a} A at {b1.voltage_v} V")
call(action.land, "land")
until(lambda: not telemetry.in_air(), 120, "landing")
until(lambda: not telemetry.armed(), 30, "disarm after landing")
print("PASS mavsdk_health_battery_goto", flush=True)
sys.exit(0)
