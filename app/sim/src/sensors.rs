//! The vehicle's sensors that look at the world: DYNASIM's five sonars (Magrino 1991, App. C.H:
//! "at present, the vehicle only utilizes four sonars; the fifth box is added for
//! flexibility"), an altimeter (the Sonar panel's floor reading is depth + altitude) and the
//! depth sensor. Each sonar is a beam of one or more rays fired at its own rate; the range is
//! the nearest echo of the beam, plus seeded Gaussian noise.
//!
//! The sim crate knows no geometry: rays are cast through a [`RayCaster`], which the world
//! crate implements against its rapier colliders (and which is empty in open water).
//!
//! Frames: a sonar's bearing is measured in the body x–y plane from the nose, positive to
//! starboard; its elevation from that plane, positive up (so −90° looks straight down).

use crate::dynamics::VehicleState;
use crate::error::{Fields, InputError};
use glam::DVec3;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// An echo: how far, and which way the surface struck faces.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Echo {
    /// Distance along the ray (m).
    pub range_m: f64,
    /// Unit normal of the surface struck, facing back along the ray (NED).
    pub normal_ned: DVec3,
}

/// Casts rays into the world.
pub trait RayCaster {
    /// The nearest surface along the unit direction `dir_ned` from `origin_ned_m`, if one lies
    /// within `max_m`.
    fn cast(&self, origin_ned_m: DVec3, dir_ned: DVec3, max_m: f64) -> Option<Echo>;
}

/// Open water: no echo anywhere.
#[derive(Debug, Clone, Copy, Default)]
pub struct OpenWater;

impl RayCaster for OpenWater {
    fn cast(&self, _: DVec3, _: DVec3, _: f64) -> Option<Echo> {
        None
    }
}

/// One sonar as written in a scenario's `[[sensors.sonar]]`.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SonarSpec {
    /// Label (shown in the panel and the CSV: `sonar_<name>_m`).
    pub name: String,
    /// Bearing from the nose in the body x–y plane, positive to starboard (deg).
    #[serde(default)]
    pub bearing_deg: f64,
    /// Elevation above the body x–y plane (deg; −90 looks down).
    #[serde(default)]
    pub elevation_deg: f64,
    /// Farthest echo (m).
    #[serde(default = "default_range")]
    pub max_range_m: f64,
    /// Full cone angle of the beam (deg); 0 is a single ray.
    #[serde(default)]
    pub beam_width_deg: f64,
    /// Rays in the beam: one on the axis, the rest on the cone's edge.
    #[serde(default = "one")]
    pub rays: u32,
    /// Pings per second.
    #[serde(default = "default_rate")]
    pub rate_hz: f64,
    /// Standard deviation of the range noise (m).
    #[serde(default = "default_sonar_noise")]
    pub noise_sigma_m: f64,
    /// Mounting point in the body frame (m); the origin if omitted.
    #[serde(default)]
    pub position_body_m: Option<[f64; 3]>,
    /// Whether it is switched on (the panel's boxes one to five).
    #[serde(default = "yes")]
    pub enabled: bool,
}

fn default_range() -> f64 {
    30.0
}
fn one() -> u32 {
    1
}
fn default_rate() -> f64 {
    10.0
}
fn default_sonar_noise() -> f64 {
    0.02
}
fn yes() -> bool {
    true
}

/// The altimeter: a downward ray (in the body frame) giving height above the floor.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct AltimeterSpec {
    /// Farthest echo (m).
    #[serde(default = "default_altimeter_range")]
    pub max_range_m: f64,
    /// Readings per second.
    #[serde(default = "default_rate")]
    pub rate_hz: f64,
    /// Standard deviation (m).
    #[serde(default = "default_sonar_noise")]
    pub noise_sigma_m: f64,
}

fn default_altimeter_range() -> f64 {
    100.0
}

impl Default for AltimeterSpec {
    fn default() -> Self {
        AltimeterSpec {
            max_range_m: default_altimeter_range(),
            rate_hz: default_rate(),
            noise_sigma_m: default_sonar_noise(),
        }
    }
}

