//! A scenario run in its world: [`WorldRun`] wraps the simulation's [`ScenarioRun`] and, each
//! tick after the hydrodynamic step, resolves the hull's contacts with the terrain and the
//! obstacles, takes the sensor readings and lets the obstacle avoider look at them (the data
//! flow of ARCHITECTURE.md's "One tick": … → hydrodynamic step → collision → sensors →
//! recorder).

use crate::collision::{CollisionWorld, Contact, Hull, Surface};
use crate::esri::GridError;
use crate::terrain::Terrain;
use dynasim_sim::avoider::{Avoider, AvoiderEvent};
use dynasim_sim::guard::{Phase, StepError};
use dynasim_sim::recovery::approach::ApproachEvent;
use dynasim_sim::recovery::platform::{Cage, Platform, PlatformPose};
use dynasim_sim::scenario_run::CommandRefused;
use dynasim_sim::sensors::{Echo, RayCaster, Sensors};
use dynasim_sim::{InputError, Scenario, ScenarioRun, VehicleState};
use glam::DVec3;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// A collision: when, where, with what, how hard.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactEvent {
    /// Simulated time (s).
    pub t_s: f64,
    /// The contact.
    pub contact: Contact,
}

impl std::fmt::Display for ContactEvent {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let c = &self.contact;
        let p = c.position_ned_m;
        write!(
            f,
            "t = {:.2} s: contact with {} at ({:.2}, {:.2}, {:.2}) m NED, {:.3} m/s into it",
            self.t_s, c.surface, p.x, p.y, p.z, c.normal_speed_mps
        )
    }
}

/// Something that happened in the world, for the log.
#[derive(Debug, Clone, PartialEq)]
pub enum WorldEvent {
    /// The hull struck a surface (the first step of a contact with it after a second
    /// without).
    Contact(ContactEvent),
    /// The avoider acted.
    Avoider {
        /// Simulated time (s).
        t_s: f64,
        /// What it did.
        event: AvoiderEvent,
    },
    /// The scenario's approach into the platform's cage started, arrived or gave up.
    Recovery {
        /// Simulated time (s).
        t_s: f64,
        /// What happened.
        event: ApproachEvent,
    },
    /// A scenario command could not be carried out when it came due (the run went on
    /// without it).
    CommandRefused(CommandRefused),
}

impl std::fmt::Display for WorldEvent {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            WorldEvent::Contact(c) => c.fmt(f),
            WorldEvent::Recovery { event, .. } => event.fmt(f),
            WorldEvent::CommandRefused(c) => c.fmt(f),
            WorldEvent::Avoider { t_s, event } => match event {
                AvoiderEvent::Started { echo_ned_m: e, side } => write!(
                    f,
                    "t = {t_s:.2} s: obstacle on the path, echo at ({:.2}, {:.2}, {:.2}) m NED; passing it to {}",
                    e.x,
                    e.y,
                    e.z,
                    if *side > 0.0 { "starboard" } else { "port" }
                ),
                AvoiderEvent::Replanned => write!(
                    f,
                    "t = {t_s:.2} s: the obstacle is bigger than first seen; emergency waypoints moved"
                ),
                AvoiderEvent::Rejoined { at_ned_m: p } => write!(
                    f,
                    "t = {t_s:.2} s: past the obstacle, back on the path at ({:.2}, {:.2}, {:.2}) m NED",
                    p.x, p.y, p.z
                ),
            },
        }
    }
}

