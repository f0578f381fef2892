//! The one place where the simulator's frames meet the ground station's.
//!
//! Inside supertwist everything is **ENU** (x east, y north, z up) with a **FLU** body (x forward,
//! y left, z up), see `docs/conventions.md`. MAVLink and PX4's ULog speak **NED** (x north, y east,
//! z down) with an **FRD** body (x forward, y right, z down). Every conversion between the two
//! lives here and nowhere else, together with geodetic ↔ local conversions about the home point
//! on the WGS84 ellipsoid (crate `map_3d`).
//!
//! Relations (derived in the tests below from the rotation matrices):
//! - position and velocity: (n, e, d) = (y, x, −z);
//! - body vectors and body rates: (x, y, z)_FRD = (x, −y, −z)_FLU;
//! - Euler angles (Z-Y-X in both frames): φ_NED = φ_ENU, θ_NED = −θ_ENU, ψ_NED = π/2 − ψ_ENU
//!   (ψ_ENU is counter-clockwise from east, ψ_NED clockwise from north);
//! - R_NED/FRD = T · R_ENU/FLU · B with T the ENU→NED axis swap and B = diag(1, −1, −1).
//!
//! Altitudes: the ellipsoid height of WGS84 is used as "AMSL" (there is no geoid model here).
//! The difference between the two (the geoid undulation, up to ±100 m) is a constant offset at a
//! given place, so it cancels in every home-relative quantity the vehicle flies by.

use std::f64::consts::{FRAC_PI_2, PI};

/// A 3-vector of f64 (m, m/s, rad or rad/s, as the function says).
pub type V3 = [f64; 3];

/// Wraps an angle into (−π, π], rad.
pub fn wrap_pi(a: f64) -> f64 {
    if !a.is_finite() {
        return a;
    }
    let mut w = a % (2.0 * PI);
    if w <= -PI {
        w += 2.0 * PI;
    } else if w > PI {
        w -= 2.0 * PI;
    }
    w
}

/// World vector ENU → NED: (e, n, u) ↦ (n, e, −u). Position in m or velocity in m/s.
pub fn enu_to_ned(v: V3) -> V3 {
    [v[1], v[0], -v[2]]
}

/// World vector NED → ENU: (n, e, d) ↦ (e, n, −d).
pub fn ned_to_enu(v: V3) -> V3 {
    [v[1], v[0], -v[2]]
}

/// Body vector FLU → FRD: (x, y, z) ↦ (x, −y, −z). Also body rates (p, q, r), rad/s.
pub fn flu_to_frd(v: V3) -> V3 {
    [v[0], -v[1], -v[2]]
}

/// Body vector FRD → FLU (the same map: it is its own inverse).
pub fn frd_to_flu(v: V3) -> V3 {
    flu_to_frd(v)
}

/// Euler angles (φ, θ, ψ) of the ENU/FLU convention → (roll, pitch, yaw) of NED/FRD, rad.
/// Yaw is wrapped into (−π, π] (PX4 and MAVLink convention).
pub fn euler_enu_to_ned(euler: V3) -> V3 {
    [euler[0], -euler[1], wrap_pi(FRAC_PI_2 - euler[2])]
}

/// Euler angles of NED/FRD → ENU/FLU, rad, yaw wrapped into (−π, π].
pub fn euler_ned_to_enu(euler_ned: V3) -> V3 {
    [
        euler_ned[0],
        -euler_ned[1],
        wrap_pi(FRAC_PI_2 - euler_ned[2]),
    ]
}

/// Heading in the ENU convention (rad, counter-clockwise from east) → NED yaw (rad, clockwise
/// from north), wrapped into (−π, π].
pub fn yaw_enu_to_ned(psi_enu: f64) -> f64 {
    wrap_pi(FRAC_PI_2 - psi_enu)
}

/// NED yaw (rad, clockwise from north) → ENU heading (rad, counter-clockwise from east).
pub fn yaw_ned_to_enu(yaw_ned: f64) -> f64 {
    wrap_pi(FRAC_PI_2 - yaw_ned)
}

/// Compass heading in degrees [0, 360) of an ENU heading (rad): what VFR_HUD and
/// GLOBAL_POSITION_INT call `heading`/`hdg`.
pub fn compass_deg(psi_enu: f64) -> f64 {
    let d = yaw_enu_to_ned(psi_enu).to_degrees();
    let d = if d < 0.0 { d + 360.0 } else { d };
    if d >= 360.0 {
        0.0
    } else {
        d
    }
}

