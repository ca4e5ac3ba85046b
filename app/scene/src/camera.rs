//! DYNASIM's cameras (Magrino 1991, App. C §F, G, O–R): the external view set by its five dials
//! (inclination, azimuth, near and far distance, twist), the cockpit view from the nose, and
//! the AUV-centred mode in which the camera follows the vehicle instead of standing still.
//!
//! Our reading of the dials, in the NED world frame: the camera looks towards the compass
//! bearing `azimuth_deg` (clockwise from north) and down by `inclination_deg`; it stands
//! `near + far` distance back from what it looks at (the thesis measures from the pool's
//! corner; we look at the middle of the terrain, which frames the whole pool); `twist_deg` rolls
//! the picture about the line of sight. DYNASIM's defaults are inclination 17.2° and azimuth
//! −51.6°, so the default view looks north-west along the pool from beyond its far end.

use glam::{DMat4, DQuat, DVec3};

/// The five dials.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ExternalView {
    /// How far the line of sight looks down (deg).
    pub inclination_deg: f64,
    /// Compass bearing the camera looks towards (deg).
    pub azimuth_deg: f64,
    /// Fine distance dial (m; the thesis's 7–400 ft).
    pub near_m: f64,
    /// Coarse distance dial (m; the thesis's 0–2000 ft).
    pub far_m: f64,
    /// Roll of the picture about the line of sight (deg).
    pub twist_deg: f64,
    /// In the AUV-centred mode, the point of the vehicle looked at: this far ahead of its
    /// origin along its body x axis (m; negative looks at the tail). Not a DYNASIM dial.
    pub aim_body_x_m: f64,
}

impl ExternalView {
    /// DYNASIM's start-up dials at `distance_m`.
    pub fn dynasim(distance_m: f64) -> ExternalView {
        ExternalView {
            inclination_deg: 17.2,
            azimuth_deg: -51.6,
            near_m: distance_m,
            far_m: 0.0,
            twist_deg: 0.0,
            aim_body_x_m: 0.0,
        }
    }

    /// Distance from the camera to what it looks at (m).
    pub fn distance_m(&self) -> f64 {
        self.near_m + self.far_m
    }

    /// Unit line of sight (NED).
    pub fn sight(&self) -> DVec3 {
        let (si, ci) = self.inclination_deg.to_radians().sin_cos();
        let (sa, ca) = self.azimuth_deg.to_radians().sin_cos();
        DVec3::new(ci * ca, ci * sa, si)
    }
}

/// Which camera.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum CameraMode {
    /// The external view, standing still: the vehicle moves through the scene.
    External(ExternalView),
    /// The external view centred on the vehicle (DYNASIM's AUV Center): the scene moves.
    Follow(ExternalView),
    /// From the nose, looking ahead.
    Cockpit,
}

/// A camera ready to draw with: where it is, where it looks, its field of view.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Camera {
    /// Eye (m, NED).
    pub eye: DVec3,
    /// Unit line of sight.
    pub forward: DVec3,
    /// Unit up of the picture.
    pub up: DVec3,
    /// Vertical field of view (rad).
    pub fov_y_rad: f64,
    /// Near and far clip distances (m).
    pub clip_m: (f64, f64),
}

impl Camera {
    /// The camera for `mode`, looking at `scene_centre` (external) or the vehicle at
    /// `vehicle_ned_m` turned by `world_from_body` with its nose `nose_m` ahead of its origin;
    /// `scene_size_m` sets the far clip.
    pub fn new(
        mode: CameraMode,
        scene_centre: DVec3,
        scene_size_m: f64,
        vehicle_ned_m: DVec3,
        world_from_body: DQuat,
        nose_m: f64,
    ) -> Camera {
        let external = |v: ExternalView, target: DVec3| {
            let f = v.sight();
            let d = v.distance_m().max(0.01);
            // Up is world up (−z) made perpendicular to the line of sight, then twisted.
            let world_up = if f.z.abs() > 0.999 {
                DVec3::X
            } else {
                -DVec3::Z
            };
            let up0 = (world_up - f * world_up.dot(f)).normalize();
            let up = DQuat::from_axis_angle(f, v.twist_deg.to_radians()) * up0;
            Camera {
                eye: target - f * d,
                forward: f,
                up,
                fov_y_rad: 45f64.to_radians(),
                clip_m: ((d * 0.002).max(0.02), (d + 2.0 * scene_size_m).max(1000.0)),
            }
        };
        match mode {
            CameraMode::External(v) => external(v, scene_centre),
            CameraMode::Follow(v) => external(
                v,
                vehicle_ned_m + world_from_body * DVec3::new(v.aim_body_x_m, 0.0, 0.0),
            ),
            CameraMode::Cockpit => Camera {
                eye: vehicle_ned_m + world_from_body * DVec3::new(nose_m + 0.02, 0.0, 0.0),
                forward: world_from_body * DVec3::X,
                up: world_from_body * -DVec3::Z,
                fov_y_rad: 60f64.to_radians(),
                clip_m: (0.02, (2.0 * scene_size_m).max(1000.0)),
            },
        }
    }

