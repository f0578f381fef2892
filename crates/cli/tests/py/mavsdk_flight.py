"""MAVSDK (the native `mavsdk` 4.x binding) flies supertwist as it flies PX4: uploads a
3-waypoint MissionPlan with `speed_m_s`, arms, `start_mission`, watches the progress reach the
end, `return_to_launch`s and checks the landing is within 1 m of home; then `takeoff` to a set
altitude and `land`. The flight mode must never be UNKNOWN.

Usage: mavsdk_flight.py. Prints `PORT <n>` (a free UDP port it listens on) first; `PASS` or
`FAIL: <why>` last. Timeouts are protocol timeouts in wall-clock seconds.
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
from mavsdk.plugins.mission.mission import Mission, MissionItem, MissionPlan  # noqa: E402
from mavsdk.plugins.telemetry.telemetry import FlightMode, Telemetry  # noqa: E402

port = free_port()
sdk = Mavsdk(Configuration.create_with_component_type(ComponentType.GROUND_STATION))
result = sdk.add_any_connection(f"udpin://127.0.0.1:{port}")
print(f"PORT {port}", flush=True)
system = sdk.first_autopilot(30.0)
if system is None:
    fail("no autopilot within 30 s")
action = Action(system)
mission = Mission(system)
telemetry = Telemetry(system)

modes_seen = set()


def until(cond, timeout, what):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        modes_seen.add(telemetry.flight_mode())
        if cond():
            return
        time.sleep(0.05)
    fail(f"timed out after {timeout} s waiting for {what}")


def call(f, what, tries=20):
    """Calls a blocking MAVSDK request, retrying while the vehicle is not ready."""
    last = None
    for _ in range(tries):
        try:
            return f()
        except Exception as e:  # noqa: BLE001 - MAVSDK raises its own error types
            last = e
            time.sleep(0.5)
    fail(f"{what}: {last}")


until(lambda: telemetry.home().latitude_deg == telemetry.home().latitude_deg, 20, "home")
home = telemetry.home()
until(lambda: telemetry.flight_mode() != FlightMode.UNKNOWN, 10, "a known flight mode")

# A 3-waypoint mission 20 m east and north of home, at 10 m, 3 m/s.
dlat = 20.0 / 111_320.0
dlon = 20.0 / (111_320.0 * math.cos(math.radians(home.latitude_deg)))
points = [(dlat, 0.0), (dlat, dlon), (0.0, dlon)]
items = [
    MissionItem(
        latitude_deg=home.latitude_deg + a,
        longitude_deg=home.longitude_deg + b,
        relative_altitude_m=10.0,
        speed_m_s=3.0,
        is_fly_through=True,
        gimbal_pitch_deg=float("nan"),
        gimbal_yaw_deg=float("nan"),
        camera_action=MissionItem.CameraAction.NONE,
        loiter_time_s=float("nan"),
        camera_photo_interval_s=float("nan"),
        acceptance_radius_m=1.0,
        yaw_deg=float("nan"),
        camera_photo_distance_m=float("nan"),
        vehicle_action=MissionItem.VehicleAction.NONE,
    )
    for a, b in points
]
plan = MissionPlan(mission_items=items)
call(lambda: mission.upload_mission(plan), "upload_mission")
call(action.arm, "arm")
call(mission.start_mission, "start_mission")
until(lambda: telemetry.flight_mode() == FlightMode.MISSION, 10, "flight mode MISSION")
until(mission.is_mission_finished, 240, "the mission to finish")
progress = mission.mission_progress()
if progress.current != progress.total or progress.total != 3:
    fail(f"mission progress {progress.current}/{progress.total}, expected 3/3")
call(action.return_to_launch, "return_to_launch")
until(
    lambda: telemetry.flight_mode() == FlightMode.RETURN_TO_LAUNCH,
    10,
    "flight mode RETURN_TO_LAUNCH",
)
until(lambda: not telemetry.in_air(), 240, "landing after return_to_launch")
pos = telemetry.position()
north = (pos.latitude_deg - home.latitude_deg) * 111_320.0
east = (pos.longitude_deg - home.longitude_deg) * 111_320.0 * math.cos(
    math.radians(home.latitude_deg)
)
if math.hypot(north, east) > 1.0:
    fail(f"landed {math.hypot(north, east):.2f} m from home")
print(f"landed {math.hypot(north, east):.2f} m from home", flush=True)

# Take-off to a set altitude, then land.
until(lambda: not telemetry.armed(), 30, "disarm after landing")
call(lambda: action.set_takeoff_altitude(6.0), "set_takeoff_altitude")
call(action.arm, "arm for take-off")
call(action.takeoff, "takeoff")
until(
    lambda: abs(telemetry.position().relative_altitude_m - 6.0) < 0.5
    and telemetry.flight_mode() in (FlightMode.TAKEOFF, FlightMode.HOLD),
    60,
    "take-off to 6 m",
)
call(action.land, "land")
until(lambda: not telemetry.in_air(), 120, "landing")
if FlightMode.UNKNOWN in modes_seen:
    fail(f"flight mode UNKNOWN seen: {sorted(m.name for m in modes_seen)}")
print(f"modes seen: {sorted(m.name for m in modes_seen)}", flush=True)
print("PASS mavsdk_flight", flush=True)
sys.exit(0)
