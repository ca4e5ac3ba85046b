//! A scenario's `[navigation]`: the sensors the vehicle carries, each with its rate, noise,
//! bias and limits, and the estimator that fuses them. Off when the table is absent: guidance
//! then reads the true state, as it always did.
//!
//! A recovery study's file has the same table: its `refresh_s` list sets the USBL's refresh
//! and the platform carries the transceiver. There, and wherever `filter = "reset"` (the
//! recovery study's rule), a field left out takes the study's figure
//! ([`NavigationSpec::recovery_study`]) instead of the scenario default.
//!
//! ```toml
//! [navigation]
//! filter = "ekf"                  # the error-state Kalman filter; "reset", the study's rule
//! [navigation.imu]                # every physics step; the KVH 1750 class by default
//! accel_bias_mg = 2.0
//! [navigation.dvl]                # bottom track within its altitudes, else water track
//! rate_hz = 5.0
//! [navigation.usbl]               # position fixes from range and bearing, late by travel time
//! refresh_s = 1.0
//! [navigation.depth]
//! [navigation.compass]
//! [navigation.gps]                # at the surface only
//! ```

use crate::error::{Fields, InputError};
use serde::{Deserialize, Serialize};

/// `[navigation]`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct NavigationSpec {
    /// The estimator: `"ekf"` or the recovery study's `"reset"`.
    #[serde(default)]
    pub filter: FilterKind,
    /// The reset rule's figures (`filter = "reset"` only).
    #[serde(default)]
    pub reset: Option<ResetSpec>,
    /// The inertial measurement unit (every physics step). Its figures by default when the
    /// table is omitted: a navigation suite always has one.
    #[serde(default)]
    pub imu: ImuSpec,
    /// A Doppler velocity log.
    #[serde(default)]
    pub dvl: Option<DvlSpec>,
    /// Ultra-short baseline acoustic position fixes.
    #[serde(default)]
    pub usbl: Option<UsblSpec>,
    /// The depth (pressure) sensor.
    #[serde(default)]
    pub depth: Option<DepthSpec>,
    /// A magnetic compass (heading).
    #[serde(default)]
    pub compass: Option<CompassSpec>,
    /// A vertical gyro (roll and pitch: Magrino 1991's navigator suite has one).
    #[serde(default)]
    pub vertical_gyro: Option<CompassSpec>,
    /// GPS, when the vehicle is at the surface.
    #[serde(default)]
    pub gps: Option<GpsSpec>,
    /// Terrain-aided navigation: the floor depth measured (depth plus an altimeter's range)
    /// matched against the terrain grid by a particle filter, whose agreement is a position
    /// fix.
    #[serde(default)]
    pub terrain_matching: Option<TerrainMatchingSpec>,
    /// Where the estimate starts, against the truth at t = 0: per-axis standard deviations.
    #[serde(default)]
    pub initial: InitialErrorSpec,
}

/// Which estimator.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum FilterKind {
    /// An error-state (indirect) extended Kalman filter over position, velocity, attitude and
    /// both IMU biases.
    #[default]
    Ekf,
    /// The recovery study's rule (§2.3 I): the IMU integrated between USBL fixes, each fix
    /// of position *and attitude* replacing the estimate, the velocity and the accelerometers'
    /// bias corrected from the position's innovation. A real USBL measures no attitude: kept
    /// to reproduce the study's reading ([`crate::recovery::nav::Navigator`]).
    Reset,
}

/// The reset rule's own figures (`[navigation.reset]`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ResetSpec {
    /// Each fix's attitude error per axis, standard deviation (°; the study's ±0.1°).
    pub attitude_deg: f64,
    /// Time constant of the velocity and bias correction from the fixes (s).
    pub velocity_time_constant_s: f64,
}

impl Default for ResetSpec {
    fn default() -> ResetSpec {
        ResetSpec {
            attitude_deg: 0.1,
            velocity_time_constant_s: 1.0,
        }
    }
}

/// The IMU's errors (the recovery study's KVH 1750 class figures by default).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ImuSpec {
    /// Accelerometer bias, per axis, standard deviation of its draw for the run (mg).
    pub accel_bias_mg: f64,
    /// Gyro bias, per axis, standard deviation of its draw (°/h).
    pub gyro_bias_degph: f64,
    /// Accelerometer white noise density (mg/√Hz).
    pub accel_noise_mg_per_rthz: f64,
    /// Gyro angle random walk (°/√h).
    pub gyro_arw_deg_per_rth: f64,
}