/// Why a scenario's world could not be set up.
#[derive(Debug, thiserror::Error)]
pub enum WorldError {
    /// The terrain file is bad.
    #[error(transparent)]
    Terrain(#[from] GridError),
    /// The grid file the scenario's `terrain` names cannot be used.
    #[error("{}: terrain: {source}", scenario.display())]
    TerrainFile {
        /// The scenario file.
        scenario: PathBuf,
        /// What is wrong with the grid.
        source: GridError,
    },
    /// The scenario's `terrain` names something that cannot be a terrain.
    #[error("{}: terrain: {message}", scenario.display())]
    TerrainName {
        /// The scenario file.
        scenario: PathBuf,
        /// What was wrong.
        message: String,
    },
    /// The scenario does not fit the terrain (a start outside its water, a mission outside it).
    #[error(transparent)]
    Input(#[from] InputError),
}

/// Resolves the scenario's terrain (a name, or a file relative to the scenario) and, when the
/// scenario gives no start position, puts the vehicle at the terrain's default start pose.
/// A start outside the terrain's water, or a mission point outside the terrain, is an error
/// naming the field and the terrain's extent ([`crate::water`]).
pub fn prepare(scenario: &mut Scenario) -> Result<Option<Terrain>, WorldError> {
    let Some(name) = scenario.spec.terrain.clone() else {
        return Ok(None);
    };
    let (terrain, described) = match name.as_str() {
        "pool" => (Terrain::load(&name)?, "the NPS pool".to_string()),
        "harbor" | "bay" => (
            Terrain::load(&name)?,
            format!("the {name} grid (terrains/{name}.asc)"),
        ),
        path => {
            let p = Path::new(path);
            let is_grid = [".asc", ".tif", ".tiff"].iter().any(|x| path.ends_with(x));
            if !is_grid || p.file_stem().is_none_or(|s| s.is_empty()) {
                return Err(WorldError::TerrainName {
                    scenario: scenario.path.clone(),
                    message: format!(
                        "`{path}`: expected pool, harbor, bay or an elevation grid file \
                         (ESRI ASCII .asc, GeoTIFF .tif)"
                    ),
                });
            }
            let full: PathBuf = if p.is_relative() {
                scenario
                    .path
                    .parent()
                    .map_or_else(|| p.to_path_buf(), |d| d.join(p))
            } else {
                p.to_path_buf()
            };
            let t = Terrain::load(&full.to_string_lossy()).map_err(|source| {
                WorldError::TerrainFile {
                    scenario: scenario.path.clone(),
                    source,
                }
            })?;
            (t, format!("the grid {}", full.display()))
        }
    };
    crate::water::check(scenario, &terrain, &described)?;
    if !scenario.position_given() {
        let start = terrain.default_start();
        scenario.start_at(start.position_ned_m, start.yaw_deg)?;
    }
    Ok(Some(terrain))
}

/// A scenario stepped in its world.
#[derive(Debug)]
pub struct WorldRun {
    /// The simulation and its schedule.
    pub run: ScenarioRun,
    /// The terrain, if the scenario names one.
    pub terrain: Option<Terrain>,
    /// Terrain and obstacle colliders.
    pub collision: CollisionWorld,
    /// Sonars, altimeter, depth sensor.
    pub sensors: Sensors,
    /// The obstacle avoider, if the scenario has one.
    pub avoider: Option<Avoider>,
    /// Every event so far, in time order.
    pub events: Vec<WorldEvent>,
    /// Steps that ended in contact with something.
    pub contact_steps: u64,
    /// The hull's half extents along the body axes (m).
    pub hull_half_m: DVec3,
    /// The recovery platform, its cage and the cage's colliders in the platform's frame.
    pub platform: Option<PlatformWorld>,
    /// When each surface was last in contact (s).
    last_contact_s: Vec<(Surface, f64)>,
    unlogged_contact: Option<ContactEvent>,
}

/// Everything of a [`WorldRun`] that changes as it runs (the scenario run, the sensors, the
/// avoider, the events and contacts so far): [`WorldRun::snapshot`] takes it,
/// [`WorldRun::restore`] puts the run back to it. The terrain, the colliders and the
/// platform's motion never change in a run, so they are not copied.
#[derive(Debug, Clone)]
pub struct WorldSnapshot {
    run: ScenarioRun,
    sensors: Sensors,
    avoider: Option<Avoider>,
    events: Vec<WorldEvent>,
    contact_steps: u64,
    last_contact_s: Vec<(Surface, f64)>,
    unlogged_contact: Option<ContactEvent>,
}

impl WorldSnapshot {
    /// Simulated time of the snapshot (s).
    pub fn t_s(&self) -> f64 {
        self.run.sim.time_s()
    }

    /// The scenario run as it was.
    pub fn run(&self) -> &ScenarioRun {
        &self.run
    }
}

/// The moving recovery platform: where it is at any time and the colliders of its cage and
/// forbidden zones, fixed in its frame.
#[derive(Debug)]
pub struct PlatformWorld {
    /// Its motion.
    pub platform: Platform,
    /// Its cage.
    pub cage: Cage,
    /// The zones' colliders, in the platform's frame.
    pub collision: CollisionWorld,
}

impl PlatformWorld {
    /// Meets the vehicle's step with the platform: the hull is swept and pushed out, and its
    /// velocities take the contact's impulses, in the platform's frame, the velocities
    /// relative to the platform (so a moving wall strikes as hard as it should). `before` is
    /// the vehicle's origin before the step at `t0_s`; `s` its state after it at `t1_s`.
    fn respond(
        &self,
        hull: &Hull,
        before: DVec3,
        (t0_s, t1_s): (f64, f64),
        s: &mut VehicleState,
    ) -> Option<Contact> {
        let (p0, p1) = (self.platform.pose(t0_s), self.platform.pose(t1_s));
        let r = p1.world_from_platform();
        let q = s.world_from_body;
        let v = q * DVec3::new(s.nu[0], s.nu[1], s.nu[2]);
        let w_platform = DVec3::new(0.0, 0.0, p1.yaw_rate_radps);
        let v_rel = q.conjugate() * (v - p1.point_velocity_ned_mps(s.position_ned_m));
        let w_rel = DVec3::new(s.nu[3], s.nu[4], s.nu[5]) - q.conjugate() * w_platform;
        let mut rel = VehicleState {
            position_ned_m: p1.to_platform(s.position_ned_m),
            world_from_body: r.conjugate() * q,
            nu: [v_rel.x, v_rel.y, v_rel.z, w_rel.x, w_rel.y, w_rel.z],
        };
        let c = self
            .collision
            .respond(hull, p0.to_platform(before), &mut rel)?;
        // Back to the world, the platform's motion added again.
        let p = p1.to_world(rel.position_ned_m);
        let q = r * rel.world_from_body;
        let v_b = DVec3::new(rel.nu[0], rel.nu[1], rel.nu[2])
            + q.conjugate() * p1.point_velocity_ned_mps(p);
        let w_b = DVec3::new(rel.nu[3], rel.nu[4], rel.nu[5]) + q.conjugate() * w_platform;
        *s = VehicleState {
            position_ned_m: p,
            world_from_body: q,
            nu: [v_b.x, v_b.y, v_b.z, w_b.x, w_b.y, w_b.z],
        };
        Some(Contact {
            position_ned_m: p,
            normal_ned: r * c.normal_ned,
            ..c
        })
    }
}

/// What the sonars and the altimeter see: the world's colliders and, where there is one, the
/// platform's cage and zones where the platform is at the ping.
struct Surroundings<'a> {
    world: &'a CollisionWorld,
    platform: Option<(&'a CollisionWorld, PlatformPose)>,
}

impl RayCaster for Surroundings<'_> {
    fn cast(&self, origin_ned_m: DVec3, dir_ned: DVec3, max_m: f64) -> Option<Echo> {
        let fixed = self.world.cast(origin_ned_m, dir_ned, max_m);
        let Some((zones, pose)) = &self.platform else {
            return fixed;
        };
        let r = pose.world_from_platform();
        let moving = zones
            .cast(
                pose.to_platform(origin_ned_m),
                r.conjugate() * dir_ned,
                max_m,
            )
            .map(|e| Echo {
                normal_ned: r * e.normal_ned,
                ..e
            });
        match (fixed, moving) {
            (Some(a), Some(b)) => Some(if b.range_m < a.range_m { b } else { a }),
            (a, b) => a.or(b),
        }
    }
}

/// A contact with a surface touched less than this long ago continues the same collision (s).
const SAME_COLLISION_S: f64 = 1.0;

impl WorldRun {
    /// Sets up `scenario` (prepared by [`prepare`]) in `terrain`; the first sensor readings
    /// are taken at time 0.
    pub fn new(scenario: &Scenario, terrain: Option<Terrain>) -> WorldRun {
        let run = ScenarioRun::new(scenario);
        let mut collision = match &terrain {
            Some(t) => CollisionWorld::for_terrain(t),
            None => CollisionWorld::open_water(),
        };
        collision.add_obstacles(&scenario.spec.obstacles);
        let spec = scenario.spec.sensors.clone().unwrap_or_default();
        let v = &scenario.model.spec;
        let avoider = scenario
            .spec
            .avoider
            .clone()
            .filter(|_| run.mission.is_some())
            .map(|a| Avoider::new(a, &spec.sonar, v.beam_m));
        let mut w = WorldRun {
            sensors: Sensors::new(spec, scenario.spec.seed),
            hull_half_m: 0.5 * DVec3::new(v.length_m, v.beam_m, v.height_m),
            run,
            terrain,
            collision,
            avoider,
            events: Vec::new(),
            contact_steps: 0,
            platform: scenario
                .platform
                .as_ref()
                .map(|(platform, cage)| PlatformWorld {
                    platform: *platform,
                    cage: cage.clone(),
                    collision: CollisionWorld::platform_zones(&cage.zones()),
                }),
            last_contact_s: Vec::new(),
            unlogged_contact: None,
        };
        w.sense();
        w
    }

