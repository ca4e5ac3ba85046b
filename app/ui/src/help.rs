//! The console's on-line help: what each control does, shown when the pointer rests on it (the
//! manual's right-mouse help, Magrino 1991, App. C §I, in our own words), and the keys, shown
//! in the Help panel (F1).

use dynasim_sim::mission::MissionKind;

/// The keys of the window, as `(key, what it does)`.
pub const KEYS: [(&str, &str); 14] = [
    ("Space", "pause or resume the simulation"),
    (".", "one physics step while paused"),
    ("+ / -", "time warp up or down (0.25× to 200×)"),
    ("1", "time warp back to 1×"),
    (
        "Left / Right",
        "both rudder bars 2° to port / starboard (arrow keys)",
    ),
    (
        "Up / Down",
        "both plane bars 2°: nose up / nose down (arrow keys)",
    ),
    ("Page Up / Down", "main screws ±50 rpm"),
    ("N", "Neutral: every fin and rpm to zero"),
    ("C", "Cockpit View on or off"),
    ("A", "AUV Center on or off"),
    (
        "F12",
        "screenshot of the window (PNG in the working directory)",
    ),
    ("Esc", "close every panel"),
    ("F1 / H", "this help"),
    (
        "mouse",
        "left-drag orbits, right- or middle-drag pans, wheel zooms, double-click re-centres",
    ),
];

/// Help for RPM bar `k` (the order of [`crate::control::RPM_BARS`]).
pub fn rpm_bar(k: usize) -> &'static str {
    match k {
        0 | 1 => {
            "Main screw speed (rpm), port (L. M.) or starboard (R. M.). Unless Sep RPM is \
             ticked the pair move together."
        }
        2 | 3 => {
            "Lateral tunnel thruster (rpm), forward (F. H.) or rear (R. H.): pushes the vehicle \
             sideways or turns it on the spot. Paired unless Sep RPM."
        }
        _ => {
            "Vertical tunnel thruster (rpm), forward (F. V.) or rear (R. V.): heaves or pitches \
             the vehicle at rest. Paired unless Sep RPM."
        }
    }
}

/// Shown on a fin bar the vehicle has no fin for.
pub const NO_SUCH_FIN: &str = "This vehicle has no fin on this bar in the chosen set.";
/// Shown on an RPM bar the vehicle has no screw or thruster for.
pub const NO_SUCH_SCREW: &str = "This vehicle has no screw or thruster for this bar.";

/// Shown on a bar that a mission is moving.
pub const BAR_WHILE_FLYING: &str =
    "A mission is flying and moves this bar; press Manual to take control back.";

/// Help for a preprogrammed pattern button.
pub fn pattern(kind: MissionKind) -> &'static str {
    match kind {
        MissionKind::Box => {
            "Fly DYNASIM's box round the pool from where the vehicle is, at its present depth \
             and speed, with Kanayama's spatial tracking. The bars follow the mission. Outside \
             the pool the pattern is enlarged to the vehicle's turning circle and put where it \
             has water under it."
        }
        MissionKind::Snake => {
            "Fly DYNASIM's snake (back and forth along the pool) from where the vehicle is, \
             with spatial tracking; enlarged and put in free water outside the pool."
        }
        _ => {
            "Fly DYNASIM's figure 8 in the pool from where the vehicle is, with spatial \
             tracking; enlarged and put in free water outside the pool."
        }
    }
}

/// Manual.
pub const MANUAL: &str =
    "Stop the mission and take the bars back; the fins and screws stay where the mission left them.";
/// Recover.
pub const RECOVER: &str = "Fly the recovery study's approach into the platform's cage from here: \
    planned now from where the bow is, the study's controllers (the scenario's [recovery], or \
    the study's defaults), held in the cage at the arrival.";
/// Push.
pub const PUSH: &str = "Push the vehicle: the force or moment set beside this button, on the \
    body, for the time set (a disrupting force, as Magrino 1991 lists among the simulator's uses: \
    see how the autopilot or a mission recovers). Recorded like any command.";
/// The Push's axis.
pub const PUSH_AXIS: &str = "The push's axis in the body frame: surge (forward), sway (to \
    starboard), heave (down), or a moment about roll, pitch or yaw.";
/// The Push's amount.
pub const PUSH_AMOUNT: &str =
    "The push's force (N) or moment (N·m); negative pushes the other way.";
/// The Push's duration.
pub const PUSH_TIME: &str = "How long the push acts (s).";
/// Neutral.
pub const NEUTRAL: &str = "Every fin and screw to zero, the Auto boxes off, any mission stopped.";
/// Sep Ruds.
pub const SEP_RUDS: &str =
    "Move the upper and lower rudder bars separately (a differential deflection rolls the vehicle).";
/// Sep Planes.
pub const SEP_PLANES: &str = "Move the port and starboard plane bars separately (a differential \
    deflection rolls the vehicle).";
/// Sep RPM.
pub const SEP_RPM: &str =
    "Move each of the six RPM bars alone; otherwise they move in pairs (main, lateral, vertical).";

/// The main menu's boxes and buttons, by label.
pub fn menu(label: &str) -> &'static str {
    match label {
        "Dynamics" => "Ticked: the full 6-DOF hydrodynamic model. Unticked: kinematic mode, the commands move the vehicle directly (DYNASIM's Dynamics toggle).",
        "Pool" => "The NPS swimming pool (35.84 m × 18.40 m, 1.07 to 2.29 m deep). Rebuilds the world at its start pose.",
        "Harbor" => "Monterey Harbor's boat basin (synthetic). Rebuilds the world at its start pose.",
        "Bay" => "Monterey Bay (synthetic, 200 m grid). Rebuilds the world at its start pose.",
        "Reset" => "Back to the start: vehicle, speeds and panels; the view dials stay.",
        "Exit" => "End the session (a stream being written is finished first).",
        "Execute Mission" => "Fly the Mission Planner's plan from where the vehicle is now.",
        "Time" => "The simulated time since the start or the last Reset (s).",
        _ => "",
    }
}

/// The view dials, by label.
pub fn dial(label: &str) -> &'static str {
    match label {
        "Inclination" => "How far the camera looks down (deg); DYNASIM starts at 17.2°. Vertical mouse drags in the 3-D view turn it.",
        "Azimuth" => "The compass bearing the camera looks towards (deg); DYNASIM starts at −51.6°. Horizontal drags turn it.",
        "Near Distance" => "Fine distance from what the camera looks at (m; 7 to 400 ft). The mouse wheel turns both distance dials.",
        "Far Distance" => "Coarse distance added to the near dial (m; 0 to 2000 ft).",
        "Twist" => "Roll of the picture about the line of sight (deg).",
        "Cockpit View" => "Look ahead from the vehicle's nose (the dials then rest).",
        "AUV Center" => "Keep the vehicle in the middle of the picture; the terrain moves past.",
        _ => "",
    }
}