impl Default for ImuSpec {
    fn default() -> ImuSpec {
        ImuSpec {
            accel_bias_mg: 2.0,
            gyro_bias_degph: 2.0,
            accel_noise_mg_per_rthz: 0.12,
            gyro_arw_deg_per_rth: 0.012,
        }
    }
}

/// A Doppler velocity log: the velocity in the body axes, over the floor (bottom track) when
/// the floor is within its altitudes, else through the water (water track, noisier and
/// blind to the current).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DvlSpec {
    /// Pings a second (Hz).
    pub rate_hz: f64,
    /// Bottom-track noise per axis, standard deviation (m/s).
    pub noise_mps: f64,
    /// Scale-factor error, standard deviation of its draw for the run (fraction: 0.002 is
    /// 0.2 %).
    pub scale_factor: f64,
    /// The lowest altitude it locks on the floor at (m).
    pub min_altitude_m: f64,
    /// The highest (m).
    pub max_altitude_m: f64,
    /// Water-track noise per axis (m/s); the filter counts the unknown current in it too.
    pub water_track_noise_mps: f64,
}

impl Default for DvlSpec {
    fn default() -> DvlSpec {
        DvlSpec {
            rate_hz: 5.0,
            noise_mps: 0.01,
            scale_factor: 0.002,
            min_altitude_m: 0.5,
            max_altitude_m: 80.0,
            water_track_noise_mps: 0.1,
        }
    }
}

/// USBL fixes: the position from a transceiver's range and bearing to the vehicle's
/// transponder, the error growing with slant range, each fix late by the sound's travel time
/// (out and back, plus the fix sent down to the vehicle).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct UsblSpec {
    /// Time between fixes (s). A study's `refresh_s` list sets it.
    pub refresh_s: f64,
    /// The transceiver's position (m, NED). Left out: on the platform when the scenario has
    /// one (and always in a study), else at the surface above the origin.
    pub transceiver_ned_m: Option<[f64; 3]>,
    /// Error per axis as a fraction of the slant range (0.002 is 0.2 %, typical).
    pub range_fraction: f64,
    /// The least error per axis, whatever the range (m).
    pub min_error_m: f64,
    /// The farthest fix (m): beyond it none comes.
    pub max_range_m: f64,
    /// Speed of sound in the water (m/s): the fix arrives late by 3 × range / speed.
    pub sound_speed_mps: f64,
    /// Whether the filter puts a late fix where it was measured (its state history replayed)
    /// or, false, as if measured when it arrived.
    pub compensate_latency: bool,
    /// Whether fixes arrive late at all; false, at once (an idealised USBL, as the recovery
    /// study assumes).
    pub latency: bool,
    /// The chance that a fix is lost (0 to 1), drawn from the run's seed.
    pub dropout: f64,
}

impl Default for UsblSpec {
    fn default() -> UsblSpec {
        UsblSpec {
            refresh_s: 1.0,
            transceiver_ned_m: None,
            range_fraction: 0.002,
            min_error_m: 0.05,
            max_range_m: 2000.0,
            sound_speed_mps: 1500.0,
            compensate_latency: true,
            latency: true,
            dropout: 0.0,
        }
    }
}

/// The depth sensor.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DepthSpec {
    /// Readings a second (Hz).
    pub rate_hz: f64,
    /// Noise, standard deviation (m).
    pub noise_m: f64,
}

impl Default for DepthSpec {
    fn default() -> DepthSpec {
        DepthSpec {
            rate_hz: 10.0,
            noise_m: 0.02,
        }
    }
}

/// A compass (or an AHRS's heading).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CompassSpec {
    /// Readings a second (Hz).
    pub rate_hz: f64,
    /// Noise, standard deviation (°).
    pub noise_deg: f64,
}

impl Default for CompassSpec {
    fn default() -> CompassSpec {
        CompassSpec {
            rate_hz: 10.0,
            noise_deg: 0.5,
        }
    }
}

/// GPS: position fixes while the antenna is out of the water.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct GpsSpec {
    /// Fixes a second (Hz).
    pub rate_hz: f64,
    /// Horizontal error per axis, standard deviation (m).
    pub noise_m: f64,
    /// The deepest the vehicle may be for a fix (m).
    pub max_depth_m: f64,
}

