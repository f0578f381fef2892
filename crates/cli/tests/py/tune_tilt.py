"""pymavlink reads the vehicle's parameters (PARAM_REQUEST_LIST), tunes one in flight
(PARAM_SET LIM_TILT_DEG, the largest tilt reference), reads it back (PARAM_REQUEST_READ), and
sees the flight obey it: full right roll stick in manual mode banks to about the new limit, not
the old one.

Usage: tune_tilt.py [HOLD_S] (default 1 s of wall time per stick position)."""
import math
import sys
import time

from mav_common import arm, connect, fail, gcs_heartbeat, mavlink, passed, set_mode, wait

hold_s = float(sys.argv[1]) if len(sys.argv) > 1 else 1.0
m, _ = connect()
gcs_heartbeat(m)

# The whole list, every index once.
m.mav.param_request_list_send(1, 1)
values = {}
count = None
deadline = time.monotonic() + 20.0
while (count is None or len(values) < count) and time.monotonic() < deadline:
    p = m.recv_match(type="PARAM_VALUE", blocking=True, timeout=1.0)
    if p is None:
        continue
    count = p.param_count
    values[p.param_index] = (p.param_id, p.param_value)
if count is None or len(values) != count:
    fail(f"PARAM_REQUEST_LIST gave {len(values)} of {count} parameters")
names = {name: v for name, v in values.values()}
for want in ("STA_LAM_X", "STA_ALP_ROLL", "LIM_TILT_DEG", "LIM_CRUISE"):
    if want not in names:
        fail(f"{want} not among the parameters {sorted(names)}")
old = names["LIM_TILT_DEG"]
if abs(old - 35.0) > 1e-3:
    fail(f"LIM_TILT_DEG is {old}, expected the default 35")

result, texts = set_mode(m, "MANUAL")
if result != mavlink.MAV_RESULT_ACCEPTED:
    fail(f"manual mode: {result} {texts}")
result, texts = arm(m)
if result != mavlink.MAV_RESULT_ACCEPTED:
    fail(f"arm: {result} {texts}")


def hold(x, y, z, seconds):
    """Sticks at 25 Hz for `seconds` of wall time; the largest |roll| seen, rad."""
    top = 0.0
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        m.mav.manual_control_send(1, x, y, z, 0, 0)
        t_next = time.monotonic() + 0.04
        while time.monotonic() < t_next:
            a = m.recv_match(type="ATTITUDE", blocking=True, timeout=0.04)
            if a is not None:
                top = max(top, abs(a.roll))
    return top


hold(0, 0, 600, hold_s)  # airborne
before = hold(0, 1000, 600, hold_s)
hold(0, 0, 600, hold_s)
m.mav.param_set_send(1, 1, b"LIM_TILT_DEG", 10.0, mavlink.MAV_PARAM_TYPE_REAL32)
echo = wait(m, "PARAM_VALUE", 5.0, lambda p: p.param_id == "LIM_TILT_DEG", "the PARAM_SET echo")
if abs(echo.param_value - 10.0) > 1e-3:
    fail(f"PARAM_SET echo {echo.param_value}, expected 10")
m.mav.param_request_read_send(1, 1, b"LIM_TILT_DEG", -1)
back = wait(m, "PARAM_VALUE", 5.0, lambda p: p.param_id == "LIM_TILT_DEG", "PARAM_REQUEST_READ")
if abs(back.param_value - 10.0) > 1e-3:
    fail(f"read back {back.param_value}, expected 10")
after = hold(0, 1000, 600, hold_s)
hold(0, 0, 500, hold_s / 2)
print(f"bank before {math.degrees(before):.1f} deg, after {math.degrees(after):.1f} deg",
      flush=True)
if not math.radians(30) < before < math.radians(40):
    fail(f"full stick banked {math.degrees(before):.1f} deg with a 35 deg limit")
if not math.radians(7) < after < math.radians(13):
    fail(f"full stick banked {math.degrees(after):.1f} deg with a 10 deg limit")
passed("tune_tilt")
