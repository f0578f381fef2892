"""pymavlink (its `development` dialect, which carries the standard modes messages) uses the
MAVLink standard modes protocol: REQUEST_MESSAGE AVAILABLE_MODES lists the 8 modes with PX4's
names, custom_mode values and standard modes; DO_SET_STANDARD_MODE POSITION_HOLD switches the
vehicle to POSCTL (HEARTBEAT, and CURRENT_MODE with standard mode POSITION_HOLD); ORBIT, a
standard mode the vehicle does not fly, is DENIED."""
from mav_common import command, connect, fail, gcs_heartbeat, mode_name, passed, wait

m, _ = connect(dialect="development")
from pymavlink.dialects.v20 import development as d  # noqa: E402

gcs_heartbeat(m)
result, _ = command(m, d.MAV_CMD_REQUEST_MESSAGE, [d.MAVLINK_MSG_ID_AVAILABLE_MODES, 0])
if result != d.MAV_RESULT_ACCEPTED:
    fail(f"REQUEST_MESSAGE AVAILABLE_MODES: {result}")
modes = {}
while len(modes) < 8:
    msg = wait(m, "AVAILABLE_MODES", 10.0, what="8 AVAILABLE_MODES")
    if msg.number_modes != 8:
        fail(f"number_modes {msg.number_modes}, expected 8")
    modes[msg.mode_index] = msg
if sorted(modes) != list(range(1, 9)):
    fail(f"mode indices {sorted(modes)}")
names = {m_.mode_name: m_ for m_ in modes.values()}
for name, std in [("POSCTL", d.MAV_STANDARD_MODE_POSITION_HOLD),
                  ("ALTCTL", d.MAV_STANDARD_MODE_ALTITUDE_HOLD),
                  ("AUTO.MISSION", d.MAV_STANDARD_MODE_MISSION),
                  ("AUTO.RTL", d.MAV_STANDARD_MODE_SAFE_RECOVERY),
                  ("AUTO.LAND", d.MAV_STANDARD_MODE_LAND),
                  ("AUTO.TAKEOFF", d.MAV_STANDARD_MODE_TAKEOFF),
                  ("MANUAL", d.MAV_STANDARD_MODE_NON_STANDARD)]:
    if name not in names:
        fail(f"no mode named {name}: {sorted(names)}")
    if names[name].standard_mode != std:
        fail(f"{name} has standard mode {names[name].standard_mode}, expected {std}")
if names["POSCTL"].custom_mode != 3 << 16:
    fail(f"POSCTL custom_mode {names['POSCTL'].custom_mode:#x}")

result, texts = command(m, d.MAV_CMD_DO_SET_STANDARD_MODE, [d.MAV_STANDARD_MODE_POSITION_HOLD])
if result != d.MAV_RESULT_ACCEPTED:
    fail(f"DO_SET_STANDARD_MODE POSITION_HOLD: {result} {texts}")
wait(m, "HEARTBEAT", 10.0, lambda h: mode_name(h) == "POSCTL", "HEARTBEAT in POSCTL")
cm = wait(m, "CURRENT_MODE", 10.0, lambda c: c.custom_mode == 3 << 16, "CURRENT_MODE POSCTL")
if cm.standard_mode != d.MAV_STANDARD_MODE_POSITION_HOLD:
    fail(f"CURRENT_MODE standard mode {cm.standard_mode}")
result, _ = command(m, d.MAV_CMD_DO_SET_STANDARD_MODE, [d.MAV_STANDARD_MODE_ORBIT])
if result != d.MAV_RESULT_DENIED:
    fail(f"DO_SET_STANDARD_MODE ORBIT: {result}, expected DENIED")
print(f"standard modes: {sorted(names)}", flush=True)
passed("standard_modes")