impl Default for GpsSpec {
    fn default() -> GpsSpec {
        GpsSpec {
            rate_hz: 1.0,
            noise_m: 2.0,
            max_depth_m: 0.3,
        }
    }
}

/// Terrain-aided navigation's figures.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TerrainMatchingSpec {
    /// Particles.
    pub particles: u32,
    /// Time between updates (s).
    pub period_s: f64,
    /// The altimeter's noise, standard deviation (m).
    pub altimeter_noise_m: f64,
    /// The altimeter's reach (m): no update farther from the floor.
    pub max_altitude_m: f64,
    /// The map's own error, standard deviation (m).
    pub map_error_m: f64,
    /// The particles' first spread round the estimate, per axis (m).
    pub search_m: f64,
    /// How fast the particles spread between updates (m/√s): the dead reckoning's growth of
    /// error they allow for.
    pub drift_mps: f64,
    /// Spread given to copies at resampling (m).
    pub roughening_m: f64,
    /// Time between fixes given to the main filter (s).
    pub fix_every_s: f64,
    /// The particles' largest spread (m) for their mean to be a fix.
    pub fix_spread_m: f64,
    /// The least standard deviation a fix is given (m): successive fixes share the map's
    /// errors and the particles' history, so each is worth less than its spread says.
    pub min_fix_sigma_m: f64,
}

impl Default for TerrainMatchingSpec {
    fn default() -> TerrainMatchingSpec {
        TerrainMatchingSpec {
            particles: 1000,
            period_s: 1.0,
            altimeter_noise_m: 0.5,
            max_altitude_m: 300.0,
            map_error_m: 1.0,
            search_m: 100.0,
            drift_mps: 0.1,
            roughening_m: 1.0,
            fix_every_s: 10.0,
            fix_spread_m: 30.0,
            min_fix_sigma_m: 5.0,
        }
    }
}

/// The estimate's error at t = 0, per axis, standard deviations: drawn for the run and the
/// filter's first covariance.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct InitialErrorSpec {
    /// Position (m).
    pub position_m: f64,
    /// Velocity (m/s).
    pub velocity_mps: f64,
    /// Attitude (°).
    pub attitude_deg: f64,
    /// A known offset of the position estimate from the truth at t = 0 (m, NED), added to the
    /// drawn error: a vehicle that starts with its position wrong by this much.
    pub offset_ned_m: [f64; 3],
}

impl Default for InitialErrorSpec {
    fn default() -> InitialErrorSpec {
        InitialErrorSpec {
            position_m: 0.5,
            velocity_mps: 0.02,
            attitude_deg: 0.2,
            offset_ned_m: [0.0; 3],
        }
    }
}

/// Where a `[navigation]` table is read: the rules differ a little.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Place {
    /// A scenario file; `recovery`: it has a `[recovery]` approach (into a platform's cage).
    Scenario {
        /// Whether the scenario has a `[recovery]`.
        recovery: bool,
    },
    /// A recovery study's file.
    Study,
}

impl NavigationSpec {
    /// The recovery study's figures (§2.3 I): the KVH 1750 class IMU (2 mg, 2 °/h), USBL fixes
    /// of ±0.01 m (and, for the reset rule, ±0.1°) with no error growing with range and no
    /// latency, the estimate starting as a fix leaves it; the reset rule. A study file's
    /// `[navigation]`, and a scenario's with `filter = "reset"`, start from these.
    pub fn recovery_study() -> NavigationSpec {
        NavigationSpec {
            filter: FilterKind::Reset,
            reset: Some(ResetSpec::default()),
            imu: ImuSpec::default(),
            usbl: Some(UsblSpec {
                refresh_s: 0.1,
                transceiver_ned_m: None,
                range_fraction: 0.0,
                min_error_m: 0.01,
                max_range_m: 2500.0,
                sound_speed_mps: 1500.0,
                compensate_latency: true,
                latency: false,
                dropout: 0.0,
            }),
            initial: InitialErrorSpec {
                position_m: 0.01,
                velocity_mps: 0.001,
                attitude_deg: 0.1,
                offset_ned_m: [0.0; 3],
            },
            ..NavigationSpec::default()
        }
    }

