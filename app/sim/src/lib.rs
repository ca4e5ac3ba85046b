//! dynasim's simulation core: vehicles as data, the 6-DOF hydrodynamic step, actuator
//! dynamics and casualties, the ocean current, kinematic mode, scenarios and the CSV recorder; the sensors (sonars,
//! altimeter, depth) and the obstacle avoider, which see the world through a ray caster.
//!
//! This crate knows nothing of windows, GPUs, egui or rerun: it hands out plain data that the
//! renderer, the panels and the rerun stream consume. Everything is f64 and deterministic: the
//! same scenario and seed give bit-identical output.
//!
//! Sources are cited by author and section: Magrino 1991 (C. Magrino, *Three Dimensional
//! Guidance for the NPS Autonomous Underwater Vehicle*, MSc thesis, Naval Postgraduate School,
//! 1991; its Appendix C is the DYNASIM user's manual), Lekkas & Fossen (A. M. Lekkas and
//! T. I. Fossen, *Line-of-Sight Guidance for Path Following of Marine Vehicles*) and the
//! REMUS 100 recovery paper (*trajectory planning and control for the underwater recovery of
//! an AUV (REMUS 100) onto a moving platform*; our copy names no authors).

pub mod actuators;
pub mod autopilot;
pub mod avoider;
pub mod catalog;
pub mod compare;
pub mod controls;
pub mod csv_log;
pub mod dynamics;
pub mod environment;
pub mod error;
pub mod files;
pub mod guard;
pub mod guidance;
pub mod holds;
pub mod limits;
pub mod linear;
pub mod manoeuvres;
pub mod math;
pub mod mission;
pub mod navigation;
pub mod obstacle;
pub mod recording;
pub mod recovery;
pub mod scenario;
pub mod scenario_run;
pub mod sensors;
pub mod simulation;
pub mod steps;
pub mod trim;
pub mod tuning;
pub mod vehicle;

pub use dynamics::VehicleState;
pub use error::InputError;
pub use scenario::Scenario;
pub use scenario_run::ScenarioRun;
pub use simulation::{Mode, Simulation};
pub use vehicle::VehicleModel;
