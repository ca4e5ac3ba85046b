//! Recovery onto a moving platform: the REMUS 100 recovery paper (trajectory planning and
//! control for the underwater recovery of an AUV from a mobile platform; our copy names no
//! authors) as a closed loop.
//!
//! - [`platform`]: the platform's motion (0, 1, 2 kn; straight or a circle to port), its moving
//!   frame, the cage and the forbidden zones around it.
//! - [`plan`]: the three-stage path in the platform's frame with the relative speed wanted at
//!   each point.
//! - [`nav`]: the IMU integrated every step and reset by USBL fixes.
//! - [`control`]: the errors against the plan (eqs. 1–5) and the three PIDs (eqs. 6–8).
//! - [`fly`]: one run and its outcome at the recovery point.
//! - [`study`]: a study file's matrix of runs, each seeded from the study, its cell and index.

pub mod approach;
pub mod control;
pub mod fly;
pub mod nav;
pub mod plan;
pub mod platform;
pub mod study;

pub use fly::{fly, Outcome, Setup};
pub use study::{Study, StudySpec};
