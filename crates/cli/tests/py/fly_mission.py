"""pymavlink uploads a mission about the vehicle's home, arms, starts it in autonomous mode,
sees MISSION_ITEM_REACHED for every item, and the vehicle land at home and disarm.

Usage: fly_mission.py [TIMEOUT_S] (default 300 s of wall time; run the vehicle faster than
real time to go quicker)."""
import math
import sys
import time

from mav_common import (arm, command, connect, fail, gcs_heartbeat, mavlink, passed, set_mode,
                        upload_mission, wait)

timeout = float(sys.argv[1]) if len(sys.argv) > 1 else 300.0
m, _ = connect()
gcs_heartbeat(m)
home = wait(m, "GLOBAL_POSITION_INT", 10.0)
lat, lon = home.lat, home.lon
# 10 m north, then 10 m east of that (1e-7 deg of latitude is 1.11 cm), then home and land.
dlat = int(round(10.0 / 1.113e-2))
dlon = int(round(10.0 / (1.113e-2 * math.cos(math.radians(lat * 1e-7)))))
rel = mavlink.MAV_FRAME_GLOBAL_RELATIVE_ALT
items = [
    dict(command=mavlink.MAV_CMD_NAV_TAKEOFF, frame=rel, x=lat, y=lon, z=5.0),
    dict(command=mavlink.MAV_CMD_NAV_WAYPOINT, frame=rel, x=lat + dlat, y=lon, z=5.0),
    dict(command=mavlink.MAV_CMD_NAV_WAYPOINT, frame=rel, x=lat + dlat, y=lon + dlon, z=5.0),
    dict(command=mavlink.MAV_CMD_NAV_RETURN_TO_LAUNCH, frame=mavlink.MAV_FRAME_MISSION,
         x=0, y=0, z=0.0),
]
if upload_mission(m, items) != mavlink.MAV_MISSION_ACCEPTED:
    fail("mission upload refused")
result, texts = arm(m)
if result != mavlink.MAV_RESULT_ACCEPTED:
    fail(f"arm: {result} {texts}")
result, texts = set_mode(m, "MISSION")
if result != mavlink.MAV_RESULT_ACCEPTED:
    fail(f"autonomous mode: {result} {texts}")
result, texts = command(m, mavlink.MAV_CMD_MISSION_START, [0, 0])
if result != mavlink.MAV_RESULT_ACCEPTED:
    fail(f"MISSION_START: {result} {texts}")

reached = set()
landed = False
disarmed = False
last_pos = None
deadline = time.monotonic() + timeout
while time.monotonic() < deadline and not (reached >= set(range(len(items))) and landed and disarmed):
    msg = m.recv_match(
        type=["MISSION_ITEM_REACHED", "EXTENDED_SYS_STATE", "HEARTBEAT", "GLOBAL_POSITION_INT"],
        blocking=True, timeout=1.0)
    if msg is None or msg.get_srcSystem() != 1:
        continue
    t = msg.get_type()
    if t == "MISSION_ITEM_REACHED":
        reached.add(msg.seq)
        print(f"reached {msg.seq}", flush=True)
    elif t == "GLOBAL_POSITION_INT":
        last_pos = msg
    elif reached >= set(range(len(items))):
        if t == "EXTENDED_SYS_STATE":
            landed = msg.landed_state == mavlink.MAV_LANDED_STATE_ON_GROUND
        elif t == "HEARTBEAT":
            disarmed = not msg.base_mode & mavlink.MAV_MODE_FLAG_SAFETY_ARMED
missing = set(range(len(items))) - reached
if missing:
    fail(f"items never reached: {sorted(missing)}")
if not landed or not disarmed:
    fail(f"after the mission: landed={landed} disarmed={disarmed}")
north = (last_pos.lat - lat) * 1.113e-2
east = (last_pos.lon - lon) * 1.113e-2 * math.cos(math.radians(lat * 1e-7))
if math.hypot(north, east) > 1.0 or abs(last_pos.relative_alt) > 500:
    fail(f"landed {north:.2f} m north, {east:.2f} m east, {last_pos.relative_alt} mm up of home")
passed("fly_mission")