/// The pressure depth sensor.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct DepthSensorSpec {
    /// Readings per second.
    #[serde(default = "default_rate")]
    pub rate_hz: f64,
    /// Standard deviation (m).
    #[serde(default = "default_depth_noise")]
    pub noise_sigma_m: f64,
}

fn default_depth_noise() -> f64 {
    0.01
}

impl Default for DepthSensorSpec {
    fn default() -> Self {
        DepthSensorSpec {
            rate_hz: default_rate(),
            noise_sigma_m: default_depth_noise(),
        }
    }
}

/// A scenario's `[sensors]`.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SensorsSpec {
    /// The sonars, DYNASIM's five if omitted ([`default_sonars`]).
    #[serde(default = "default_sonars")]
    pub sonar: Vec<SonarSpec>,
    /// The altimeter.
    #[serde(default)]
    pub altimeter: AltimeterSpec,
    /// The depth sensor.
    #[serde(default)]
    pub depth: DepthSensorSpec,
}

impl Default for SensorsSpec {
    fn default() -> Self {
        SensorsSpec {
            sonar: default_sonars(),
            altimeter: AltimeterSpec::default(),
            depth: DepthSensorSpec::default(),
        }
    }
}

/// DYNASIM's five sonar boxes. The thesis names no directions; ours: 1 straight ahead, 2 and
/// 3 ahead 30° to port and starboard (they tell the avoider which side is clear), 4 looking
/// down 45° ahead (the bottom ahead), 5 the spare, straight astern and off.
pub fn default_sonars() -> Vec<SonarSpec> {
    let sonar = |name: &str, bearing_deg: f64, elevation_deg: f64, enabled: bool| SonarSpec {
        name: name.to_string(),
        bearing_deg,
        elevation_deg,
        max_range_m: default_range(),
        beam_width_deg: 6.0,
        rays: 5,
        rate_hz: default_rate(),
        noise_sigma_m: default_sonar_noise(),
        position_body_m: None,
        enabled,
    };
    vec![
        sonar("1", 0.0, 0.0, true),
        sonar("2", -30.0, 0.0, true),
        sonar("3", 30.0, 0.0, true),
        sonar("4", 0.0, -45.0, true),
        sonar("5", 180.0, 0.0, false),
    ]
}

/// Most rays in one sonar's beam.
pub const MAX_RAYS_PER_SONAR: u32 = 64;
/// Most sonars on a vehicle.
pub const MAX_SONARS: usize = 32;
/// Most rays all the sonars together may cast in a step (each beam at most once a step).
pub const MAX_RAYS_PER_STEP: u32 = 512;

impl SensorsSpec {
    /// Checks every value; errors name `sensors.<field>` of `path`.
    pub fn validate(&self, path: &Path) -> Result<(), InputError> {
        let f = Fields::new(path).table("sensors");
        if self.sonar.len() > MAX_SONARS {
            return Err(f.invalid(
                "sonar",
                format!(
                    "{} sonars, more than the {MAX_SONARS} a vehicle may carry",
                    self.sonar.len()
                ),
            ));
        }
        let mut names = std::collections::BTreeSet::new();
        for (i, s) in self.sonar.iter().enumerate() {
            let sf = f.table(format!("sonar[{i}]"));
            crate::error::check_name(&s.name, crate::limits::MAX_LABEL_CHARS, "_-")
                .map_err(|m| sf.invalid("name", m))?;
            if !names.insert(s.name.as_str()) {
                return Err(sf.invalid("name", format!("sonar `{}` is named twice", s.name)));
            }
            s.validate(&sf)?;
        }
        let rays: u32 = self.sonar.iter().map(|s| s.rays).sum();
        if rays > MAX_RAYS_PER_STEP {
            return Err(f.invalid(
                "sonar",
                format!(
                    "the beams add up to {rays} rays, more than the {MAX_RAYS_PER_STEP} the sonars may cast in a step"
                ),
            ));
        }
        let a = f.table("altimeter");
        a.positive("max_range_m", self.altimeter.max_range_m)?;
        a.positive("rate_hz", self.altimeter.rate_hz)?;
        a.non_negative("noise_sigma_m", self.altimeter.noise_sigma_m)?;
        let d = f.table("depth");
        d.positive("rate_hz", self.depth.rate_hz)?;
        d.non_negative("noise_sigma_m", self.depth.noise_sigma_m)?;
        Ok(())
    }
}

