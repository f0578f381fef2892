//! The flight modes as a ground station names them: PX4's `custom_mode` encoding (main mode in
//! bits 16–23, sub-mode in bits 24–31, as PX4's `px4_custom_mode.h` and PX4 SITL send it), which
//! MAVSDK, MAVProxy (pymavlink's `mode_string_v10`) and QGroundControl decode when HEARTBEAT says
//! MAV_AUTOPILOT_PX4.
//!
//! | PX4 mode      | main | sub | supertwist                                          |
//! |---------------|------|-----|-----------------------------------------------------|
//! | MANUAL        | 1    | 0   | manual                                              |
//! | ALTCTL        | 2    | 0   | altitude                                            |
//! | POSCTL        | 3    | 0   | gps_fixed                                           |
//! | AUTO.TAKEOFF  | 4    | 2   | autonomous, a one-item take-off mission             |
//! | AUTO.LOITER   | 4    | 3   | gps_fixed, holding where the mode was entered       |
//! | AUTO.MISSION  | 4    | 4   | autonomous, the uploaded mission                    |
//! | AUTO.RTL      | 4    | 5   | autonomous, a one-item return-to-launch mission     |
//! | AUTO.LAND     | 4    | 6   | autonomous, a one-item land mission                 |
//!
//! AUTO.READY (4/1) is accepted as AUTO.LOITER, as PX4 does.
//!
//! The MAVLink standard modes (AVAILABLE_MODES, CURRENT_MODE, DO_SET_STANDARD_MODE) name them
//! as PX4 does: POSCTL is POSITION_HOLD, ALTCTL ALTITUDE_HOLD, AUTO.MISSION MISSION, AUTO.RTL
//! SAFE_RECOVERY, AUTO.LAND LAND, AUTO.TAKEOFF TAKEOFF; MANUAL and AUTO.LOITER are
//! non-standard.

use supertwist_control::FlightMode;

/// PX4_CUSTOM_MAIN_MODE_MANUAL.
pub const MAIN_MANUAL: u8 = 1;
/// PX4_CUSTOM_MAIN_MODE_ALTCTL.
pub const MAIN_ALTCTL: u8 = 2;
/// PX4_CUSTOM_MAIN_MODE_POSCTL.
pub const MAIN_POSCTL: u8 = 3;
/// PX4_CUSTOM_MAIN_MODE_AUTO.
pub const MAIN_AUTO: u8 = 4;
/// PX4_CUSTOM_SUB_MODE_AUTO_READY.
pub const SUB_READY: u8 = 1;
/// PX4_CUSTOM_SUB_MODE_AUTO_TAKEOFF.
pub const SUB_TAKEOFF: u8 = 2;
/// PX4_CUSTOM_SUB_MODE_AUTO_LOITER.
pub const SUB_LOITER: u8 = 3;
/// PX4_CUSTOM_SUB_MODE_AUTO_MISSION.
pub const SUB_MISSION: u8 = 4;
/// PX4_CUSTOM_SUB_MODE_AUTO_RTL.
pub const SUB_RTL: u8 = 5;
/// PX4_CUSTOM_SUB_MODE_AUTO_LAND.
pub const SUB_LAND: u8 = 6;

/// A flight mode a ground station can name (see the module documentation for the mapping).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Px4Mode {
    /// MANUAL: the manual mode.
    Manual,
    /// ALTCTL: the altitude mode.
    Altctl,
    /// POSCTL: the GPS-fixed mode.
    Posctl,
    /// AUTO.TAKEOFF: climb to the take-off altitude and hold.
    AutoTakeoff,
    /// AUTO.LOITER: hold the current point (GPS fixed).
    AutoLoiter,
    /// AUTO.MISSION: the uploaded mission (autonomous).
    AutoMission,
    /// AUTO.RTL: climb to the return altitude, fly home and land.
    AutoRtl,
    /// AUTO.LAND: land where the vehicle is.
    AutoLand,
}

impl Px4Mode {
    /// Every mode, in custom_mode order.
    pub const ALL: [Px4Mode; 8] = [
        Px4Mode::Manual,
        Px4Mode::Altctl,
        Px4Mode::Posctl,
        Px4Mode::AutoTakeoff,
        Px4Mode::AutoLoiter,
        Px4Mode::AutoMission,
        Px4Mode::AutoRtl,
        Px4Mode::AutoLand,
    ];

