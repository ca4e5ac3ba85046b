//! Operator scripts: a small TOML file of timed actions in simulated time, each naming a
//! control by its label on screen, carried out through the same paths as a click.
//!
//! ```toml
//! [[action]]
//! at_s = 1.0
//! press = "Box"              # a button: Box, Snake, Figure 8, Manual, Recover, Neutral, Reset, Exit,
//!                            # Pool, Harbor, Bay, Screenshot, Stern fins, Bow fins, Bow & stern,
//!                            # Push (or Push surge, sway, heave, roll, pitch, yaw)
//! [[action]]
//! at_s = 3.0
//! set = "Upper rudders"      # a bar or dial: Upper rudders, Lower rudders, Port planes,
//! value = 20.0               # Starboard planes (deg), L. M. RPM ... R. V. RPM, Inclination,
//!                            # Azimuth, Twist (deg), Near Distance, Far Distance, Distance (m),
//!                            # Warp (×), Push amount (N or N·m), Push seconds (s)
//! [[action]]
//! at_s = 4.0
//! check = "Sonar"            # a box: Velocities, Frames, Sonar, Control Panel, Help,
//! on = true                  # Dynamics, Cockpit View, AUV Center, Sep Ruds, Sep Planes,
//!                            # Sep RPM, Auto Depth, Auto Course, Auto Speed, Sonar 1–5, Pause,
//!                            # Recorder, Coefficients, Mission Planner
//! [[action]]
//! at_s = 5.0
//! tune = 'hydro.N."u*r"'     # a coefficient, as the Coefficients panel and
//! value = -0.004             # `dynasim manoeuvres VEHICLE --keys` name it
//! ```
//!
//! An action is carried out at the first physics step at or after its time, so a script gives
//! the same run whatever the frame rate.

use crate::console::Panel;
use crate::control::{FinBar, FinSet, Hold, RPM_BARS};
use dynasim_sim::mission::MissionKind;
use serde::Deserialize;
use std::path::{Path, PathBuf};

/// A button.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Press {
    /// Box, Snake or Figure 8.
    Mission(MissionKind),
    /// Manual.
    Manual,
    /// Recover (a scenario with a `[recovery]`).
    Recover,
    /// Neutral.
    Neutral,
    /// Reset.
    Reset,
    /// Exit.
    Exit,
    /// Pool, Harbor or Bay.
    Terrain(&'static str),
    /// A screenshot of the window (F12).
    Screenshot,
    /// Fit to log (the Coefficients panel's, with a log in the session).
    FitToLog,
    /// Which fins the bars drive (Stern fins, Bow fins, Bow & stern).
    FinSet(FinSet),
    /// Push, along the panel's axis (`None`) or this one (0–5: surge … yaw).
    Push(Option<usize>),
}

/// A box.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Toggle {
    /// A panel of the main menu (a script names it by its label).
    Panel(Panel),
    /// The Dynamics box.
    Dynamics,
    /// Cockpit View.
    CockpitView,
    /// AUV Center.
    AuvCenter,
    /// Sep Ruds.
    SepRuds,
    /// Sep Planes.
    SepPlanes,
    /// Sep RPM.
    SepRpm,
    /// An Auto box.
    Hold(Hold),
    /// Sonar box 1–5 (index 0–4).
    Sonar(usize),
    /// Pause (Space).
    Pause,
}

/// A view dial.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Dial {
    /// Inclination (deg).
    Inclination,
    /// Azimuth (deg).
    Azimuth,
    /// Near Distance (m).
    Near,
    /// Far Distance (m).
    Far,
    /// Both distance dials together (m), as the mouse wheel turns them.
    Distance,
    /// Twist (deg).
    Twist,
}

/// A bar or dial.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Setting {
    /// A fin bar (deg).
    Fin(FinBar),
    /// RPM bar 0–5 (rpm).
    Rpm(usize),
    /// A view dial.
    Dial(Dial),
    /// The time warp (×).
    Warp,
    /// The Push's force (N) or moment (N·m).
    PushAmount,
    /// How long the Push acts (s).
    PushSeconds,
}

/// One thing the operator does.
#[derive(Debug, Clone, PartialEq)]
pub enum Operation {
    /// Press a button.
    Press(Press),
    /// Tick (true) or untick a box.
    Check(Toggle, bool),
    /// Move a bar or dial to a value.
    Set(Setting, f64),
    /// Set a coefficient of the vehicle (key as the Coefficients panel names it) to a value.
    Tune(String, f64),
}

