"""pymavlink sees the vehicle disarm itself as PX4 does: armed on the ground without taking off,
it disarms 10 s later (COM_DISARM_PRFLT); flown down to the ground by the pilot in ALTCTL (stick
descent, MANUAL_CONTROL), it disarms 2 s after touchdown (COM_DISARM_LAND), each with a
STATUSTEXT. Times are simulated time (ATTITUDE's time_boot_ms at 100 Hz; HEARTBEAT and
EXTENDED_SYS_STATE raised to 50 Hz with SET_MESSAGE_INTERVAL).
"""
import time

from mav_common import (arm, command, connect, fail, gcs_heartbeat, mavlink, passed, set_mode,
                        wait)

m, _ = connect()
gcs_heartbeat(m)
for msg_id, hz in [(mavlink.MAVLINK_MSG_ID_ATTITUDE, 100), (mavlink.MAVLINK_MSG_ID_HEARTBEAT, 50),
                   (mavlink.MAVLINK_MSG_ID_EXTENDED_SYS_STATE, 50)]:
    result, _ = command(m, mavlink.MAV_CMD_SET_MESSAGE_INTERVAL, [msg_id, 1e6 / hz])
    if result != mavlink.MAV_RESULT_ACCEPTED:
        fail(f"SET_MESSAGE_INTERVAL {msg_id}: {result}")

clock = {"ms": None}
texts = []


def pump(types, timeout, cond, what, sticks=None):
    """Reads messages (keeping the simulated clock and STATUSTEXTs) until `cond(msg)` holds for
    one of `types`; returns (msg, simulated time s). Sends `sticks` at about 50 Hz meanwhile."""
    deadline = time.monotonic() + timeout
    last_sticks = 0.0
    while time.monotonic() < deadline:
        if sticks is not None and time.monotonic() - last_sticks > 0.02:
            m.mav.manual_control_send(1, *sticks, 0)
            last_sticks = time.monotonic()
        msg = m.recv_match(blocking=True, timeout=0.02)
        if msg is None or msg.get_srcSystem() != 1:
            continue
        t = msg.get_type()
        if t == "ATTITUDE":
            clock["ms"] = msg.time_boot_ms
        elif t == "STATUSTEXT":
            texts.append(msg.text)
        if t in types and clock["ms"] is not None and cond(msg):
            return msg, clock["ms"] / 1000.0
    fail(f"timed out after {timeout} s waiting for {what}")


def armed(h):
    return bool(h.base_mode & mavlink.MAV_MODE_FLAG_SAFETY_ARMED)


# 1. Armed on the ground, never taking off.
result, t = arm(m)
if result != mavlink.MAV_RESULT_ACCEPTED:
    fail(f"arm: {result} {t}")
_, t_armed = pump(["HEARTBEAT"], 10.0, armed, "the armed heartbeat")
_, t_disarmed = pump(["HEARTBEAT"], 30.0, lambda h: not armed(h), "the pre-flight disarm")
preflight = t_disarmed - t_armed
if not 9.9 <= preflight <= 10.2:
    fail(f"disarmed {preflight:.2f} s after arming on the ground, expected 10 s")
if not any("no take-off within 10" in x for x in texts):
    fail(f"no STATUSTEXT for the pre-flight disarm: {texts}")

# 2. Take off to 3 m, then the pilot descends in ALTCTL to touchdown.
result, t = arm(m)
if result != mavlink.MAV_RESULT_ACCEPTED:
    fail(f"second arm: {result} {t}")
nan = float("nan")
result, t = command(m, mavlink.MAV_CMD_NAV_TAKEOFF, [0, 0, 0, nan, nan, nan, nan])
if result != mavlink.MAV_RESULT_ACCEPTED:
    fail(f"take-off: {result} {t}")
pump(["LOCAL_POSITION_NED"], 60.0, lambda p: p.z < -2.4, "the climb to 2.5 m")
centred = (0, 0, 500, 0)
pump(["HEARTBEAT"], 2.0, lambda h: True, "sticks", sticks=centred)
result, t = set_mode(m, "ALTCTL")
if result != mavlink.MAV_RESULT_ACCEPTED:
    fail(f"ALTCTL: {result} {t}")
down = (0, 0, 250, 0)  # throttle 0.25: a descent of about 0.56 m/s
_, t_touch = pump(["EXTENDED_SYS_STATE"], 60.0,
                  lambda s: s.landed_state == mavlink.MAV_LANDED_STATE_ON_GROUND,
                  "the touchdown", sticks=down)
_, t_off = pump(["HEARTBEAT"], 30.0, lambda h: not armed(h), "the disarm after landing",
                sticks=down)
after_landing = t_off - t_touch
if not 1.95 <= after_landing <= 2.2:
    fail(f"disarmed {after_landing:.2f} s after touchdown, expected 2 s")
if not any("disarmed after 2" in x for x in texts):
    fail(f"no STATUSTEXT for the disarm after landing: {texts}")
print(f"pre-flight disarm after {preflight:.2f} s; disarm {after_landing:.2f} s after touchdown",
      flush=True)
passed("auto_disarm")
