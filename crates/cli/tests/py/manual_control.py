"""pymavlink flies the vehicle with MANUAL_CONTROL in manual mode and sees the attitude follow
the sticks: roll right gives a positive roll, roll left a negative one, pitch forward a
negative (nose-down, NED) pitch.

The vehicle is expected airborne or able to take off on the throttle given (z = 600 of
0..1000, a little above mid-stick).

Usage: manual_control.py [HOLD_S] (default 2 s of wall time per stick position; run the
vehicle faster than real time to hold it longer in simulated time)."""
import sys
import time

from mav_common import arm, connect, fail, gcs_heartbeat, mavlink, passed, set_mode

m, _ = connect()
gcs_heartbeat(m)
result, texts = set_mode(m, "MANUAL")
if result != mavlink.MAV_RESULT_ACCEPTED:
    fail(f"manual mode: result {result} {texts}")
result, texts = arm(m)
if result != mavlink.MAV_RESULT_ACCEPTED:
    fail(f"arm: result {result} {texts}")


def hold(x, y, z, r, seconds):
    """Sends the sticks at 25 Hz for `seconds` of wall time; returns the ATTITUDE messages."""
    seen = []
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        m.mav.manual_control_send(1, x, y, z, r, 0)
        t_next = time.monotonic() + 0.04
        while time.monotonic() < t_next:
            msg = m.recv_match(type="ATTITUDE", blocking=True, timeout=0.04)
            if msg is not None:
                seen.append(msg)
    if not seen:
        fail("no ATTITUDE while sending MANUAL_CONTROL")
    return seen


hold_s = float(sys.argv[1]) if len(sys.argv) > 1 else 2.0
hold(0, 0, 600, 0, hold_s)
right = hold(0, 600, 600, 0, hold_s)
if max(a.roll for a in right) < 0.1:
    fail(f"roll right stick: max roll {max(a.roll for a in right):.3f} rad, expected > 0.1")
left = hold(0, -600, 600, 0, hold_s)
if min(a.roll for a in left) > -0.1:
    fail(f"roll left stick: min roll {min(a.roll for a in left):.3f} rad, expected < -0.1")
forward = hold(600, 0, 600, 0, hold_s)
if min(a.pitch for a in forward) > -0.1:
    fail(f"pitch forward stick: min pitch {min(a.pitch for a in forward):.3f} rad, expected < -0.1 (nose down)")
hold(0, 0, 500, 0, hold_s / 2)
passed("manual_control")