    /// Whether the run is over.
    pub fn finished(&self) -> bool {
        self.run.finished()
    }

    /// The run's state at this instant ([`WorldSnapshot`]); [`WorldRun::restore`] of it puts
    /// this run back there, and steps from it go exactly where steps from here go.
    pub fn snapshot(&self) -> WorldSnapshot {
        WorldSnapshot {
            run: self.run.clone(),
            sensors: self.sensors.clone(),
            avoider: self.avoider.clone(),
            events: self.events.clone(),
            contact_steps: self.contact_steps,
            last_contact_s: self.last_contact_s.clone(),
            unlogged_contact: self.unlogged_contact,
        }
    }

    /// Puts the run back to `snapshot`, taken of this run (or of another run of the same
    /// scenario: the terrain, colliders and platform are this run's).
    pub fn restore(&mut self, snapshot: &WorldSnapshot) {
        self.run.clone_from(&snapshot.run);
        self.sensors.clone_from(&snapshot.sensors);
        self.avoider.clone_from(&snapshot.avoider);
        self.events.clone_from(&snapshot.events);
        self.contact_steps = snapshot.contact_steps;
        self.last_contact_s.clone_from(&snapshot.last_contact_s);
        self.unlogged_contact = snapshot.unlogged_contact;
    }

    fn sense(&mut self) {
        let sim = &self.run.sim;
        let world = Surroundings {
            world: &self.collision,
            platform: self
                .platform
                .as_ref()
                .map(|pw| (&pw.collision, pw.platform.pose(sim.time_s()))),
        };
        self.sensors
            .update(sim.time_s(), sim.dt_s, &sim.state, &world);
        if let (Some(a), Some(m)) = (self.avoider.as_mut(), self.run.mission.as_mut()) {
            // The avoider flies where the vehicle thinks it is.
            let p = match &self.run.navigation {
                Some(n) => n.filter.position_ned_m,
                None => self.run.sim.state.position_ned_m,
            };
            if let Some(event) = a.update(
                p,
                &self.sensors.readings,
                &mut m.mission.follower,
                m.mission.law.as_mut(),
            ) {
                self.events.push(WorldEvent::Avoider {
                    t_s: self.run.sim.time_s(),
                    event,
                });
            }
        }
    }