    /// Main and sub mode numbers.
    pub const fn main_sub(self) -> (u8, u8) {
        match self {
            Px4Mode::Manual => (MAIN_MANUAL, 0),
            Px4Mode::Altctl => (MAIN_ALTCTL, 0),
            Px4Mode::Posctl => (MAIN_POSCTL, 0),
            Px4Mode::AutoTakeoff => (MAIN_AUTO, SUB_TAKEOFF),
            Px4Mode::AutoLoiter => (MAIN_AUTO, SUB_LOITER),
            Px4Mode::AutoMission => (MAIN_AUTO, SUB_MISSION),
            Px4Mode::AutoRtl => (MAIN_AUTO, SUB_RTL),
            Px4Mode::AutoLand => (MAIN_AUTO, SUB_LAND),
        }
    }

    /// HEARTBEAT / SET_MODE `custom_mode`: main mode << 16 | sub mode << 24.
    pub const fn custom_mode(self) -> u32 {
        let (main, sub) = self.main_sub();
        ((main as u32) << 16) | ((sub as u32) << 24)
    }

    /// The mode of a main and sub mode; the sub mode is ignored outside AUTO (PX4 does the
    /// same); AUTO with sub-mode 0 or READY is AUTO.LOITER. `None` for anything else.
    pub const fn from_main_sub(main: u8, sub: u8) -> Option<Self> {
        match (main, sub) {
            (MAIN_MANUAL, _) => Some(Px4Mode::Manual),
            (MAIN_ALTCTL, _) => Some(Px4Mode::Altctl),
            (MAIN_POSCTL, _) => Some(Px4Mode::Posctl),
            (MAIN_AUTO, 0 | SUB_READY | SUB_LOITER) => Some(Px4Mode::AutoLoiter),
            (MAIN_AUTO, SUB_TAKEOFF) => Some(Px4Mode::AutoTakeoff),
            (MAIN_AUTO, SUB_MISSION) => Some(Px4Mode::AutoMission),
            (MAIN_AUTO, SUB_RTL) => Some(Px4Mode::AutoRtl),
            (MAIN_AUTO, SUB_LAND) => Some(Px4Mode::AutoLand),
            _ => None,
        }
    }

    /// The mode of a `custom_mode` (see [`Px4Mode::custom_mode`]).
    pub const fn from_custom_mode(custom_mode: u32) -> Option<Self> {
        Self::from_main_sub((custom_mode >> 16) as u8, (custom_mode >> 24) as u8)
    }

