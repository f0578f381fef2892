//! Re-entry into the mission (the paper's forest-fire sequence, stage 5): autonomous take-off and
//! inspection, GPS fixed at 32 s, altitude with the pilot's sticks at 38 s, GPS fixed at 42 s,
//! autonomous again at 45 s. The mission resumes at the item it left, the reference stays C²
//! through the junction, U1..U4 never jump, the altitude is held through the transitions, and
//! the mission completes with the return to launch and the landing.

mod support;

use supertwist_control::{FlightMode, ItemKind, MissionItem, Real, Sticks, Vec3, YawSetting};
use support::{Sim, DT};

fn inspection() -> Vec<MissionItem> {
    let mut items = vec![MissionItem {
        kind: ItemKind::Takeoff,
        ..MissionItem::waypoint(0.0, 0.0, 10.0, YawSetting::Hold)
    }];
    for (x, y) in [
        (20.0, 0.0),
        (20.0, 10.0),
        (0.0, 10.0),
        (0.0, 20.0),
        (20.0, 20.0),
    ] {
        items.push(MissionItem::waypoint(x, y, 10.0, YawSetting::FaceTravel));
    }
    items.push(MissionItem {
        kind: ItemKind::ReturnToLaunch,
        ..MissionItem::waypoint(0.0, 0.0, 0.0, YawSetting::Hold)
    });
    items
}

#[test]
fn forest_fire_sequence_resumes_the_mission_smoothly() {
    let mut sim = Sim::new(FlightMode::Autonomous, Vec3::zeros());
    sim.ctl.set_mission(&inspection()).unwrap();
    let schedule = [
        (32.0, FlightMode::GpsFixed),
        (38.0, FlightMode::Altitude),
        (42.0, FlightMode::GpsFixed),
        (45.0, FlightMode::Autonomous),
    ];
    let mut next = 0;
    let mut prev: Option<support::Output> = None;
    let mut max_du: [Real; 4] = [0.0; 4];
    let mut max_dacc: Real = 0.0;
    let mut z_dev: Real = 0.0;
    let mut reached: Vec<(u16, Real)> = Vec::new();
    let mut index_at_exit = None;
    let mut switches = Vec::new();
    let mut disarmed = false;
    for _ in 0..(150.0 / DT) as usize {
        let t = sim.t;
        let mut req = None;
        if next < schedule.len() && t >= schedule[next].0 {
            req = Some(schedule[next].1);
            next += 1;
        }
        // The pilot moves the vehicle around the fire in altitude mode (38–42 s).
        sim.sticks = if (38.0..42.0).contains(&t) {
            Sticks {
                roll: 0.15,
                pitch: -0.1,
                ..Sticks::default()
            }
        } else {
            Sticks::default()
        };
        // 3 m/s east–west wind during 71–75 s, as a 0.6 m/s² push toward −x.
        sim.plant.disturbance = if (71.0..75.0).contains(&t) {
            Vec3::new(-0.6, 0.0, 0.0)
        } else {
            Vec3::zeros()
        };
        let out = sim.step(req);
        let tm = out.telemetry;
        if let Some(ch) = out.events.mode_changed {
            switches.push((t, ch.0, ch.1));
        }
        if req == Some(FlightMode::GpsFixed) && index_at_exit.is_none() {
            index_at_exit = Some(prev.unwrap().telemetry.mission_index);
        }
        if let Some(i) = out.events.waypoint_reached {
            reached.push((i, t));
        }
        if (30.0..50.0).contains(&t) {
            z_dev = z_dev.max((sim.plant.pos.z - 10.0).abs());
        }
        if let Some(p) = prev {
            // Skip the take-off from the ground (first second) and the touchdown.
            if t > 1.0 && tm.armed && sim.plant.pos.z > 0.5 {
                for (i, du) in max_du.iter_mut().enumerate() {
                    *du = du.max((tm.u_cmd[i] - p.telemetry.u_cmd[i]).abs());
                }
                if tm.mode == FlightMode::Autonomous && p.telemetry.mode == FlightMode::Autonomous {
                    max_dacc = max_dacc
                        .max((tm.acceleration_ref - p.telemetry.acceleration_ref).norm() / DT);
                }
            }
        }
        prev = Some(out);
        if out.events.disarmed {
            disarmed = true;
            break;
        }
    }
    println!("switches {switches:?}");
    println!("reached {reached:?}");
    println!("max |dU| per step {max_du:?}, max reference jerk {max_dacc:.2} m/s³, altitude deviation {z_dev:.3} m");
    assert_eq!(
        switches.iter().map(|s| s.2).collect::<Vec<_>>(),
        schedule.iter().map(|s| s.1).collect::<Vec<_>>()
    );
    let exit = index_at_exit.unwrap();
    let first_after = reached.iter().find(|r| r.1 > 45.0).unwrap().0;
    assert_eq!(first_after, exit, "the mission resumes at the item it left");
    let order: Vec<u16> = reached.iter().map(|r| r.0).collect();
    assert_eq!(
        order,
        (0..7).collect::<Vec<u16>>(),
        "every item once, in order"
    );
    assert!(disarmed, "landed and disarmed at home");
    assert!(
        sim.plant.pos.xy().norm() < 0.5,
        "home at {:?}",
        sim.plant.pos
    );
    // Smoothness: U1 within 0.1 N and torques within 0.05 N m per 1 ms step, everywhere.
    assert!(max_du[0] < 0.1 && max_du[1] < 0.05 && max_du[2] < 0.05 && max_du[3] < 0.01);
    // C²: the reference acceleration never jumps (bounded jerk, here < 10 m/s³).
    assert!(max_dacc < 10.0, "reference jerk {max_dacc}");
    assert!(
        z_dev < 0.5,
        "altitude held through the transitions: {z_dev} m"
    );
}