/// Hamilton quaternion [w, x, y, z] of the Z-Y-X Euler angles (roll, pitch, yaw) in one frame:
/// q = q_z(yaw) ⊗ q_y(pitch) ⊗ q_x(roll), rotating body vectors into the world frame.
pub fn quat_from_euler(euler: V3) -> [f64; 4] {
    let (sr, cr) = (0.5 * euler[0]).sin_cos();
    let (sp, cp) = (0.5 * euler[1]).sin_cos();
    let (sy, cy) = (0.5 * euler[2]).sin_cos();
    [
        cr * cp * cy + sr * sp * sy,
        sr * cp * cy - cr * sp * sy,
        cr * sp * cy + sr * cp * sy,
        cr * cp * sy - sr * sp * cy,
    ]
}

/// Attitude quaternion [w, x, y, z] in NED/FRD (PX4's `vehicle_attitude.q`, MAVLink's
/// ATTITUDE_QUATERNION) of the ENU/FLU Euler angles (φ, θ, ψ), rad. The scalar part is made
/// non-negative (the same rotation; PX4 does not require it, it only makes output stable).
pub fn quat_ned_from_euler_enu(euler: V3) -> [f64; 4] {
    let q = quat_from_euler(euler_enu_to_ned(euler));
    if q[0] < 0.0 {
        [-q[0], -q[1], -q[2], -q[3]]
    } else {
        q
    }
}

/// Body rates Ω = (p, q, r) in FLU of the Euler angles and Euler-angle rates, rad/s:
/// Ω = M(Θ) Θ̇ with M of eq. (2).
pub fn body_rates_flu(euler: V3, euler_rate: V3) -> V3 {
    body_rates_flu_of_sin_cos(euler[0].sin_cos(), euler[1].sin_cos(), euler_rate)
}

/// [`body_rates_flu`] from the (sin, cos) pairs of φ and θ (as `f64::sin_cos` gives them), for
/// a caller that has them already: the same rates, bit for bit.
pub fn body_rates_flu_of_sin_cos(phi: (f64, f64), theta: (f64, f64), euler_rate: V3) -> V3 {
    let ((sphi, cphi), (sth, cth)) = (phi, theta);
    [
        euler_rate[0] - sth * euler_rate[2],
        cphi * euler_rate[1] + cth * sphi * euler_rate[2],
        -sphi * euler_rate[1] + cth * cphi * euler_rate[2],
    ]
}

/// Body rates in FRD (MAVLink ATTITUDE rollspeed/pitchspeed/yawspeed, PX4
/// `vehicle_angular_velocity.xyz`) of ENU/FLU Euler angles and their rates, rad/s.
pub fn body_rates_frd(euler: V3, euler_rate: V3) -> V3 {
    flu_to_frd(body_rates_flu(euler, euler_rate))
}

/// A geodetic point on WGS84.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GeoPoint {
    /// Latitude, degrees, −90..90 (north positive).
    pub lat_deg: f64,
    /// Longitude, degrees, −180..180 (east positive).
    pub lon_deg: f64,
    /// Altitude, m, WGS84 ellipsoid height used as AMSL (see the module doc).
    pub alt_m: f64,
}

impl GeoPoint {
    /// PX4 SITL's default home (Zurich, Irchel park: 47.397742° N, 8.545594° E, 488 m), a
    /// documented choice so that logs and ground stations show a familiar place.
    pub const DEFAULT_HOME: GeoPoint = GeoPoint {
        lat_deg: 47.397742,
        lon_deg: 8.545594,
        alt_m: 488.0,
    };

    /// Checks that the point is usable as a home or a waypoint: finite, latitude within
    /// ±90° (poles excluded: the local frame is undefined there), longitude within ±180°,
    /// altitude within ±20 km of sea level. Returns a short reason on failure.
    pub fn validate(&self) -> Result<(), String> {
        if !self.lat_deg.is_finite() || self.lat_deg.abs() >= 90.0 {
            return Err(format!(
                "latitude {} deg: expected a finite value strictly between -90 and 90",
                self.lat_deg
            ));
        }
        if !self.lon_deg.is_finite() || self.lon_deg.abs() > 180.0 {
            return Err(format!(
                "longitude {} deg: expected a finite value in -180..180",
                self.lon_deg
            ));
        }
        if !self.alt_m.is_finite() || self.alt_m.abs() > MAX_ABS_ALT_M {
            return Err(format!(
                "altitude {} m: expected a finite value within ±{MAX_ABS_ALT_M} m",
                self.alt_m
            ));
        }
        Ok(())
    }
}