    /// A `[navigation]` table read in `place`: in a study, or with `filter = "reset"`, the
    /// fields it leaves out take [`NavigationSpec::recovery_study`]'s figures; else the
    /// defaults. The error names the field.
    pub fn from_table(table: toml::Table, place: Place) -> Result<NavigationSpec, String> {
        let reset = table.get("filter").and_then(toml::Value::as_str) == Some("reset");
        if place == Place::Study {
            if let Some(u) = table.get("usbl").and_then(toml::Value::as_table) {
                for (key, why) in [
                    ("refresh_s", "the study's refresh_s list sets it"),
                    (
                        "transceiver_ned_m",
                        "in a study the transceiver rides on the platform",
                    ),
                ] {
                    if u.contains_key(key) {
                        return Err(format!("navigation.usbl.{key}: {why}"));
                    }
                }
            }
        }
        if place != Place::Study && !reset {
            return toml::Value::Table(table).try_into().map_err(field_error);
        }
        let toml::Value::Table(mut base) = toml::Value::try_from(Self::recovery_study())
            .map_err(|e| format!("the study's figures: {e}"))?
        else {
            return Err("the study's figures are not a table".into());
        };
        if !reset {
            // The study's conditions with the Kalman filter: no reset figures.
            base.remove("reset");
        }
        for (key, value) in table {
            match (base.get_mut(&key), value) {
                (Some(toml::Value::Table(b)), toml::Value::Table(v)) => b.extend(v),
                (_, value) => {
                    base.insert(key, value);
                }
            }
        }
        toml::Value::Table(base).try_into().map_err(field_error)
    }

    /// Checks every field (`f` names `[navigation]`'s table in errors) for `place`.
    pub fn check(&self, f: &Fields, place: Place) -> Result<(), InputError> {
        self.check_filter(f, place)?;
        let imu = f.table("imu");
        imu.in_range("accel_bias_mg", self.imu.accel_bias_mg, 0.0, 100.0, "mg")?;
        imu.in_range(
            "gyro_bias_degph",
            self.imu.gyro_bias_degph,
            0.0,
            3600.0,
            "°/h",
        )?;
        imu.in_range(
            "accel_noise_mg_per_rthz",
            self.imu.accel_noise_mg_per_rthz,
            0.0,
            10.0,
            "mg/√Hz",
        )?;
        imu.in_range(
            "gyro_arw_deg_per_rth",
            self.imu.gyro_arw_deg_per_rth,
            0.0,
            10.0,
            "°/√h",
        )?;
        let rate = |t: &Fields, v: f64| t.in_range("rate_hz", v, 0.01, 1000.0, "Hz");
        if let Some(d) = &self.dvl {
            let t = f.table("dvl");
            rate(&t, d.rate_hz)?;
            t.in_range("noise_mps", d.noise_mps, 1e-6, 1.0, "m/s")?;
            t.in_range("scale_factor", d.scale_factor, 0.0, 0.1, "")?;
            t.in_range("min_altitude_m", d.min_altitude_m, 0.0, 1000.0, "m")?;
            t.in_range(
                "max_altitude_m",
                d.max_altitude_m,
                d.min_altitude_m,
                6000.0,
                "m",
            )?;
            t.in_range(
                "water_track_noise_mps",
                d.water_track_noise_mps,
                1e-6,
                5.0,
                "m/s",
            )?;
        }
        if let Some(u) = &self.usbl {
            let t = f.table("usbl");
            t.in_range("refresh_s", u.refresh_s, 0.01, 3600.0, "s")?;
            for (i, c) in u.transceiver_ned_m.iter().flatten().enumerate() {
                let far = crate::limits::MAX_START_M;
                t.in_range(&format!("transceiver_ned_m[{i}]"), *c, -far, far, "m")?;
            }
            t.in_range("range_fraction", u.range_fraction, 0.0, 0.1, "")?;
            t.in_range("min_error_m", u.min_error_m, 1e-4, 100.0, "m")?;
            t.in_range("max_range_m", u.max_range_m, 1.0, 20_000.0, "m")?;
            t.in_range("sound_speed_mps", u.sound_speed_mps, 1300.0, 1700.0, "m/s")?;
            t.in_range("dropout", u.dropout, 0.0, 1.0, "")?;
            let latency_s = 3.0 * u.max_range_m / u.sound_speed_mps;
            if latency_s > super::MAX_LATENCY_S {
                return Err(t.invalid(
                    "max_range_m",
                    format!(
                        "a fix from {} m arrives {latency_s:.1} s late, past the {} s the \
                         filter keeps of its history",
                        u.max_range_m,
                        super::MAX_LATENCY_S
                    ),
                ));
            }
        }
        if let Some(d) = &self.depth {
            let t = f.table("depth");
            rate(&t, d.rate_hz)?;
            t.in_range("noise_m", d.noise_m, 1e-6, 10.0, "m")?;
        }
        for (name, sensor) in [
            ("compass", &self.compass),
            ("vertical_gyro", &self.vertical_gyro),
        ] {
            if let Some(c) = sensor {
                let t = f.table(name);
                rate(&t, c.rate_hz)?;
                t.in_range("noise_deg", c.noise_deg, 1e-4, 30.0, "°")?;
            }
        }
        if let Some(g) = &self.gps {
            let t = f.table("gps");
            rate(&t, g.rate_hz)?;
            t.in_range("noise_m", g.noise_m, 1e-3, 100.0, "m")?;
            t.in_range("max_depth_m", g.max_depth_m, 0.0, 10.0, "m")?;
        }
        if let Some(m) = &self.terrain_matching {
            let t = f.table("terrain_matching");
            t.in_range("particles", f64::from(m.particles), 50.0, 20_000.0, "")?;
            t.in_range("period_s", m.period_s, 0.05, 600.0, "s")?;
            t.in_range("altimeter_noise_m", m.altimeter_noise_m, 1e-3, 100.0, "m")?;
            t.in_range("max_altitude_m", m.max_altitude_m, 1.0, 6000.0, "m")?;
            t.in_range("map_error_m", m.map_error_m, 0.0, 100.0, "m")?;
            t.in_range("search_m", m.search_m, 0.1, 10_000.0, "m")?;
            t.in_range("drift_mps", m.drift_mps, 0.0, 10.0, "m/√s")?;
            t.in_range("roughening_m", m.roughening_m, 0.0, 100.0, "m")?;
            t.in_range("fix_every_s", m.fix_every_s, 0.05, 3600.0, "s")?;
            t.in_range("fix_spread_m", m.fix_spread_m, 0.1, 10_000.0, "m")?;
            t.in_range("min_fix_sigma_m", m.min_fix_sigma_m, 0.01, 1000.0, "m")?;
        }
        let t = f.table("initial");
        t.in_range("position_m", self.initial.position_m, 0.0, 1000.0, "m")?;
        for (i, o) in self.initial.offset_ned_m.iter().enumerate() {
            t.in_range(&format!("offset_ned_m[{i}]"), *o, -10_000.0, 10_000.0, "m")?;
        }
        t.in_range("velocity_mps", self.initial.velocity_mps, 0.0, 10.0, "m/s")?;
        t.in_range("attitude_deg", self.initial.attitude_deg, 0.0, 30.0, "°")?;
        Ok(())
    }

