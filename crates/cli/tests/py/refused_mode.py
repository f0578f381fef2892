"""pymavlink asks for a mode whose requirement is missing: the vehicle answers COMMAND_ACK
DENIED and tells the reason in STATUSTEXT.

Usage: refused_mode.py [MODE] [REASON]; defaults: MISSION (PX4's AUTO.MISSION, autonomous)
and "requires a mission" (the vehicle starts without a mission).
"""
import sys
import time

from mav_common import connect, fail, gcs_heartbeat, mavlink, mode_name, passed, set_mode

mode = sys.argv[1] if len(sys.argv) > 1 else "MISSION"
reason = sys.argv[2] if len(sys.argv) > 2 else "requires a mission"
m, hb = connect()
gcs_heartbeat(m)
result, texts = set_mode(m, mode)
if result != mavlink.MAV_RESULT_DENIED:
    fail(f"mode {mode}: COMMAND_ACK result {result}, expected MAV_RESULT_DENIED")
deadline = time.monotonic() + 5.0
while not any(reason in t for t in texts) and time.monotonic() < deadline:
    msg = m.recv_match(type="STATUSTEXT", blocking=True, timeout=1.0)
    if msg is not None:
        texts.append(msg.text)
told = [t for t in texts if reason in t and "refused" in t]
if len(told) != 1:
    fail(f"expected one STATUSTEXT with 'refused' and {reason!r}; saw {texts}")
# The vehicle stays in its mode.
hb2 = m.wait_heartbeat(timeout=5)
if hb2 is None or mode_name(hb2) == mode:
    fail("the refused mode became active")
passed("refused_mode")