/// Largest |altitude| accepted for a geodetic point, m (a documented bound: 20 km).
pub const MAX_ABS_ALT_M: f64 = 20_000.0;

/// The local ENU frame tangent to WGS84 at a home point. Local coordinates are metres east,
/// north and up of home; "up" is along the ellipsoid normal at home.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LocalFrame {
    home: GeoPoint,
}

impl LocalFrame {
    /// The frame about `home`. Errors if `home` fails [`GeoPoint::validate`].
    pub fn new(home: GeoPoint) -> Result<Self, String> {
        home.validate()?;
        Ok(Self { home })
    }

    /// The home point.
    pub fn home(&self) -> GeoPoint {
        self.home
    }

    /// Local ENU (m) of a geodetic point.
    pub fn to_enu(&self, p: GeoPoint) -> V3 {
        let (e, n, u) = map_3d::geodetic2enu(
            p.lat_deg.to_radians(),
            p.lon_deg.to_radians(),
            p.alt_m,
            self.home.lat_deg.to_radians(),
            self.home.lon_deg.to_radians(),
            self.home.alt_m,
            map_3d::Ellipsoid::WGS84,
        );
        [e, n, u]
    }

    /// Geodetic point of local ENU coordinates (m).
    pub fn to_geodetic(&self, enu: V3) -> GeoPoint {
        let (lat, lon, alt) = map_3d::enu2geodetic(
            enu[0],
            enu[1],
            enu[2],
            self.home.lat_deg.to_radians(),
            self.home.lon_deg.to_radians(),
            self.home.alt_m,
            map_3d::Ellipsoid::WGS84,
        );
        GeoPoint {
            lat_deg: lat.to_degrees(),
            lon_deg: lon.to_degrees(),
            alt_m: alt,
        }
    }

    /// Local ENU of a point given by latitude, longitude and an altitude *relative to home*
    /// (MAVLink's `GLOBAL_RELATIVE_ALT` frames), m.
    pub fn to_enu_relative(&self, lat_deg: f64, lon_deg: f64, rel_alt_m: f64) -> V3 {
        self.to_enu(GeoPoint {
            lat_deg,
            lon_deg,
            alt_m: self.home.alt_m + rel_alt_m,
        })
    }
}

/// Degrees × 10⁷ as MAVLink's `int32` latitude/longitude, rounded, saturated to the i32 range.
pub fn deg_to_e7(deg: f64) -> i32 {
    let v = (deg * 1e7).round();
    if v.is_nan() {
        0
    } else {
        v.clamp(i32::MIN as f64, i32::MAX as f64) as i32
    }
}