    /// The rules of the filter and the place.
    fn check_filter(&self, f: &Fields, place: Place) -> Result<(), InputError> {
        match self.filter {
            FilterKind::Ekf => {
                if self.reset.is_some() {
                    return Err(f.invalid(
                        "reset",
                        "[navigation.reset] is the reset rule's: it needs filter = \"reset\"",
                    ));
                }
            }
            FilterKind::Reset => {
                if place == (Place::Scenario { recovery: false }) {
                    return Err(f.invalid(
                        "filter",
                        "\"reset\" is the recovery study's rule, whose fixes come from the \
                         platform: it needs a [recovery] approach (or \"ekf\")",
                    ));
                }
                for (name, given) in [
                    ("dvl", self.dvl.is_some()),
                    ("depth", self.depth.is_some()),
                    ("compass", self.compass.is_some()),
                    ("vertical_gyro", self.vertical_gyro.is_some()),
                    ("gps", self.gps.is_some()),
                    ("terrain_matching", self.terrain_matching.is_some()),
                ] {
                    if given {
                        return Err(f.invalid(
                            name,
                            "the reset rule takes the IMU and the USBL's fixes only: \
                             filter = \"ekf\" fuses other sensors",
                        ));
                    }
                }
                let Some(u) = &self.usbl else {
                    return Err(f.invalid("usbl", "the reset rule needs the USBL's fixes"));
                };
                if u.range_fraction > 0.0 || u.latency || u.dropout > 0.0 {
                    return Err(f.table("usbl").invalid(
                        "latency",
                        "range_fraction, latency and dropout need filter = \"ekf\" (the reset \
                         rule takes every fix as it comes, with the fixed min_error_m)",
                    ));
                }
                let r = self.reset.unwrap_or_default();
                let t = f.table("reset");
                t.in_range("attitude_deg", r.attitude_deg, 0.0, 30.0, "°")?;
                t.in_range(
                    "velocity_time_constant_s",
                    r.velocity_time_constant_s,
                    0.01,
                    1e4,
                    "s",
                )?;
            }
        }
        if place == Place::Study {
            if self.terrain_matching.is_some() {
                return Err(f.invalid(
                    "terrain_matching",
                    "a recovery study has no terrain to match against",
                ));
            }
            if self.usbl.is_none() {
                return Err(f.invalid("usbl", "a recovery study's runs need the USBL's fixes"));
            }
        }
        Ok(())
    }

