"""pymavlink against a vehicle whose battery starts below the low level: SYS_STATUS shows the
battery and a failed pre-arm check (PREARM_CHECK present, not healthy), an arm command is
DENIED with the reason ("Preflight Fail: battery low"); armed with the force code, it takes off
to 5 m and flies 15 m north with DO_REPOSITION; when the battery reaches the critical level the
vehicle warns (STATUSTEXT "battery critical ... returning to launch"), switches to AUTO.RTL by
itself, lands within 1 m of home and disarms. BATTERY_STATUS's remaining charge falls on the way.
"""
import math
import time

from mav_common import (command, connect, fail, gcs_heartbeat, mavlink, mode_name, passed,
                        wait)

FORCE = 21196
m, _ = connect()
gcs_heartbeat(m)

st = wait(m, "SYS_STATUS", 10.0)
prearm = mavlink.MAV_SYS_STATUS_PREARM_CHECK
if not st.onboard_control_sensors_present & prearm:
    fail("SYS_STATUS does not report a pre-arm check")
if st.onboard_control_sensors_health & prearm:
    fail("pre-arm check healthy with a battery below the low level")
if not st.onboard_control_sensors_present & mavlink.MAV_SYS_STATUS_SENSOR_BATTERY:
    fail("SYS_STATUS does not report a battery")
if not 10 <= st.battery_remaining <= 14:
    fail(f"SYS_STATUS battery_remaining {st.battery_remaining} %, expected 14 %")
bat = wait(m, "BATTERY_STATUS", 10.0)
if bat.charge_state != mavlink.MAV_BATTERY_CHARGE_STATE_LOW:
    fail(f"BATTERY_STATUS charge state {bat.charge_state}, expected LOW")
start_remaining = bat.battery_remaining

result, texts = command(m, mavlink.MAV_CMD_COMPONENT_ARM_DISARM, [1])
if result != mavlink.MAV_RESULT_DENIED:
    fail(f"arm with a low battery: {result}, expected DENIED")
deadline = time.monotonic() + 5.0
while not any("Preflight Fail: battery low" in t for t in texts) and time.monotonic() < deadline:
    s = m.recv_match(type="STATUSTEXT", blocking=True, timeout=1.0)
    if s is not None:
        texts.append(s.text)
if not any("Preflight Fail: battery low" in t for t in texts):
    fail(f"no reason for the refused arm: {texts}")

result, texts = command(m, mavlink.MAV_CMD_COMPONENT_ARM_DISARM, [1, FORCE])
if result != mavlink.MAV_RESULT_ACCEPTED:
    fail(f"forced arm: {result} {texts}")
nan = float("nan")
result, texts = command(m, mavlink.MAV_CMD_NAV_TAKEOFF, [0, 0, 0, nan, nan, nan, nan])
if result != mavlink.MAV_RESULT_ACCEPTED:
    fail(f"take-off: {result} {texts}")
gp = wait(m, "GLOBAL_POSITION_INT", 10.0)
lat0, lon0 = gp.lat / 1e7, gp.lon / 1e7
wait(m, "GLOBAL_POSITION_INT", 60.0, lambda p: p.relative_alt > 2000, "the climb")
# 15 m north, 5 m above home (COMMAND_INT, frame GLOBAL_RELATIVE_ALT_INT).
lat = lat0 + 15.0 / 111_320.0
m.mav.command_int_send(1, 1, mavlink.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT,
                       mavlink.MAV_CMD_DO_REPOSITION, 0, 0, -1, 1, 0, nan,
                       int(round(lat * 1e7)), int(round(lon0 * 1e7)), 5.0)
ack = wait(m, "COMMAND_ACK", 10.0, lambda a: a.command == mavlink.MAV_CMD_DO_REPOSITION)
if ack.result != mavlink.MAV_RESULT_ACCEPTED:
    fail(f"reposition: {ack.result}")

# The critical level: a warning, then AUTO.RTL without being asked.
critical = wait(m, "STATUSTEXT", 120.0, lambda s: "battery critical" in s.text,
                "the critical battery warning")
if "returning to launch" not in critical.text:
    fail(f"critical battery warning without a return: {critical.text!r}")
if critical.severity > mavlink.MAV_SEVERITY_CRITICAL:
    fail(f"critical battery warning with severity {critical.severity}")
pos = wait(m, "LOCAL_POSITION_NED", 5.0)
if pos.x < 5.0:
    fail(f"the failsafe came {pos.x:.1f} m north of home: the test wanted it away from home")
wait(m, "HEARTBEAT", 10.0, lambda h: mode_name(h) == "RTL", "mode RTL after the warning")
wait(m, "EXTENDED_SYS_STATE", 120.0,
     lambda s: s.landed_state == mavlink.MAV_LANDED_STATE_ON_GROUND, "the landing")
wait(m, "HEARTBEAT", 30.0, lambda h: not h.base_mode & mavlink.MAV_MODE_FLAG_SAFETY_ARMED,
     "the disarm after landing")
gp = wait(m, "GLOBAL_POSITION_INT", 5.0)
north = (gp.lat / 1e7 - lat0) * 111_320.0
east = (gp.lon / 1e7 - lon0) * 111_320.0 * math.cos(math.radians(lat0))
if math.hypot(north, east) > 1.0:
    fail(f"landed {math.hypot(north, east):.2f} m from home")
bat = wait(m, "BATTERY_STATUS", 10.0)
if not bat.battery_remaining < start_remaining:
    fail(f"battery remaining {start_remaining} -> {bat.battery_remaining} %")
print(f"critical warning {critical.text!r} {pos.x:.1f} m north; landed "
      f"{math.hypot(north, east):.2f} m from home; battery {start_remaining} -> "
      f"{bat.battery_remaining} %", flush=True)
passed("low_battery_return")
