//! The Recorder panel (Magrino 1991, App. C §B): Off, Record, Play and the playback Speed (0 to
//! 5×). Record writes the session as a scenario file (`dynasim run FILE` replays it headless,
//! bit for bit): the session's start and every change the operator has made since, and each
//! change from then on as it is made. Play replays the last recording, or any scenario file with
//! commands (the manual's "external scripts"), from its start, as often as wanted. The
//! manual's Auxiliary button was never built and is left out.

use crate::action::{Action, HostAction};
use egui::Ui;

/// The three buttons.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum RecorderMode {
    /// Neither recording nor playing.
    #[default]
    Off,
    /// Recording.
    Record,
    /// Playing back.
    Play,
}

/// The panel's state.
#[derive(Debug, Clone, PartialEq)]
pub struct RecorderPanel {
    /// Which button is active.
    pub mode: RecorderMode,
    /// The recording's file.
    pub path: String,
    /// Playback speed (0 pauses).
    pub speed: f64,
}

impl Default for RecorderPanel {
    fn default() -> Self {
        RecorderPanel {
            mode: RecorderMode::Off,
            path: "recording.toml".into(),
            speed: 1.0,
        }
    }
}

impl RecorderPanel {
    /// Draws the panel with `status` (what is being recorded or played); the actions asked.
    pub fn ui(&mut self, ui: &mut Ui, status: &str) -> Vec<Action> {
        let mut out = Vec::new();
        let was = self.mode;
        ui.horizontal(|ui| {
            ui.radio_value(&mut self.mode, RecorderMode::Off, "Off")
                .on_hover_text("Neither record nor play; ends a recording (the file is complete) or a playback (the session goes on live).");
            ui.radio_value(&mut self.mode, RecorderMode::Record, "Record")
                .on_hover_text("Write the session since its start, and every change from now on, to the file: a scenario that `dynasim run` replays bit for bit. Overwrites the file.");
            ui.radio_value(&mut self.mode, RecorderMode::Play, "Play")
                .on_hover_text("Play the file (the last recording, or any scenario with commands) from its start, at the speed below.");
        });
        if self.mode != was {
            out.push(Action::Host(match self.mode {
                RecorderMode::Off => HostAction::RecorderOff,
                RecorderMode::Record => HostAction::Record(self.path.clone().into()),
                RecorderMode::Play => HostAction::Play(self.path.clone().into()),
            }));
        }
        ui.horizontal(|ui| {
            let l = ui.label("File");
            ui.add_enabled(
                self.mode == RecorderMode::Off,
                egui::TextEdit::singleline(&mut self.path),
            )
            .labelled_by(l.id)
            .on_hover_text("The recording's file.");
        });
        if ui
            .add(egui::Slider::new(&mut self.speed, 0.0..=5.0).text("Speed"))
            .on_hover_text("Playback speed: 0 pauses, else 0.01 to 5 times real time.")
            .changed()
        {
            out.push(Action::Host(HostAction::PlaySpeed(self.speed)));
        }
        if !status.is_empty() {
            ui.label(status);
        }
        out
    }
}