/// MAVLink's `int32` degrees × 10⁷ → degrees.
pub fn e7_to_deg(v: i32) -> f64 {
    v as f64 * 1e-7
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    type M3 = [[f64; 3]; 3];

    fn mul(a: &M3, b: &M3) -> M3 {
        let mut c = [[0.0; 3]; 3];
        for i in 0..3 {
            for j in 0..3 {
                for k in 0..3 {
                    c[i][j] += a[i][k] * b[k][j];
                }
            }
        }
        c
    }

    /// R(Θ) = Rz(ψ) Ry(θ) Rx(φ), eq. (1).
    fn rot(e: V3) -> M3 {
        let (sf, cf) = e[0].sin_cos();
        let (st, ct) = e[1].sin_cos();
        let (sp, cp) = e[2].sin_cos();
        let rz = [[cp, -sp, 0.0], [sp, cp, 0.0], [0.0, 0.0, 1.0]];
        let ry = [[ct, 0.0, st], [0.0, 1.0, 0.0], [-st, 0.0, ct]];
        let rx = [[1.0, 0.0, 0.0], [0.0, cf, -sf], [0.0, sf, cf]];
        mul(&rz, &mul(&ry, &rx))
    }

    fn rot_of_quat(q: [f64; 4]) -> M3 {
        let [w, x, y, z] = q;
        [
            [
                1.0 - 2.0 * (y * y + z * z),
                2.0 * (x * y - w * z),
                2.0 * (x * z + w * y),
            ],
            [
                2.0 * (x * y + w * z),
                1.0 - 2.0 * (x * x + z * z),
                2.0 * (y * z - w * x),
            ],
            [
                2.0 * (x * z - w * y),
                2.0 * (y * z + w * x),
                1.0 - 2.0 * (x * x + y * y),
            ],
        ]
    }

    const T: M3 = [[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]];
    const B: M3 = [[1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, -1.0]];

    fn close(a: &M3, b: &M3, tol: f64) -> bool {
        (0..3).all(|i| (0..3).all(|j| (a[i][j] - b[i][j]).abs() < tol))
    }

    #[test]
    fn vectors_swap_axes_as_documented() {
        assert_eq!(enu_to_ned([1.0, 2.0, 3.0]), [2.0, 1.0, -3.0]);
        assert_eq!(ned_to_enu([2.0, 1.0, -3.0]), [1.0, 2.0, 3.0]);
        assert_eq!(flu_to_frd([1.0, 2.0, 3.0]), [1.0, -2.0, -3.0]);
    }

    #[test]
    fn facing_east_is_ned_yaw_90_deg_and_north_is_0() {
        assert!((euler_enu_to_ned([0.0, 0.0, 0.0])[2] - FRAC_PI_2).abs() < 1e-12);
        assert!(euler_enu_to_ned([0.0, 0.0, FRAC_PI_2])[2].abs() < 1e-12);
        assert!((compass_deg(0.0) - 90.0).abs() < 1e-9);
        assert!((compass_deg(PI) - 270.0).abs() < 1e-9);
        assert!(compass_deg(FRAC_PI_2).abs() < 1e-9);
    }

    #[test]
    fn positive_enu_pitch_is_nose_down_so_negative_ned_pitch() {
        // Conventions: positive pitch tilts thrust toward +x (nose down). NED pitch is nose up.
        let e = euler_enu_to_ned([0.0, 0.2, 0.0]);
        assert!((e[1] + 0.2).abs() < 1e-12);
        // Positive roll lowers the right side in both conventions.
        assert!((euler_enu_to_ned([0.3, 0.0, 0.0])[0] - 0.3).abs() < 1e-12);
    }

    #[test]
    fn wrap_pi_range() {
        assert!((wrap_pi(3.0 * PI) - PI).abs() < 1e-12);
        assert!((wrap_pi(-PI) - PI).abs() < 1e-12);
        assert!(wrap_pi(2.0 * PI).abs() < 1e-12);
    }

    #[test]
    fn default_home_round_trips() {
        let f = LocalFrame::new(GeoPoint::DEFAULT_HOME).unwrap();
        let enu = f.to_enu(GeoPoint::DEFAULT_HOME);
        assert!(enu.iter().all(|c| c.abs() < 1e-6), "{enu:?}");
        // 1e-3 degree of latitude north of home is ~111 m north.
        let p = GeoPoint {
            lat_deg: GeoPoint::DEFAULT_HOME.lat_deg + 1e-3,
            ..GeoPoint::DEFAULT_HOME
        };
        let enu = f.to_enu(p);
        assert!(
            enu[0].abs() < 1e-6 && (enu[1] - 111.2).abs() < 0.3,
            "{enu:?}"
        );
    }

    #[test]
    fn bad_homes_are_refused() {
        for h in [
            GeoPoint {
                lat_deg: f64::NAN,
                lon_deg: 0.0,
                alt_m: 0.0,
            },
            GeoPoint {
                lat_deg: 90.0,
                lon_deg: 0.0,
                alt_m: 0.0,
            },
            GeoPoint {
                lat_deg: 0.0,
                lon_deg: 181.0,
                alt_m: 0.0,
            },
            GeoPoint {
                lat_deg: 0.0,
                lon_deg: 0.0,
                alt_m: 1e9,
            },
        ] {
            assert!(LocalFrame::new(h).is_err(), "{h:?}");
        }
    }

    #[test]
    fn e7_rounds_and_saturates() {
        assert_eq!(deg_to_e7(47.3977421), 473977421);
        assert_eq!(deg_to_e7(-8.5), -85000000);
        assert_eq!(deg_to_e7(1e10), i32::MAX);
        assert_eq!(deg_to_e7(f64::NAN), 0);
    }

    proptest! {
        #[test]
        fn rotation_matrix_relation_holds(
            phi in -1.5f64..1.5, th in -1.5f64..1.5, psi in -4.0f64..4.0
        ) {
            let e = [phi, th, psi];
            let r_ned = mul(&T, &mul(&rot(e), &B));
            prop_assert!(close(&r_ned, &rot(euler_enu_to_ned(e)), 1e-9));
            prop_assert!(close(&r_ned, &rot_of_quat(quat_ned_from_euler_enu(e)), 1e-9));
            prop_assert!(close(&rot(e), &rot_of_quat(quat_from_euler(e)), 1e-9));
        }

        #[test]
        fn euler_round_trip(phi in -1.5f64..1.5, th in -1.5f64..1.5, psi in -PI..PI) {
            let back = euler_ned_to_enu(euler_enu_to_ned([phi, th, psi]));
            prop_assert!((back[0] - phi).abs() < 1e-12);
            prop_assert!((back[1] - th).abs() < 1e-12);
            prop_assert!(wrap_pi(back[2] - psi).abs() < 1e-12);
        }

        #[test]
        fn quaternion_is_unit(phi in -3.0f64..3.0, th in -1.5f64..1.5, psi in -7.0f64..7.0) {
            let q = quat_ned_from_euler_enu([phi, th, psi]);
            let n: f64 = q.iter().map(|c| c * c).sum();
            prop_assert!((n - 1.0).abs() < 1e-12);
            prop_assert!(q[0] >= 0.0);
        }

        #[test]
        fn vector_round_trips(x in -1e4f64..1e4, y in -1e4f64..1e4, z in -1e4f64..1e4) {
            prop_assert_eq!(ned_to_enu(enu_to_ned([x, y, z])), [x, y, z]);
            prop_assert_eq!(frd_to_flu(flu_to_frd([x, y, z])), [x, y, z]);
        }

        #[test]
        fn body_rates_match_frame_change(
            phi in -1.2f64..1.2, th in -1.2f64..1.2, psi in -3.0f64..3.0,
            dphi in -2.0f64..2.0, dth in -2.0f64..2.0, dpsi in -2.0f64..2.0
        ) {
            // Ω_FLU is the body rate of R(Θ(t)): R^T Ṙ = [Ω]×. Check by finite differences.
            let h = 1e-6;
            let e0 = [phi, th, psi];
            let e1 = [phi + h * dphi, th + h * dth, psi + h * dpsi];
            let r0 = rot(e0);
            let r1 = rot(e1);
            let mut rt_rdot = [[0.0; 3]; 3];
            for i in 0..3 { for j in 0..3 { for k in 0..3 {
                rt_rdot[i][j] += r0[k][i] * (r1[k][j] - r0[k][j]) / h;
            } } }
            let w = [rt_rdot[2][1], rt_rdot[0][2], rt_rdot[1][0]];
            let o = body_rates_flu(e0, [dphi, dth, dpsi]);
            for i in 0..3 { prop_assert!((w[i] - o[i]).abs() < 1e-4, "{w:?} vs {o:?}"); }
            // and the FRD rates are those of the NED attitude
            let frd = body_rates_frd(e0, [dphi, dth, dpsi]);
            prop_assert_eq!(frd, flu_to_frd(o));
        }

        #[test]
        fn geodetic_round_trip(
            lat in -80.0f64..80.0, lon in -179.0f64..179.0, alt in -400.0f64..5000.0,
            e in -20_000.0f64..20_000.0, n in -20_000.0f64..20_000.0, u in -300.0f64..3000.0
        ) {
            let f = LocalFrame::new(GeoPoint { lat_deg: lat, lon_deg: lon, alt_m: alt }).unwrap();
            let g = f.to_geodetic([e, n, u]);
            let back = f.to_enu(g);
            prop_assert!((back[0] - e).abs() < 1e-3, "{back:?}");
            prop_assert!((back[1] - n).abs() < 1e-3, "{back:?}");
            prop_assert!((back[2] - u).abs() < 1e-3, "{back:?}");
        }

        #[test]
        fn short_distances_are_metric(
            lat in -70.0f64..70.0, lon in -179.0f64..179.0, e in -500.0f64..500.0, n in -500.0f64..500.0
        ) {
            // Within 500 m the tangent plane and the ellipsoid agree to a few cm in altitude:
            // the geodetic altitude of a local point at z = 0 is home alt + ~d²/(2R).
            let f = LocalFrame::new(GeoPoint { lat_deg: lat, lon_deg: lon, alt_m: 100.0 }).unwrap();
            let g = f.to_geodetic([e, n, 0.0]);
            let d2 = e * e + n * n;
            prop_assert!((g.alt_m - 100.0 - d2 / (2.0 * 6.371e6)).abs() < 0.01);
        }
    }
}
