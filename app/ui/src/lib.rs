//! dynasim's operator console and interactive session: DYNASIM's panels (Magrino 1991,
//! App. C) in egui, and the [`App`] that owns a live session (the run, the console, the
//! camera, the clock, the operator's script) for the window and the tests alike.
//!
//! The console draws from what it was shown (`Console::observe`) and answers with
//! [`Action`]s; [`apply`] carries out those that concern the run (fins, rpm, missions, holds,
//! sonars, dynamics); the [`App`] does the rest (terrain, reset, exit) and steps the run at
//! its fixed physics step, as many steps a frame as wall time × warp asks. Nothing here knows
//! of windows or GPUs: the window feeds the App egui's input and draws what it says, and the
//! tests drive the same App with egui_kittest.

pub mod action;
pub mod app;
pub mod chart;
pub mod clock;
pub mod coefficients;
pub mod console;
pub mod control;
pub mod help;
pub mod instruments;
pub mod layout;
pub mod plan_file;
pub mod planner;
pub mod recorder;
pub mod reference;
pub mod script;
pub mod sonar;
pub mod velocities;
pub mod view;

pub use action::{apply, Action, Applied, HostAction};
pub use app::{App, Observer, Start};
pub use clock::Clock;
pub use console::{Console, FramesPanel, Open, Panel, TERRAINS};
pub use script::Script;