    /// One tick: guidance, autopilots and the hydrodynamic step (the scenario run), then
    /// contacts, then the sonar switches of the step's commands, sensors and the avoider. A
    /// step the guard refuses ([`dynasim_sim::guard`]: a non-finite or impossible value in the
    /// hydrodynamic step or after the contact) ends the run: this and every later tick return
    /// its error, and the world keeps its last readings.
    pub fn step(&mut self) -> Result<(), StepError> {
        let before = self.run.sim.state.position_ned_m;
        let t0_s = self.run.sim.time_s();
        self.run.step()?;
        let hull = Hull {
            half_extents_m: self.hull_half_m,
            m_inv: self.run.sim.model.m_inv,
        };
        let mut s = self.run.sim.state;
        let contact = self.collision.respond(&hull, before, &mut s);
        let on_platform = self
            .platform
            .as_ref()
            .and_then(|pw| pw.respond(&hull, before, (t0_s, self.run.sim.time_s()), &mut s));
        self.run.sim.guard_state(&s, Phase::AfterContact)?;
        self.run.sim.state = s;
        // Navigation measures the step as it ended, contacts included, over the floor the
        // terrain puts under the vehicle.
        if self.run.navigation.is_some() {
            let p = s.position_ned_m;
            self.run.bottom_altitude_m = self
                .terrain
                .as_ref()
                .map(|t| t.depth_at_ned(p.x, p.y) - p.z);
            let map = self
                .terrain
                .as_ref()
                .map(|t| t as &dyn dynasim_sim::navigation::terrain::FloorMap);
            self.run.navigate_over(map);
        }
        if let Some(c) = contact {
            self.note_contact(c);
        }
        if let Some(c) = on_platform {
            self.note_contact(c);
        }
        if let Some(a) = self.run.approach.as_mut() {
            let t_s = self.run.sim.time_s();
            self.events.extend(
                a.events
                    .drain(..)
                    .map(|event| WorldEvent::Recovery { t_s, event }),
            );
        }
        self.events
            .extend(self.run.refused.drain(..).map(WorldEvent::CommandRefused));
        // Sonar switches the step's commands made act on this step's readings, as a switch
        // made live before the step does.
        for (i, on) in self.run.take_sonar_switches() {
            self.sensors.switch_sonar(i, on);
        }
        self.sense();
        Ok(())
    }

