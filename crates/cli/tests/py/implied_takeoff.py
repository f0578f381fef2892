"""pymavlink uploads a mission of one waypoint 20 m north at 10 m (no take-off item), arms on
the ground and starts it (MISSION_START): the vehicle climbs vertically over the launch point
(horizontal drift below 0.5 m until 95 % of the altitude, LOCAL_POSITION_NED at 50 Hz) and then
flies to the waypoint (MISSION_ITEM_REACHED 0), as PX4's implied take-off does."""
import math

from mav_common import (arm, command, connect, fail, gcs_heartbeat, mavlink, passed,
                        upload_mission, wait)

m, _ = connect()
gcs_heartbeat(m)
result, _ = command(m, mavlink.MAV_CMD_SET_MESSAGE_INTERVAL,
                    [mavlink.MAVLINK_MSG_ID_LOCAL_POSITION_NED, 20_000])
if result != mavlink.MAV_RESULT_ACCEPTED:
    fail(f"SET_MESSAGE_INTERVAL: {result}")
gp = wait(m, "GLOBAL_POSITION_INT", 10.0)
lat0, lon0 = gp.lat / 1e7, gp.lon / 1e7
wp = {
    "frame": mavlink.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT,
    "command": mavlink.MAV_CMD_NAV_WAYPOINT,
    "x": int(round((lat0 + 20.0 / 111_320.0) * 1e7)),
    "y": int(round(lon0 * 1e7)),
    "z": 10.0,
}
if upload_mission(m, [wp]) != mavlink.MAV_MISSION_ACCEPTED:
    fail("mission upload refused")
result, texts = arm(m)
if result != mavlink.MAV_RESULT_ACCEPTED:
    fail(f"arm: {result} {texts}")
result, texts = command(m, mavlink.MAV_CMD_MISSION_START, [0, 0])
if result != mavlink.MAV_RESULT_ACCEPTED:
    fail(f"mission start: {result} {texts}")
drift = 0.0
samples = 0
while True:
    p = wait(m, "LOCAL_POSITION_NED", 60.0, what="the climb")
    if -p.z >= 0.95 * 10.0:
        break
    drift = max(drift, math.hypot(p.x, p.y))
    samples += 1
if samples < 50:
    fail(f"only {samples} position samples during the climb")
if drift >= 0.5:
    fail(f"drifted {drift:.2f} m horizontally before 95 % of the take-off altitude")
wait(m, "MISSION_ITEM_REACHED", 60.0, lambda r: r.seq == 0, "the waypoint")
p = wait(m, "LOCAL_POSITION_NED", 5.0)
if math.hypot(p.x - 20.0, p.y) > 1.5 or abs(-p.z - 10.0) > 1.0:
    fail(f"waypoint reached at ({p.x:.1f}, {p.y:.1f}, {-p.z:.1f}) m NEU")
print(f"climbed with {drift:.3f} m of horizontal drift ({samples} samples), then reached "
      f"the waypoint", flush=True)
passed("implied_takeoff")
