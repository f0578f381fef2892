//! Missions for the autonomous mode: a fixed-capacity list of items (no allocation).

use crate::{math::vec_finite, Real, Vec3};

/// Largest number of items a mission holds on board. 256 items of ~48 bytes is 12 KiB, which fits
/// a Cortex-M4's RAM; ArduPilot's default EEPROM mission holds a few hundred.
pub const MAX_MISSION_ITEMS: usize = 256;

/// What a mission item does.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ItemKind {
    /// Climb vertically from the current horizontal position to `target.z` (MAV_CMD_NAV_TAKEOFF).
    Takeoff,
    /// Fly to `target` (MAV_CMD_NAV_WAYPOINT).
    Waypoint,
    /// Descend at `target.x`, `target.y` (current position if the item says so) to the ground and
    /// disarm (MAV_CMD_NAV_LAND).
    Land,
    /// Fly back above home at the current altitude, then land there (MAV_CMD_NAV_RETURN_TO_LAUNCH).
    ReturnToLaunch,
}

/// Heading behaviour of an item.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum YawSetting {
    /// Keep the heading the vehicle has when the item starts.
    Hold,
    /// Face the direction of travel (horizontal legs only; holds on vertical legs).
    FaceTravel,
    /// Turn to this heading, rad (ENU: 0 = east, counter-clockwise positive).
    Heading(Real),
}

/// One mission item, in local ENU metres about the home point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MissionItem {
    /// What the item does.
    pub kind: ItemKind,
    /// Target position, m (ENU, home-relative). For `Takeoff` only `z` is used.
    pub target: Vec3,
    /// Heading behaviour.
    pub yaw: YawSetting,
    /// Acceptance radius, m; `None` uses [`crate::Limits::acceptance_radius_m`].
    pub acceptance_radius_m: Option<Real>,
    /// Time to hold at the target once reached, s.
    pub hold_s: Real,
    /// Cruise speed for the leg to this item, m/s; `None` uses the configured cruise speed.
    pub speed_mps: Option<Real>,
}

impl MissionItem {
    /// A waypoint with the default radius, no hold, and the default speed.
    pub fn waypoint(x: Real, y: Real, z: Real, yaw: YawSetting) -> Self {
        Self {
            kind: ItemKind::Waypoint,
            target: Vec3::new(x, y, z),
            yaw,
            acceptance_radius_m: None,
            hold_s: 0.0,
            speed_mps: None,
        }
    }
}

/// Why a mission was not accepted.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MissionError {
    /// More than [`MAX_MISSION_ITEMS`] items.
    TooManyItems {
        /// How many were offered.
        count: usize,
    },
    /// An item holds a NaN or infinite number, or a negative radius, hold or speed.
    InvalidItem {
        /// Index of the offending item.
        index: usize,
    },
}

/// On-board mission storage: a fixed array, no allocation (see [`MAX_MISSION_ITEMS`]).
#[derive(Clone, Debug, PartialEq)]
pub struct MissionStore {
    items: [MissionItem; MAX_MISSION_ITEMS],
    len: usize,
}

const EMPTY_ITEM: MissionItem = MissionItem {
    kind: ItemKind::Waypoint,
    target: Vec3::new(0.0, 0.0, 0.0),
    yaw: YawSetting::Hold,
    acceptance_radius_m: None,
    hold_s: 0.0,
    speed_mps: None,
};

impl Default for MissionStore {
    fn default() -> Self {
        Self::new()
    }
}

impl MissionStore {
    /// An empty mission.
    pub const fn new() -> Self {
        Self {
            items: [EMPTY_ITEM; MAX_MISSION_ITEMS],
            len: 0,
        }
    }

    /// Checks a mission: at most [`MAX_MISSION_ITEMS`] items; every number finite; an acceptance
    /// radius and a speed, when given, strictly positive (0 would never be reached); a hold time
    /// not negative.
    pub fn validate(items: &[MissionItem]) -> Result<(), MissionError> {
        if items.len() > MAX_MISSION_ITEMS {
            return Err(MissionError::TooManyItems { count: items.len() });
        }
        for (index, it) in items.iter().enumerate() {
            let heading_ok = match it.yaw {
                YawSetting::Heading(h) => h.is_finite(),
                _ => true,
            };
            let radius_ok = it
                .acceptance_radius_m
                .is_none_or(|r| r.is_finite() && r > 0.0);
            let speed_ok = it.speed_mps.is_none_or(|v| v.is_finite() && v > 0.0);
            let hold_ok = it.hold_s.is_finite() && it.hold_s >= 0.0;
            if !(vec_finite(&it.target) && heading_ok && radius_ok && speed_ok && hold_ok) {
                return Err(MissionError::InvalidItem { index });
            }
        }
        Ok(())
    }

    /// Validates and copies `items`; on error the stored mission is left unchanged.
    pub fn set(&mut self, items: &[MissionItem]) -> Result<(), MissionError> {
        Self::validate(items)?;
        self.items[..items.len()].copy_from_slice(items);
        self.len = items.len();
        Ok(())
    }

    /// Empties the mission (the storage stays where it is).
    pub fn clear(&mut self) {
        self.len = 0;
    }

    /// The stored items.
    pub fn items(&self) -> &[MissionItem] {
        &self.items[..self.len]
    }

    /// Number of items.
    pub fn len(&self) -> usize {
        self.len
    }

    /// No items.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn validation_names_the_bad_item() {
        let mut items = [MissionItem::waypoint(0.0, 0.0, 5.0, YawSetting::Hold); 3];
        assert_eq!(MissionStore::validate(&items), Ok(()));
        items[1].hold_s = -1.0;
        assert_eq!(
            MissionStore::validate(&items),
            Err(MissionError::InvalidItem { index: 1 })
        );
        items[1].hold_s = 0.0;
        items[2].target.x = Real::NAN;
        assert_eq!(
            MissionStore::validate(&items),
            Err(MissionError::InvalidItem { index: 2 })
        );
        items[2].target.x = 0.0;
        items[0].acceptance_radius_m = Some(0.0);
        assert_eq!(
            MissionStore::validate(&items),
            Err(MissionError::InvalidItem { index: 0 })
        );
    }

    #[test]
    fn too_many_items_are_refused_and_the_old_mission_kept() {
        let mut store = MissionStore::new();
        let one = [MissionItem::waypoint(1.0, 2.0, 3.0, YawSetting::Hold)];
        store.set(&one).unwrap();
        let many = [one[0]; MAX_MISSION_ITEMS + 1];
        assert_eq!(
            store.set(&many),
            Err(MissionError::TooManyItems {
                count: MAX_MISSION_ITEMS + 1
            })
        );
        assert_eq!(store.items(), &one);
    }
}
