//! A recovery run as a rerun recording: the platform's frame moving with its cage, the
//! forbidden zones and the plan (all fixed in that frame, so they move with it), the vehicle's
//! pose, its navigation estimate, the trail, and the errors along the path.
//!
//! | path | what |
//! |---|---|
//! | `world` | view coordinates (forward = north, right = east, down) |
//! | `world/platform` | the platform's frame (Transform3D every frame) |
//! | `world/platform/zones` | the cage's walls and front and the hull above it (Boxes3D, once) |
//! | `world/platform/plan` | the planned path in the platform's frame (LineStrips3D, once) |
//! | `world/vehicle` | the vehicle's pose (Transform3D every frame), its hull (Mesh3D, once) |
//! | `world/estimate` | the navigation's estimate of the vehicle's position |
//! | `world/trail` | where the vehicle has been |
//! | `plots/position_error` | horizontal and vertical error against the plan, true (m) |
//! | `plots/bearing_error` | yaw and climb error against the plan, true (deg) |

use crate::rerun;
use crate::{f3, mesh3d, StreamError};
use dynasim_scene::mesh::Mesh;
use dynasim_scene::scene::{vehicle_mesh, VehicleView};
use dynasim_sim::vehicle::spec::VehicleSpec;
use glam::{DQuat, DVec3};
use std::path::Path;

/// One moment of a recovery run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RecoveryFrame {
    /// Simulated time (s).
    pub t_s: f64,
    /// The vehicle's position (m, NED) and attitude.
    pub vehicle_ned_m: DVec3,
    /// The vehicle's attitude.
    pub world_from_body: DQuat,
    /// The navigation's estimate of the vehicle's position (m, NED).
    pub estimate_ned_m: DVec3,
    /// The recovery point (m, NED).
    pub platform_ned_m: DVec3,
    /// The platform's heading (rad).
    pub platform_heading_rad: f64,
    /// True horizontal and vertical errors (m).
    pub position_error_m: [f64; 2],
    /// True yaw and climb errors (deg).
    pub bearing_error_deg: [f64; 2],
}

/// A forbidden box in the platform's frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ZoneBox {
    /// Name.
    pub name: &'static str,
    /// Lower corner (m).
    pub min_m: DVec3,
    /// Upper corner (m).
    pub max_m: DVec3,
}

/// Saves a recovery run to `path` (an `.rrd`).
pub fn save_recovery(
    path: &Path,
    vehicle: &VehicleSpec,
    plan_m: &[DVec3],
    zones: &[ZoneBox],
    frames: &[RecoveryFrame],
) -> Result<(), StreamError> {
    let rec = rerun::RecordingStreamBuilder::new("dynasim-recovery").save(path)?;
    rec.log_static("world", &rerun::ViewCoordinates::FRD())?;
    rec.log_static(
        "world/platform/zones",
        &rerun::Boxes3D::from_mins_and_sizes(
            zones.iter().map(|z| f3(z.min_m)),
            zones.iter().map(|z| f3(z.max_m - z.min_m)),
        )
        .with_labels(zones.iter().map(|z| z.name))
        .with_colors([rerun::Color::from_rgb(190, 90, 50)]),
    )?;
    rec.log_static(
        "world/platform/plan",
        &rerun::LineStrips3D::new([plan_m.iter().copied().map(f3)])
            .with_colors([rerun::Color::from_rgb(210, 40, 150)])
            .with_radii([0.05f32]),
    )?;
    let mut body = Mesh::default();
    vehicle_mesh(
        &mut body,
        &VehicleView {
            spec: vehicle.clone(),
            position_ned_m: DVec3::ZERO,
            world_from_body: DQuat::IDENTITY,
            fin_rad: vec![0.0; vehicle.fins.len()],
            shaft_rad: vec![0.0; vehicle.propellers.len()],
        },
    );
    rec.log_static("world/vehicle", &mesh3d(&body))?;
    rec.log_static(
        "plots/position_error",
        &rerun::SeriesLines::new().with_names(["horizontal (m)", "vertical (m)"]),
    )?;
    rec.log_static(
        "plots/bearing_error",
        &rerun::SeriesLines::new().with_names(["yaw (deg)", "climb (deg)"]),
    )?;
    let mut trail: Vec<[f32; 3]> = Vec::new();
    let mut next_trail_s = 0.0;
    for f in frames {
        rec.set_duration_secs("sim_time", f.t_s);
        let q = DQuat::from_rotation_z(f.platform_heading_rad).as_quat();
        rec.log(
            "world/platform",
            &rerun::Transform3D::from_translation_rotation(
                f3(f.platform_ned_m),
                rerun::Quaternion::from_xyzw(q.to_array()),
            ),
        )?;
        let qv = f.world_from_body.as_quat();
        rec.log(
            "world/vehicle",
            &rerun::Transform3D::from_translation_rotation(
                f3(f.vehicle_ned_m),
                rerun::Quaternion::from_xyzw(qv.to_array()),
            ),
        )?;
        rec.log(
            "world/estimate",
            &rerun::Points3D::new([f3(f.estimate_ned_m)])
                .with_radii([0.08f32])
                .with_colors([rerun::Color::from_rgb(40, 200, 240)]),
        )?;
        if f.t_s >= next_trail_s {
            trail.push(f3(f.vehicle_ned_m));
            next_trail_s = f.t_s + 0.5;
            rec.log(
                "world/trail",
                &rerun::LineStrips3D::new([trail.iter().copied()])
                    .with_colors([rerun::Color::from_rgb(240, 180, 30)]),
            )?;
        }
        rec.log(
            "plots/position_error",
            &rerun::Scalars::new(f.position_error_m),
        )?;
        rec.log(
            "plots/bearing_error",
            &rerun::Scalars::new(f.bearing_error_deg),
        )?;
    }
    rec.flush_blocking()
        .map_err(|e| StreamError::Worker(e.to_string()))?;
    Ok(())
}
