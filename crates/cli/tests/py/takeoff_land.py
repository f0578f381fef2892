"""pymavlink flies the vehicle with commands alone: REQUEST_MESSAGE gives AUTOPILOT_VERSION;
NAV_TAKEOFF while disarmed is denied with a reason; after arming, NAV_TAKEOFF to 3 m above home
(COMMAND_LONG's param7 is AMSL, as PX4 reads it) climbs to 3 m in autonomous mode; NAV_LAND
lands it where it is and it disarms."""
import time

from mav_common import (arm, command, connect, fail, gcs_heartbeat, mavlink, mode_name, passed,
                        wait)

m, _ = connect()
gcs_heartbeat(m)
result, _ = command(m, mavlink.MAV_CMD_REQUEST_MESSAGE,
                    [mavlink.MAVLINK_MSG_ID_AUTOPILOT_VERSION])
if result != mavlink.MAV_RESULT_ACCEPTED:
    fail(f"REQUEST_MESSAGE: {result}")
v = wait(m, "AUTOPILOT_VERSION", 5.0)
if not v.capabilities & mavlink.MAV_PROTOCOL_CAPABILITY_MISSION_INT:
    fail(f"capabilities {v.capabilities:#x} lack MISSION_INT")

nan = float("nan")
gp = wait(m, "GLOBAL_POSITION_INT", 10.0)
target_amsl = (gp.alt - gp.relative_alt) / 1000.0 + 3.0
result, texts = command(m, mavlink.MAV_CMD_NAV_TAKEOFF, [0, 0, 0, nan, nan, nan, target_amsl])
if result != mavlink.MAV_RESULT_DENIED:
    fail(f"take-off while disarmed: {result}, expected DENIED")
deadline = time.monotonic() + 5.0
while not any("arm first" in t for t in texts) and time.monotonic() < deadline:
    s = m.recv_match(type="STATUSTEXT", blocking=True, timeout=1.0)
    if s is not None:
        texts.append(s.text)
if not any("arm first" in t for t in texts):
    fail(f"no reason for the refused take-off: {texts}")

result, texts = arm(m)
if result != mavlink.MAV_RESULT_ACCEPTED:
    fail(f"arm: {result} {texts}")
result, texts = command(m, mavlink.MAV_CMD_NAV_TAKEOFF, [0, 0, 0, nan, nan, nan, target_amsl])
if result != mavlink.MAV_RESULT_ACCEPTED:
    fail(f"take-off: {result} {texts}")
wait(m, "GLOBAL_POSITION_INT", 60.0, lambda p: abs(p.relative_alt - 3000) < 150,
     "the climb to 3 m")
hb = wait(m, "HEARTBEAT", 5.0)
if mode_name(hb) not in ("TAKEOFF", "LOITER"):
    fail(f"taking off in mode {mode_name(hb)}, expected TAKEOFF (then LOITER)")
result, texts = command(m, mavlink.MAV_CMD_NAV_LAND, [0, 0, 0, nan, nan, nan, 0])
if result != mavlink.MAV_RESULT_ACCEPTED:
    fail(f"land: {result} {texts}")
wait(m, "EXTENDED_SYS_STATE", 60.0,
     lambda s: s.landed_state == mavlink.MAV_LANDED_STATE_ON_GROUND, "the landing")
wait(m, "HEARTBEAT", 10.0, lambda h: not h.base_mode & mavlink.MAV_MODE_FLAG_SAFETY_ARMED,
     "the disarm after landing")
passed("takeoff_land")