impl SonarSpec {
    /// Checks every value but the name; `f` is its `[[sensors.sonar]]` entry.
    fn validate(&self, f: &Fields) -> Result<(), InputError> {
        f.finite("bearing_deg", self.bearing_deg)?;
        f.finite("elevation_deg", self.elevation_deg)?;
        f.in_range("elevation_deg", self.elevation_deg, -90.0, 90.0, "deg")?;
        f.positive("max_range_m", self.max_range_m)?;
        f.non_negative("beam_width_deg", self.beam_width_deg)?;
        if self.beam_width_deg >= 180.0 {
            return Err(f.invalid(
                "beam_width_deg",
                format!("expected a cone under 180 deg, got {}", self.beam_width_deg),
            ));
        }
        if self.rays == 0 || self.rays > MAX_RAYS_PER_SONAR {
            return Err(f.invalid(
                "rays",
                format!(
                    "expected 1..={MAX_RAYS_PER_SONAR} rays in a beam, got {}",
                    self.rays
                ),
            ));
        }
        f.positive("rate_hz", self.rate_hz)?;
        f.non_negative("noise_sigma_m", self.noise_sigma_m)?;
        if let Some(p) = self.position_body_m {
            f.finite_each("position_body_m", &p)?;
        }
        Ok(())
    }
}

/// The latest ping of one sonar.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SonarReading {
    /// Measured range (m), `None` without an echo (or switched off).
    pub range_m: Option<f64>,
    /// Where the beam's nearest ray struck (true, without noise; m, NED).
    pub hit_ned_m: Option<DVec3>,
    /// Which way the surface struck faces (NED): a floor or the water surface faces up or
    /// down, a wall or an obstacle's side sideways.
    pub normal_ned: Option<DVec3>,
    /// The beam's axis at the ping: origin (m, NED) and unit direction (NED).
    pub axis_ned: (DVec3, DVec3),
    /// When it pinged (s); negative before the first ping.
    pub at_s: f64,
}

/// Every sensor's latest reading.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SensorReadings {
    /// One per sonar, in the scenario's order.
    pub sonars: Vec<SonarReading>,
    /// Height above the floor (m), `None` beyond the altimeter's range.
    pub altitude_m: Option<f64>,
    /// Measured depth (m).
    pub depth_m: f64,
    /// Floor depth under the vehicle as the Sonar panel shows it: measured depth + altitude (m).
    pub floor_depth_m: Option<f64>,
}

/// The sensors of one run: specs, schedules, noise, latest readings.
#[derive(Debug, Clone)]
pub struct Sensors {
    /// What they are.
    pub spec: SensorsSpec,
    /// Latest readings.
    pub readings: SensorReadings,
    rng: ChaCha8Rng,
    next_sonar_s: Vec<f64>,
    /// Each sonar's rays in the body frame, the axis first (fixed: computed once).
    rays_body: Vec<Vec<DVec3>>,
    next_altimeter_s: f64,
    next_depth_s: f64,
}

/// Stream of the sensor noise in ChaCha8 (the current uses stream 0).
const SENSOR_STREAM: u64 = 0x5e45_0500;

/// Unit direction of a beam (body frame) from bearing and elevation.
pub fn beam_axis_body(bearing_rad: f64, elevation_rad: f64) -> DVec3 {
    let (sb, cb) = bearing_rad.sin_cos();
    let (se, ce) = elevation_rad.sin_cos();
    DVec3::new(ce * cb, ce * sb, -se)
}