    /// Counts a step in contact; logs it when it starts a collision with that surface.
    fn note_contact(&mut self, c: Contact) {
        self.contact_steps += 1;
        let t_s = self.run.sim.time_s();
        let last = self
            .last_contact_s
            .iter_mut()
            .find(|(s, _)| *s == c.surface);
        let new = last
            .as_ref()
            .is_none_or(|(_, t)| t_s - *t > SAME_COLLISION_S);
        match last {
            Some(l) => l.1 = t_s,
            None => self.last_contact_s.push((c.surface, t_s)),
        }
        if !new {
            return;
        }
        let e = ContactEvent { t_s, contact: c };
        self.events.push(WorldEvent::Contact(e));
        if self
            .unlogged_contact
            .is_none_or(|u| u.contact.normal_speed_mps < c.normal_speed_mps)
        {
            self.unlogged_contact = Some(e);
        }
    }

    /// The contacts so far.
    pub fn contacts(&self) -> impl Iterator<Item = &ContactEvent> {
        self.events.iter().filter_map(|e| match e {
            WorldEvent::Contact(c) => Some(c),
            WorldEvent::Avoider { .. }
            | WorldEvent::Recovery { .. }
            | WorldEvent::CommandRefused(_) => None,
        })
    }

    /// The world's CSV columns, after the simulation's: the strongest contact since the last
    /// row (surface and speed into it), each sonar's range, altitude, measured depth, floor
    /// depth, and whether the avoider is flying emergency waypoints.
    pub fn csv_columns(&self) -> Vec<String> {
        let mut cols = vec![
            "contact_surface".to_string(),
            "contact_normal_speed_mps".to_string(),
        ];
        for s in &self.sensors.spec.sonar {
            cols.push(format!("sonar_{}_m", s.name));
        }
        cols.extend(
            ["altitude_m", "depth_sensor_m", "floor_depth_m", "avoiding"].map(str::to_string),
        );
        cols
    }

    /// This row's world cells (comma-separated, starting with a comma); consumes the contact
    /// latched since the last row.
    pub fn csv_cells(&mut self) -> String {
        let mut out = String::new();
        match self.take_row_contact() {
            Some(c) => {
                let _ = write!(out, ",{},{}", c.contact.surface, c.contact.normal_speed_mps);
            }
            None => out.push_str(",,"),
        }
        let mut values = Vec::with_capacity(8);
        self.world_values(&mut values);
        for v in values {
            out.push(',');
            if let Some(v) = v {
                let _ = write!(out, "{v}");
            }
        }
        out
    }

    /// The strongest contact since the last row (the first two world columns), taken: the
    /// next row starts afresh.
    pub fn take_row_contact(&mut self) -> Option<ContactEvent> {
        self.unlogged_contact.take()
    }

    /// The numeric world cells of this row, after the contact's two, appended to `out`: each
    /// sonar's range, altitude, measured depth, floor depth (`None` where a sensor sees
    /// nothing) and whether the avoider is flying emergency waypoints (0 or 1).
    pub fn world_values(&self, out: &mut Vec<Option<f64>>) {
        let r = &self.sensors.readings;
        out.extend(r.sonars.iter().map(|s| s.range_m));
        out.push(r.altitude_m);
        out.push(Some(r.depth_m));
        out.push(r.floor_depth_m);
        let avoiding = self.avoider.as_ref().is_some_and(Avoider::avoiding);
        out.push(Some(f64::from(u8::from(avoiding))));
    }
}