    /// The sensors in words, for `dynasim check`: "IMU, DVL 5 Hz, USBL every 1 s, depth, compass".
    pub fn describe(&self) -> String {
        self.describe_usbl(|u| format!("USBL every {} s", u.refresh_s))
    }

    /// As [`NavigationSpec::describe`], for a study (whose cells set the USBL's refresh).
    pub fn describe_in_study(&self) -> String {
        self.describe_usbl(|u| {
            let error = if u.range_fraction > 0.0 {
                format!(
                    "{} of the range, at least {} m",
                    u.range_fraction, u.min_error_m
                )
            } else {
                format!("{} m", u.min_error_m)
            };
            let late = if u.latency {
                ", late by travel time"
            } else {
                ""
            };
            format!("USBL at each cell's refresh ({error}{late})")
        })
    }

    fn describe_usbl(&self, usbl: impl Fn(&UsblSpec) -> String) -> String {
        let mut parts = vec!["IMU".to_string()];
        if let Some(d) = &self.dvl {
            parts.push(format!("DVL {} Hz", d.rate_hz));
        }
        if let Some(u) = &self.usbl {
            parts.push(usbl(u));
        }
        if let Some(d) = &self.depth {
            parts.push(format!("depth {} Hz", d.rate_hz));
        }
        if let Some(c) = &self.compass {
            parts.push(format!("compass {} Hz", c.rate_hz));
        }
        if let Some(c) = &self.vertical_gyro {
            parts.push(format!("vertical gyro {} Hz", c.rate_hz));
        }
        if let Some(g) = &self.gps {
            parts.push(format!("GPS {} Hz at the surface", g.rate_hz));
        }
        if let Some(m) = &self.terrain_matching {
            parts.push(format!("terrain matching ({} particles)", m.particles));
        }
        match self.filter {
            FilterKind::Ekf => format!("{} into an error-state Kalman filter", parts.join(", ")),
            FilterKind::Reset => format!(
                "{} by the recovery study's reset rule (fixes of position and attitude)",
                parts.join(", ")
            ),
        }
    }
}

/// A table's error with the field it is about: "navigation.usbl.latency: invalid type ...".
fn field_error(e: toml::de::Error) -> String {
    // The error names its keys only in its text ("…\nin `usbl.latency`").
    let text = e.to_string();
    let keys = text
        .lines()
        .find_map(|l| l.strip_prefix("in `").and_then(|k| k.strip_suffix('`')));
    let message = e.message().trim();
    match keys {
        Some(k) => format!("navigation.{k}: {message}"),
        None => format!("navigation: {message}"),
    }
}

/// `deserialize_with` for a scenario's `[navigation]` ([`NavigationSpec::from_table`]; whether
/// the scenario has a `[recovery]` matters only to the check).
pub fn scenario_navigation<'de, D: serde::Deserializer<'de>>(
    d: D,
) -> Result<Option<NavigationSpec>, D::Error> {
    let table = toml::Table::deserialize(d)?;
    NavigationSpec::from_table(table, Place::Scenario { recovery: false })
        .map(Some)
        .map_err(serde::de::Error::custom)
}

/// `deserialize_with` for a study's `[navigation]`.
pub fn study_navigation<'de, D: serde::Deserializer<'de>>(
    d: D,
) -> Result<NavigationSpec, D::Error> {
    let table = toml::Table::deserialize(d)?;
    NavigationSpec::from_table(table, Place::Study).map_err(serde::de::Error::custom)
}