/// The rays of a beam (body frame): the axis, then `rays − 1` spread evenly on the cone of
/// half-angle `half_rad` around it.
pub fn beam_rays_body(axis: DVec3, half_rad: f64, rays: u32) -> Vec<DVec3> {
    let mut out = vec![axis];
    if rays <= 1 || half_rad <= 0.0 {
        return out;
    }
    let (a, b) = crate::math::across(axis);
    let (s, c) = half_rad.sin_cos();
    for k in 0..rays - 1 {
        let phi = std::f64::consts::TAU * f64::from(k) / f64::from(rays - 1);
        out.push((axis * c + (a * phi.cos() + b * phi.sin()) * s).normalize());
    }
    out
}

impl Sensors {
    /// Sensors per `spec`, their noise seeded by `seed`; the first readings come at time 0.
    pub fn new(spec: SensorsSpec, seed: u64) -> Sensors {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        rng.set_stream(SENSOR_STREAM);
        let n = spec.sonar.len();
        let rays_body = spec
            .sonar
            .iter()
            .map(|s| {
                let axis = beam_axis_body(s.bearing_deg.to_radians(), s.elevation_deg.to_radians());
                beam_rays_body(axis, 0.5 * s.beam_width_deg.to_radians(), s.rays)
            })
            .collect();
        Sensors {
            readings: SensorReadings {
                sonars: vec![
                    SonarReading {
                        at_s: -1.0,
                        ..SonarReading::default()
                    };
                    n
                ],
                ..SensorReadings::default()
            },
            spec,
            rng,
            next_sonar_s: vec![0.0; n],
            rays_body,
            next_altimeter_s: 0.0,
            next_depth_s: 0.0,
        }
    }

    fn noise(&mut self, sigma: f64) -> f64 {
        if sigma == 0.0 {
            return 0.0;
        }
        let z: f64 = self.rng.sample(StandardNormal);
        sigma * z
    }

    /// Switches sonar `index` (scenario order) on or off, as the Sonar panel's boxes do; it
    /// pings (or reads nothing) from its next ping on. `false` if there is no such sonar.
    pub fn switch_sonar(&mut self, index: usize, on: bool) -> bool {
        match self.spec.sonar.get_mut(index) {
            Some(s) => {
                s.enabled = on;
                true
            }
            None => false,
        }
    }

