"""Shared helpers of supertwist's pymavlink real-client tests.

Every script listens with `udpin:127.0.0.1:0` (a free port), prints `PORT <n>` on its first
line, and waits for the vehicle (started by the Rust test with `--gcs udp:127.0.0.1:<n>`) to
talk. Any failed expectation prints `FAIL: <why>` and exits with status 1; success prints
`PASS <script>` and exits 0. Timeouts are protocol timeouts, generous on purpose: the scripts
never judge speed.
"""
import math
import os
import sys
import time

os.environ.setdefault("MAVLINK20", "1")  # speak MAVLink 2, as the vehicle does
from pymavlink import mavutil  # noqa: E402

mavlink = mavutil.mavlink


def fail(why):
    print(f"FAIL: {why}", flush=True)
    sys.exit(1)


def passed(name):
    print(f"PASS {name}", flush=True)
    sys.exit(0)


def connect(timeout=30.0, dialect="common"):
    """Listens on a free UDP port, prints it, and waits for the vehicle's heartbeat."""
    m = mavutil.mavlink_connection(
        "udpin:127.0.0.1:0", source_system=255, source_component=190, dialect=dialect
    )
    port = m.port.getsockname()[1]
    print(f"PORT {port}", flush=True)
    hb = m.wait_heartbeat(timeout=timeout)
    if hb is None:
        fail(f"no HEARTBEAT within {timeout} s")
    if (hb.get_srcSystem(), hb.get_srcComponent()) != (1, 1):
        fail(f"heartbeat from {hb.get_srcSystem()}/{hb.get_srcComponent()}, expected 1/1")
    if hb.get_msgbuf()[0] != 0xFD:
        fail("the vehicle's HEARTBEAT is not a MAVLink 2 frame")
    m.target_system, m.target_component = 1, 1
    return m, hb


def gcs_heartbeat(m):
    m.mav.heartbeat_send(mavlink.MAV_TYPE_GCS, mavlink.MAV_AUTOPILOT_INVALID, 0, 0, 0)


def wait(m, types, timeout, cond=None, what=None):
    """The first message of one of `types` for which `cond` holds, or FAIL."""
    deadline = time.monotonic() + timeout
    while True:
        left = deadline - time.monotonic()
        if left <= 0:
            fail(f"timed out after {timeout} s waiting for {what or types}")
        msg = m.recv_match(type=types, blocking=True, timeout=min(left, 1.0))
        if msg is None:
            continue
        if msg.get_srcSystem() != 1:
            continue
        if cond is None or cond(msg):
            return msg


def command(m, cmd, params, timeout=10.0):
    """Sends COMMAND_LONG and returns (result, statustexts seen meanwhile)."""
    p = list(params) + [0.0] * (7 - len(params))
    m.mav.command_long_send(1, 1, cmd, 0, *p)
    texts = []
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        msg = m.recv_match(type=["COMMAND_ACK", "STATUSTEXT"], blocking=True, timeout=1.0)
        if msg is None:
            continue
        if msg.get_type() == "STATUSTEXT":
            texts.append(msg.text)
        elif msg.command == cmd:
            return msg.result, texts
    fail(f"no COMMAND_ACK for command {cmd} within {timeout} s")


def set_mode(m, name, timeout=10.0):
    """DO_SET_MODE with the PX4 mode `name` as pymavlink maps it for a MAV_AUTOPILOT_PX4
    vehicle (MANUAL, ALTCTL, POSCTL, MISSION, LOITER, RTL, LAND, TAKEOFF)."""
    mapping = m.mode_mapping()
    if not mapping or name not in mapping:
        fail(f"pymavlink has no PX4 mode {name!r} for this vehicle: {mapping}")
    base, main, sub = mapping[name]
    return command(m, mavlink.MAV_CMD_DO_SET_MODE, [base, main, sub], timeout)


def mode_name(hb):
    """The mode of a HEARTBEAT as pymavlink (and MAVProxy) name it."""
    return mavutil.mode_string_v10(hb)


def arm(m, timeout=10.0):
    return command(m, mavlink.MAV_CMD_COMPONENT_ARM_DISARM, [1], timeout)


def upload_mission(m, items, timeout=30.0):
    """Uploads `items` (dicts of MISSION_ITEM_INT fields) answering MISSION_REQUEST_INT (or
    the legacy MISSION_REQUEST) until MISSION_ACK; returns the ack type."""
    m.mav.mission_count_send(1, 1, len(items), mavlink.MAV_MISSION_TYPE_MISSION)
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        msg = m.recv_match(
            type=["MISSION_REQUEST_INT", "MISSION_REQUEST", "MISSION_ACK"],
            blocking=True,
            timeout=1.0,
        )
        if msg is None:
            continue
        if msg.get_type() == "MISSION_ACK":
            return msg.type
        it = items[msg.seq]
        m.mav.mission_item_int_send(
            1, 1, msg.seq, it["frame"], it["command"], 0, 1,
            it.get("param1", 0.0), it.get("param2", 0.0), it.get("param3", 0.0),
            it.get("param4", float("nan")), it["x"], it["y"], it["z"],
            mavlink.MAV_MISSION_TYPE_MISSION,
        )
    fail("mission upload: no MISSION_ACK")


def download_mission(m, timeout=30.0):
    """Downloads the mission with MISSION_REQUEST_LIST / MISSION_REQUEST_INT; returns the
    MISSION_ITEM_INT messages."""
    m.mav.mission_request_list_send(1, 1, mavlink.MAV_MISSION_TYPE_MISSION)
    count = wait(m, "MISSION_COUNT", timeout).count
    items = []
    for seq in range(count):
        for _attempt in range(5):
            m.mav.mission_request_int_send(1, 1, seq, mavlink.MAV_MISSION_TYPE_MISSION)
            msg = m.recv_match(type="MISSION_ITEM_INT", blocking=True, timeout=2.0)
            if msg is not None and msg.seq == seq:
                items.append(msg)
                break
        else:
            fail(f"mission download: no item {seq}")
    m.mav.mission_ack_send(1, 1, mavlink.MAV_MISSION_ACCEPTED, mavlink.MAV_MISSION_TYPE_MISSION)
    return items


def same_float(a, b):
    return (math.isnan(a) and math.isnan(b)) or a == b