/// A script being played.
#[derive(Debug, Clone, PartialEq)]
pub struct Script {
    /// Where it came from.
    pub path: PathBuf,
    /// The actions in time order: simulated time (s) and what.
    pub actions: Vec<(f64, Operation)>,
    next: usize,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ScriptFile {
    #[serde(default)]
    action: Vec<ActionSpec>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ActionSpec {
    at_s: f64,
    press: Option<String>,
    check: Option<String>,
    on: Option<bool>,
    set: Option<String>,
    tune: Option<String>,
    value: Option<f64>,
}

const PRESSES: &str = "Box, Snake, Figure 8, Manual, Recover, Neutral, Reset, Exit, Pool, Harbor, Bay, \
                       Screenshot, Fit to log, Stern fins, Bow fins, Bow & stern, Push, Push surge, \
                       Push sway, Push heave, Push roll, Push pitch, Push yaw";
const CHECKS: &str = "Velocities, Frames, Sonar, Control Panel, Help, Dynamics, Cockpit View, AUV Center, \
                      Sep Ruds, Sep Planes, Sep RPM, Auto Depth, Auto Course, Auto Speed, Sonar 1 to Sonar 5, Pause, \
                      Recorder, Coefficients, Mission Planner";
const SETS: &str = "Upper rudders, Lower rudders, Port planes, Starboard planes, L. M. RPM, R. M. RPM, F. H. RPM, \
                    R. H. RPM, F. V. RPM, R. V. RPM, Inclination, Azimuth, Near Distance, Far Distance, \
                    Distance, Twist, Warp, Push amount, Push seconds";

fn same(a: &str, b: &str) -> bool {
    a.trim().eq_ignore_ascii_case(b)
}

fn press(name: &str) -> Option<Press> {
    let found = [
        ("Box", Press::Mission(MissionKind::Box)),
        ("Snake", Press::Mission(MissionKind::Snake)),
        ("Figure 8", Press::Mission(MissionKind::Figure8)),
        ("Manual", Press::Manual),
        ("Recover", Press::Recover),
        ("Neutral", Press::Neutral),
        ("Reset", Press::Reset),
        ("Exit", Press::Exit),
        ("Pool", Press::Terrain("pool")),
        ("Harbor", Press::Terrain("harbor")),
        ("Bay", Press::Terrain("bay")),
        ("Screenshot", Press::Screenshot),
        ("Fit to log", Press::FitToLog),
        ("Stern fins", Press::FinSet(FinSet::Stern)),
        ("Bow fins", Press::FinSet(FinSet::Bow)),
        ("Bow & stern", Press::FinSet(FinSet::Both)),
        ("Push", Press::Push(None)),
    ];
    if let Some(p) = found
        .into_iter()
        .find(|(l, _)| same(name, l))
        .map(|(_, p)| p)
    {
        return Some(p);
    }
    crate::control::PUSH_AXES
        .iter()
        .position(|(axis, _)| same(name, &format!("Push {axis}")))
        .map(|k| Press::Push(Some(k)))
}

fn check(name: &str) -> Option<Toggle> {
    if let Some(panel) = Panel::ALL.into_iter().find(|p| same(name, p.label())) {
        return Some(Toggle::Panel(panel));
    }
    let found = [
        ("Dynamics", Toggle::Dynamics),
        ("Cockpit View", Toggle::CockpitView),
        ("AUV Center", Toggle::AuvCenter),
        ("Sep Ruds", Toggle::SepRuds),
        ("Sep Planes", Toggle::SepPlanes),
        ("Sep RPM", Toggle::SepRpm),
        ("Auto Depth", Toggle::Hold(Hold::Depth)),
        ("Auto Course", Toggle::Hold(Hold::Course)),
        ("Auto Speed", Toggle::Hold(Hold::Speed)),
        ("Pause", Toggle::Pause),
    ];
    if let Some((_, t)) = found.into_iter().find(|(l, _)| same(name, l)) {
        return Some(t);
    }
    let n = name.trim();
    let k: usize = n
        .get(..6)
        .filter(|p| p.eq_ignore_ascii_case("Sonar "))?
        .len();
    let i: usize = n[k..].trim().parse().ok()?;
    (1..=5).contains(&i).then_some(Toggle::Sonar(i - 1))
}

fn setting(name: &str) -> Option<Setting> {
    if let Some(bar) = FinBar::ALL.into_iter().find(|b| same(name, b.label())) {
        return Some(Setting::Fin(bar));
    }
    if let Some(k) = RPM_BARS.iter().position(|(l, _, _)| same(name, l)) {
        return Some(Setting::Rpm(k));
    }
    let found = [
        ("Inclination", Setting::Dial(Dial::Inclination)),
        ("Azimuth", Setting::Dial(Dial::Azimuth)),
        ("Near Distance", Setting::Dial(Dial::Near)),
        ("Far Distance", Setting::Dial(Dial::Far)),
        ("Distance", Setting::Dial(Dial::Distance)),
        ("Twist", Setting::Dial(Dial::Twist)),
        ("Warp", Setting::Warp),
        ("Push amount", Setting::PushAmount),
        ("Push seconds", Setting::PushSeconds),
    ];
    found
        .into_iter()
        .find(|(l, _)| same(name, l))
        .map(|(_, s)| s)
}

impl Script {
    /// Reads a script file.
    pub fn load(path: &Path) -> Result<Script, String> {
        let text = dynasim_sim::files::read_toml_text(path)
            .map_err(|e| format!("{}: cannot read: {e}", path.display()))?;
        Script::from_toml(path, &text)
    }

    /// Parses a script; `path` names it in errors.
    pub fn from_toml(path: &Path, text: &str) -> Result<Script, String> {
        let file: ScriptFile =
            toml::from_str(text).map_err(|e| format!("{}: {}", path.display(), e.message()))?;
        let mut actions = Vec::with_capacity(file.action.len());
        for (k, a) in file.action.iter().enumerate() {
            let at = |what: String| {
                format!(
                    "{}: action {} (at_s = {}): {what}",
                    path.display(),
                    k + 1,
                    a.at_s
                )
            };
            if !a.at_s.is_finite() || a.at_s < 0.0 {
                return Err(at("at_s: expected a time of 0 s or later".into()));
            }
            let op = match (&a.press, &a.check, &a.set, &a.tune) {
                (Some(p), None, None, None) => Operation::Press(
                    press(p)
                        .ok_or_else(|| at(format!("press = {p:?}: expected one of {PRESSES}")))?,
                ),
                (None, Some(c), None, None) => {
                    let t = check(c)
                        .ok_or_else(|| at(format!("check = {c:?}: expected one of {CHECKS}")))?;
                    let on =
                        a.on.ok_or_else(|| at(format!("check = {c:?} needs on = true or false")))?;
                    Operation::Check(t, on)
                }
                (None, None, Some(s), None) => {
                    let set = setting(s)
                        .ok_or_else(|| at(format!("set = {s:?}: expected one of {SETS}")))?;
                    let v = a
                        .value
                        .filter(|v| v.is_finite())
                        .ok_or_else(|| at(format!("set = {s:?} needs a finite value")))?;
                    Operation::Set(set, v)
                }
                (None, None, None, Some(key)) => {
                    let v = a
                        .value
                        .filter(|v| v.is_finite())
                        .ok_or_else(|| at(format!("tune = {key:?} needs a finite value")))?;
                    Operation::Tune(key.trim().to_string(), v)
                }
                _ => {
                    return Err(at(
                        "expected exactly one of press, check (with on), set or tune (with value)"
                            .into(),
                    ))
                }
            };
            let stray = match op {
                Operation::Press(_) => a.on.is_some() || a.value.is_some(),
                Operation::Check(..) => a.value.is_some(),
                Operation::Set(..) | Operation::Tune(..) => a.on.is_some(),
            };
            if stray {
                return Err(at("on goes with check, value with set and tune".into()));
            }
            actions.push((a.at_s, op));
        }
        actions.sort_by(|a, b| a.0.total_cmp(&b.0));
        Ok(Script {
            path: path.to_path_buf(),
            actions,
            next: 0,
        })
    }

    /// The next action due at simulated time `t_s` with steps of `dt_s`, if any.
    pub fn due(&mut self, t_s: f64, dt_s: f64) -> Option<Operation> {
        let (at, op) = self.actions.get(self.next)?;
        (*at <= t_s + 0.5 * dt_s).then(|| {
            self.next += 1;
            op.clone()
        })
    }

    /// Starts again from the first action (after a reset of the session).
    pub fn rewind(&mut self) {
        self.next = 0;
    }

    /// Whether every action has been carried out.
    pub fn done(&self) -> bool {
        self.next >= self.actions.len()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<Script, String> {
        Script::from_toml(Path::new("s.toml"), text)
    }

    /// Found by the long fuzz: a label with an escaped newline (`"Control P\nel"`) made an
    /// error of two lines; labels are quoted escaped.
    #[test]
    fn a_label_with_a_newline_is_named_on_one_line() {
        for (field, extra) in [
            ("press", ""),
            ("check", "on = true\n"),
            ("set", "value = 1\n"),
        ] {
            let e = parse(&format!(
                "[[action]]\nat_s = 0\n{field} = \"Control P\\nel\"\n{extra}"
            ))
            .unwrap_err();
            assert!(!e.contains('\n'), "{field}: {e}");
            assert!(
                e.contains(&format!("{field} = \"Control P\\nel\"")),
                "{field}: {e}"
            );
        }
    }

    #[test]
    fn actions_read_by_their_labels_in_time_order() {
        let s = parse(
            "[[action]]\nat_s = 3\nset = \"upper rudders\"\nvalue = 20\n\
             [[action]]\nat_s = 1\npress = \"Box\"\n\
             [[action]]\nat_s = 2\ncheck = \"Sonar 3\"\non = false\n\
             [[action]]\nat_s = 4\ntune = \"yaw.N_r\"\nvalue = -0.02\n\
             [[action]]\nat_s = 5\ncheck = \"mission planner\"\non = true\n",
        )
        .unwrap();
        assert_eq!(
            s.actions,
            vec![
                (1.0, Operation::Press(Press::Mission(MissionKind::Box))),
                (2.0, Operation::Check(Toggle::Sonar(2), false)),
                (3.0, Operation::Set(Setting::Fin(FinBar::UpperRudder), 20.0)),
                (4.0, Operation::Tune("yaw.N_r".into(), -0.02)),
                (5.0, Operation::Check(Toggle::Panel(Panel::Planner), true)),
            ]
        );
    }

    #[test]
    fn an_action_is_due_at_the_first_step_at_or_after_its_time() {
        let mut s = parse("[[action]]\nat_s = 0.015\npress = \"Neutral\"\n").unwrap();
        assert_eq!(s.due(0.0, 0.01), None);
        assert_eq!(s.due(0.01, 0.01), Some(Operation::Press(Press::Neutral)));
        assert_eq!(s.due(0.02, 0.01), None);
        assert!(s.done());
    }

    #[test]
    fn bad_actions_name_the_file_the_action_and_what_was_expected() {
        let e = parse("[[action]]\nat_s = 1\npress = \"Boxx\"\n").unwrap_err();
        assert!(
            e.starts_with("s.toml: action 1 (at_s = 1): press = \"Boxx\": expected one of Box"),
            "{e}"
        );
        let e = parse("[[action]]\nat_s = 1\ncheck = \"Sonar\"\n").unwrap_err();
        assert!(e.contains("needs on = true or false"), "{e}");
        let e = parse("[[action]]\nat_s = 1\nset = \"Warp\"\nvalue = 2\non = true\n").unwrap_err();
        assert!(e.contains("on goes with check"), "{e}");
        let e = parse("[[action]]\nat_s = 1\ntune = \"yaw.N_r\"\n").unwrap_err();
        assert!(e.contains("tune = \"yaw.N_r\" needs a finite value"), "{e}");
        let e = parse("[[action]]\nat_s = -1\npress = \"Box\"\n").unwrap_err();
        assert!(e.contains("at_s: expected a time of 0 s or later"), "{e}");
        let e = parse("[[action]]\nat_s = 1\npress = \"Box\"\nset = \"Warp\"\n").unwrap_err();
        assert!(e.contains("exactly one of"), "{e}");
        let e = parse("[[action]]\nat_s = 1\npres = \"Box\"\n").unwrap_err();
        assert!(e.starts_with("s.toml: unknown field `pres`"), "{e}");
    }
}
