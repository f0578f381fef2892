"""pymavlink sees the vehicle's heartbeat and its telemetry, at the rates it promises.

Rates are measured on the vehicle's own clock (time_boot_ms / time_usec), so the check holds
whatever the speed-up of the simulation.
"""
from mav_common import connect, fail, mavlink, mode_name, passed, wait

m, hb = connect()
if hb.type != mavlink.MAV_TYPE_QUADROTOR:
    fail(f"HEARTBEAT type {hb.type}, expected MAV_TYPE_QUADROTOR")
if hb.autopilot != mavlink.MAV_AUTOPILOT_PX4:
    fail(f"HEARTBEAT autopilot {hb.autopilot}, expected MAV_AUTOPILOT_PX4")
if not hb.base_mode & mavlink.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED:
    fail("base_mode without MAV_MODE_FLAG_CUSTOM_MODE_ENABLED")
if mode_name(hb) not in ("MANUAL", "ALTCTL", "POSCTL", "MISSION"):
    fail(f"custom_mode {hb.custom_mode} ({mode_name(hb)}) is not a PX4 mode supertwist flies")

wanted = ["ATTITUDE", "LOCAL_POSITION_NED", "GLOBAL_POSITION_INT", "SYS_STATUS",
          "GPS_RAW_INT", "VFR_HUD", "EXTENDED_SYS_STATE", "HEARTBEAT"]
stamps = {k: [] for k in wanted}
first_boot_ms = None
while True:
    msg = wait(m, wanted, 30.0)
    t = getattr(msg, "time_boot_ms", None)
    if t is not None:
        if first_boot_ms is None:
            first_boot_ms = t
        stamps[msg.get_type()].append(t)
    else:
        stamps[msg.get_type()].append(None)
    if first_boot_ms is not None and t is not None and t - first_boot_ms >= 3000:
        break

for k in wanted:
    if not stamps[k]:
        fail(f"no {k} received")
for k, minimum in [("ATTITUDE", 20.0), ("LOCAL_POSITION_NED", 10.0), ("GLOBAL_POSITION_INT", 10.0)]:
    ts = stamps[k]
    span = (ts[-1] - ts[0]) / 1000.0
    rate = (len(ts) - 1) / span if span > 0 else 0.0
    # 5 % allowance for the first and last period cut by the window.
    if rate < 0.95 * minimum:
        fail(f"{k} at {rate:.1f} Hz of vehicle time, expected >= {minimum} Hz")
    print(f"{k}: {rate:.1f} Hz", flush=True)

gp = wait(m, "GLOBAL_POSITION_INT", 10.0)
if not (-90e7 <= gp.lat <= 90e7 and -180e7 <= gp.lon <= 180e7) or (gp.lat == 0 and gp.lon == 0):
    fail(f"GLOBAL_POSITION_INT lat/lon {gp.lat}/{gp.lon} not a place")
passed("telemetry")