    /// World → clip (wgpu's depth 0..1), for a picture of `aspect` = width / height.
    pub fn view_proj(&self, aspect: f64) -> DMat4 {
        let view = glam::dcamera::rh::view::look_to_mat4(self.eye, self.forward, self.up);
        let proj = glam::dcamera::rh::proj::directx::perspective(
            self.fov_y_rad,
            aspect,
            self.clip_m.0,
            self.clip_m.1,
        );
        proj * view
    }
}

/// Parses `--view "incl=30,az=-40,dist=50,twist=0"` over `base` (any subset of the keys;
/// `near` and `far` set the two distance dials, `dist` sets near and zeroes far; `aim` is
/// [`ExternalView::aim_body_x_m`]).
pub fn parse_view(text: &str, base: ExternalView) -> Result<ExternalView, String> {
    let mut v = base;
    for part in text.split(',').map(str::trim).filter(|p| !p.is_empty()) {
        let (k, val) = part.split_once('=').ok_or_else(|| {
            format!("`{part}`: expected key=value (incl, az, dist, near, far, twist)")
        })?;
        let x: f64 = val
            .trim()
            .parse()
            .map_err(|_| format!("`{part}`: `{}` is not a number", val.trim()))?;
        if !x.is_finite() {
            return Err(format!("`{part}`: expected a finite number"));
        }
        match k.trim() {
            "incl" | "inclination" => v.inclination_deg = x,
            "az" | "azimuth" => v.azimuth_deg = x,
            "dist" | "distance" => {
                v.near_m = x;
                v.far_m = 0.0;
            }
            "near" => v.near_m = x,
            "far" => v.far_m = x,
            "twist" => v.twist_deg = x,
            "aim" => v.aim_body_x_m = x,
            other => {
                return Err(format!(
                    "unknown key `{other}`; expected incl, az, dist, near, far, twist or aim"
                ))
            }
        }
    }
    if v.distance_m() <= 0.0 {
        return Err(format!(
            "distance {} m: expected more than 0",
            v.distance_m()
        ));
    }
    Ok(v)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_default_view_looks_north_west_and_down() {
        let v = ExternalView::dynasim(40.0);
        let f = v.sight();
        assert!(f.x > 0.0 && f.y < 0.0 && f.z > 0.0, "{f}");
        let c = Camera::new(
            CameraMode::External(v),
            DVec3::new(9.2, 17.9, 1.0),
            40.0,
            DVec3::ZERO,
            DQuat::IDENTITY,
            1.0,
        );
        assert!((c.eye.distance(DVec3::new(9.2, 17.9, 1.0)) - 40.0).abs() < 1e-9);
        assert!(c.eye.z < 0.0, "above the water");
        assert!(c.up.z < 0.0 && c.up.dot(c.forward).abs() < 1e-12);
    }

    #[test]
    fn the_target_lands_in_the_middle_of_the_picture() {
        let target = DVec3::new(5.0, 6.0, 1.0);
        let c = Camera::new(
            CameraMode::Follow(ExternalView::dynasim(10.0)),
            DVec3::ZERO,
            50.0,
            target,
            DQuat::IDENTITY,
            1.0,
        );
        let p = c.view_proj(16.0 / 9.0).project_point3(target);
        assert!(
            p.x.abs() < 1e-9 && p.y.abs() < 1e-9 && p.z > 0.0 && p.z < 1.0,
            "{p}"
        );
        // East of the target shows to the right when looking north-west... seen from the
        // south-east, north-east is to the right.
        let right = c
            .view_proj(1.0)
            .project_point3(target + DVec3::new(1.0, 1.0, 0.0));
        assert!(right.x > 0.0, "{right}");
    }

    #[test]
    fn view_strings_parse_and_bad_ones_say_why() {
        let v = parse_view("incl=30, az=-40, dist=50", ExternalView::dynasim(1.0)).unwrap();
        assert_eq!(
            (v.inclination_deg, v.azimuth_deg, v.distance_m()),
            (30.0, -40.0, 50.0)
        );
        assert!(parse_view("zoom=2", v)
            .unwrap_err()
            .contains("unknown key `zoom`"));
        assert!(parse_view("az=left", v)
            .unwrap_err()
            .contains("not a number"));
        assert!(parse_view("dist=0", v).unwrap_err().contains("more than 0"));
    }
}