    /// The name PX4 and QGroundControl show (`MANUAL`, `AUTO.MISSION`, ...).
    pub const fn name(self) -> &'static str {
        match self {
            Px4Mode::Manual => "MANUAL",
            Px4Mode::Altctl => "ALTCTL",
            Px4Mode::Posctl => "POSCTL",
            Px4Mode::AutoTakeoff => "AUTO.TAKEOFF",
            Px4Mode::AutoLoiter => "AUTO.LOITER",
            Px4Mode::AutoMission => "AUTO.MISSION",
            Px4Mode::AutoRtl => "AUTO.RTL",
            Px4Mode::AutoLand => "AUTO.LAND",
        }
    }

    /// MAV_STANDARD_MODE number (0 NON_STANDARD, 1 POSITION_HOLD, 4 ALTITUDE_HOLD,
    /// 5 SAFE_RECOVERY, 6 MISSION, 7 LAND, 8 TAKEOFF).
    pub const fn standard_mode(self) -> u8 {
        match self {
            Px4Mode::Manual | Px4Mode::AutoLoiter => 0,
            Px4Mode::Posctl => 1,
            Px4Mode::Altctl => 4,
            Px4Mode::AutoRtl => 5,
            Px4Mode::AutoMission => 6,
            Px4Mode::AutoLand => 7,
            Px4Mode::AutoTakeoff => 8,
        }
    }

    /// The mode of a MAV_STANDARD_MODE number; `None` for NON_STANDARD and the standard modes
    /// this vehicle has not (ORBIT, CRUISE).
    pub const fn from_standard_mode(standard: u8) -> Option<Self> {
        match standard {
            1 => Some(Px4Mode::Posctl),
            4 => Some(Px4Mode::Altctl),
            5 => Some(Px4Mode::AutoRtl),
            6 => Some(Px4Mode::AutoMission),
            7 => Some(Px4Mode::AutoLand),
            8 => Some(Px4Mode::AutoTakeoff),
            _ => None,
        }
    }

    /// An automatic mode (MAV_MODE_PROPERTY_AUTO_MODE: no pilot input is needed).
    pub const fn is_auto(self) -> bool {
        matches!(self.main_sub().0, MAIN_AUTO)
    }

    /// The controller mode that flies it.
    pub const fn flight_mode(self) -> FlightMode {
        match self {
            Px4Mode::Manual => FlightMode::Manual,
            Px4Mode::Altctl => FlightMode::Altitude,
            Px4Mode::Posctl | Px4Mode::AutoLoiter => FlightMode::GpsFixed,
            Px4Mode::AutoTakeoff | Px4Mode::AutoMission | Px4Mode::AutoRtl | Px4Mode::AutoLand => {
                FlightMode::Autonomous
            }
        }
    }

    /// The mode reported for the controller's `mode` while the link's last request was `task`
    /// (the AUTO sub-mode, or LOITER for a hold): the request's name when it is what the
    /// controller flies, otherwise the plain mapping (manual → MANUAL, altitude → ALTCTL,
    /// gps_fixed → POSCTL, autonomous → AUTO.MISSION). LOITER is also flown in autonomous mode
    /// (the hold at the end of a take-off, a DO_REPOSITION), so it names autonomous too.
    pub const fn reported(mode: FlightMode, task: Option<Px4Mode>) -> Self {
        if let Some(t) = task {
            let loiter_in_auto =
                matches!(t, Px4Mode::AutoLoiter) && mode as u8 == FlightMode::Autonomous as u8;
            if t.flight_mode() as u8 == mode as u8 || loiter_in_auto {
                return t;
            }
        }
        match mode {
            FlightMode::Manual => Px4Mode::Manual,
            FlightMode::Altitude => Px4Mode::Altctl,
            FlightMode::GpsFixed => Px4Mode::Posctl,
            FlightMode::Autonomous => Px4Mode::AutoMission,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn custom_mode_round_trips_and_matches_px4_sitl_numbers() {
        for m in Px4Mode::ALL {
            assert_eq!(Px4Mode::from_custom_mode(m.custom_mode()), Some(m));
        }
        // What PX4 SITL sends in AUTO.MISSION and POSCTL.
        assert_eq!(Px4Mode::AutoMission.custom_mode(), 0x0404_0000);
        assert_eq!(Px4Mode::Posctl.custom_mode(), 0x0003_0000);
        assert_eq!(Px4Mode::from_main_sub(4, 1), Some(Px4Mode::AutoLoiter));
        assert_eq!(Px4Mode::from_main_sub(5, 0), None);
        assert_eq!(Px4Mode::from_main_sub(4, 9), None);
        assert_eq!(Px4Mode::from_custom_mode(0), None);
    }

    #[test]
    fn reported_mode_follows_the_controller() {
        use FlightMode::*;
        assert_eq!(Px4Mode::reported(Manual, None), Px4Mode::Manual);
        assert_eq!(Px4Mode::reported(Autonomous, None), Px4Mode::AutoMission);
        assert_eq!(
            Px4Mode::reported(Autonomous, Some(Px4Mode::AutoRtl)),
            Px4Mode::AutoRtl
        );
        assert_eq!(
            Px4Mode::reported(GpsFixed, Some(Px4Mode::AutoLoiter)),
            Px4Mode::AutoLoiter
        );
        for m in Px4Mode::ALL {
            if m.standard_mode() != 0 {
                assert_eq!(Px4Mode::from_standard_mode(m.standard_mode()), Some(m));
            }
        }
        assert_eq!(Px4Mode::from_standard_mode(2), None, "no ORBIT");
        // A reposition or a finished take-off holds in autonomous mode: LOITER.
        assert_eq!(
            Px4Mode::reported(Autonomous, Some(Px4Mode::AutoLoiter)),
            Px4Mode::AutoLoiter
        );
        // Degraded to altitude while the request was RTL: ALTCTL.
        assert_eq!(
            Px4Mode::reported(Altitude, Some(Px4Mode::AutoRtl)),
            Px4Mode::Altctl
        );
    }
}