    /// Takes the readings due at `t_s` (within half a step `dt_s`) for a vehicle in `state`.
    pub fn update(&mut self, t_s: f64, dt_s: f64, state: &VehicleState, world: &dyn RayCaster) {
        let due = t_s + 0.5 * dt_s;
        let q = state.world_from_body;
        let p = state.position_ned_m;
        for i in 0..self.spec.sonar.len() {
            if self.next_sonar_s[i] > due {
                continue;
            }
            let s = &self.spec.sonar[i];
            self.next_sonar_s[i] += 1.0 / s.rate_hz;
            if !s.enabled {
                self.readings.sonars[i] = SonarReading {
                    at_s: t_s,
                    ..SonarReading::default()
                };
                continue;
            }
            let origin = p + q * s.position_body_m.map_or(DVec3::ZERO, DVec3::from_array);
            let rays = &self.rays_body[i];
            let max = s.max_range_m;
            let (sigma, axis_ned) = (s.noise_sigma_m, q * rays[0]);
            let nearest = rays
                .iter()
                .filter_map(|&r| {
                    let d = q * r;
                    world
                        .cast(origin, d, max)
                        .map(|e| (e.range_m, origin + d * e.range_m, e.normal_ned))
                })
                .min_by(|a, b| a.0.total_cmp(&b.0));
            let range_m = nearest.map(|(t, _, _)| (t + self.noise(sigma)).clamp(0.0, max));
            self.readings.sonars[i] = SonarReading {
                range_m,
                hit_ned_m: nearest.map(|n| n.1),
                normal_ned: nearest.map(|n| n.2),
                axis_ned: (origin, axis_ned),
                at_s: t_s,
            };
        }
        if self.next_depth_s <= due {
            self.next_depth_s += 1.0 / self.spec.depth.rate_hz;
            let sigma = self.spec.depth.noise_sigma_m;
            self.readings.depth_m = p.z + self.noise(sigma);
        }
        if self.next_altimeter_s <= due {
            self.next_altimeter_s += 1.0 / self.spec.altimeter.rate_hz;
            let a = &self.spec.altimeter;
            let (max, sigma) = (a.max_range_m, a.noise_sigma_m);
            let down = q * DVec3::Z;
            self.readings.altitude_m = world
                .cast(p, down, max)
                .map(|e| (e.range_m + self.noise(sigma)).max(0.0));
            self.readings.floor_depth_m = self
                .readings
                .altitude_m
                .map(|h| self.readings.depth_m + h * down.z);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::DQuat;

    #[test]
    fn defaults_are_what_empty_tables_read() {
        let sensors: SensorsSpec = toml::from_str("").unwrap();
        assert_eq!(SensorsSpec::default(), sensors);
        let altimeter: AltimeterSpec = toml::from_str("").unwrap();
        assert_eq!(AltimeterSpec::default(), altimeter);
        let depth: DepthSensorSpec = toml::from_str("").unwrap();
        assert_eq!(DepthSensorSpec::default(), depth);
    }

    /// A wall across x = 10 and a floor at z = 5.
    struct Box10;
    impl RayCaster for Box10 {
        fn cast(&self, o: DVec3, d: DVec3, max: f64) -> Option<Echo> {
            let mut best: Option<Echo> = None;
            if d.x > 1e-12 {
                best = Some(Echo {
                    range_m: (10.0 - o.x) / d.x,
                    normal_ned: -DVec3::X,
                });
            }
            if d.z > 1e-12 {
                let t = (5.0 - o.z) / d.z;
                if best.is_none_or(|b| t < b.range_m) {
                    best = Some(Echo {
                        range_m: t,
                        normal_ned: -DVec3::Z,
                    });
                }
            }
            best.filter(|e| e.range_m <= max)
        }
    }

    fn still(yaw_deg: f64) -> VehicleState {
        VehicleState {
            position_ned_m: DVec3::new(0.0, 0.0, 2.0),
            world_from_body: DQuat::from_rotation_z(yaw_deg.to_radians()),
            nu: [0.0; 6],
        }
    }

    fn quiet() -> SensorsSpec {
        let mut s = SensorsSpec::default();
        for x in &mut s.sonar {
            x.noise_sigma_m = 0.0;
            x.beam_width_deg = 0.0;
        }
        s.altimeter.noise_sigma_m = 0.0;
        s.depth.noise_sigma_m = 0.0;
        s
    }

    #[test]
    fn sonars_read_the_known_ranges() {
        let mut s = Sensors::new(quiet(), 1);
        s.update(0.0, 0.01, &still(0.0), &Box10);
        let r = &s.readings;
        assert!((r.sonars[0].range_m.unwrap() - 10.0).abs() < 1e-12);
        // 30° off the axis: 10 / cos 30°.
        let side = 10.0 / 30f64.to_radians().cos();
        assert!((r.sonars[1].range_m.unwrap() - side).abs() < 1e-9);
        assert!((r.sonars[2].range_m.unwrap() - side).abs() < 1e-9);
        // 45° down ahead: the floor 3 m below at 3√2.
        assert!((r.sonars[3].range_m.unwrap() - 3.0 * 2f64.sqrt()).abs() < 1e-9);
        assert_eq!(r.sonars[4].range_m, None, "the spare is off");
        assert!((r.altitude_m.unwrap() - 3.0).abs() < 1e-12);
        assert!((r.floor_depth_m.unwrap() - 5.0).abs() < 1e-12);
        assert_eq!(r.depth_m, 2.0);
    }

    #[test]
    fn sonars_turn_with_the_vehicle() {
        let mut s = Sensors::new(quiet(), 1);
        // Heading 90° (east): the forward sonar sees nothing (the wall is to the north, on
        // its port side), the port sonar at −30° sees it at 10 / cos 60°.
        s.update(0.0, 0.01, &still(90.0), &Box10);
        assert_eq!(s.readings.sonars[0].range_m, None);
        let port = 10.0 / 60f64.to_radians().cos();
        assert!((s.readings.sonars[1].range_m.unwrap() - port).abs() < 1e-9);
        assert_eq!(s.readings.sonars[2].range_m, None);
    }

    #[test]
    fn a_beam_reports_its_nearest_ray() {
        let mut spec = quiet();
        spec.sonar[3].beam_width_deg = 20.0;
        spec.sonar[3].rays = 9;
        let mut s = Sensors::new(spec, 1);
        s.update(0.0, 0.01, &still(0.0), &Box10);
        // The steepest ray, 55° down, is shortest: 3 / sin 55°.
        let r = s.readings.sonars[3].range_m.unwrap();
        assert!((r - 3.0 / 55f64.to_radians().sin()).abs() < 1e-9, "{r}");
    }

    #[test]
    fn readings_come_at_their_rate_with_seeded_noise() {
        let run = |seed| {
            let mut s = Sensors::new(SensorsSpec::default(), seed);
            let mut pings = Vec::new();
            for k in 0..100 {
                let t = f64::from(k) * 0.01;
                s.update(t, 0.01, &still(0.0), &Box10);
                pings.push((s.readings.sonars[0].at_s, s.readings.sonars[0].range_m));
            }
            pings
        };
        let a = run(7);
        let times: std::collections::BTreeSet<u64> =
            a.iter().map(|p| (p.0 * 1000.0).round() as u64).collect();
        assert_eq!(times.len(), 10, "10 Hz over 1 s: {times:?}");
        assert_eq!(a, run(7), "same seed, same noise");
        assert_ne!(a, run(8), "another seed, other noise");
        let ranges: Vec<f64> = a.iter().filter_map(|p| p.1).collect();
        let spread = ranges.iter().fold(0.0f64, |m, r| m.max((r - 10.0).abs()));
        assert!(spread > 0.0 && spread < 0.2, "noise of σ 0.02 m: {spread}");
    }

    #[test]
    fn bad_sonar_specs_name_the_field() {
        let mut spec = SensorsSpec::default();
        spec.sonar[2].rays = 0;
        let e = spec.validate(Path::new("s.toml")).unwrap_err().to_string();
        assert!(e.contains("sensors.sonar[2].rays"), "{e}");
        let mut spec = SensorsSpec::default();
        spec.sonar[1].name = "1".into();
        let e = spec.validate(Path::new("s.toml")).unwrap_err().to_string();
        assert!(e.contains("named twice"), "{e}");
    }

    #[test]
    fn ray_counts_past_their_limits_are_refused_with_the_limit() {
        let one = |name: String, rays: u32| SonarSpec {
            name,
            rays,
            beam_width_deg: 10.0,
            ..default_sonars().remove(0)
        };
        let check = |sonar: Vec<SonarSpec>| {
            SensorsSpec {
                sonar,
                ..SensorsSpec::default()
            }
            .validate(Path::new("s.toml"))
            .map_err(|e| e.to_string())
        };
        assert_eq!(
            check(vec![one("a".into(), 65)]).unwrap_err(),
            "s.toml: sensors.sonar[0].rays: expected 1..=64 rays in a beam, got 65"
        );
        assert!(check(vec![one("a".into(), 64)]).is_ok());
        let many = |n: usize, rays: u32| (0..n).map(|i| one(i.to_string(), rays)).collect();
        assert_eq!(
            check(many(33, 1)).unwrap_err(),
            "s.toml: sensors.sonar: 33 sonars, more than the 32 a vehicle may carry"
        );
        assert_eq!(
            check(many(9, 64)).unwrap_err(),
            "s.toml: sensors.sonar: the beams add up to 576 rays, more than the 512 the sonars may cast in a step"
        );
        assert!(check(many(8, 64)).is_ok() && check(many(32, 16)).is_ok());
    }
}
