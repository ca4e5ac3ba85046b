//! Streaming a run to rerun, as every front end asks for it: [`StreamOptions`] (which sink, at
//! what rate; `--rerun MODE [TARGET]` with `--rerun-hz` on the command line, `rerun=` with
//! `rerun_hz=` in Python) and [`Streamer`], the stream opened on the run's first look.

use anyhow::{bail, Context, Result};
use dynasim_sim::obstacle::ObstacleSpec;
use dynasim_sim::Scenario;
use dynasim_stream::{RerunStream, Served, Sink};
use dynasim_world::WorldRun;

/// Where a run streams to rerun and how often: no sink (no stream) or one sink, at a rate
/// above 0. Built by [`StreamOptions::new`] (or [`Default`]: no stream, 30 Hz); never a rate
/// of 0, below or not finite.
#[derive(Debug, Clone, PartialEq)]
pub struct StreamOptions {
    sink: Option<Sink>,
    rate_hz: f64,
}

impl Default for StreamOptions {
    /// No stream, at the command line's 30 frames a simulated second.
    fn default() -> StreamOptions {
        StreamOptions {
            sink: None,
            rate_hz: StreamOptions::DEFAULT_RATE_HZ,
        }
    }
}

impl StreamOptions {
    /// Frames a simulated second unless asked otherwise.
    pub const DEFAULT_RATE_HZ: f64 = 30.0;

    /// `sink` (none: no stream) at `rate_hz` frames a simulated second, finite and above 0.
    pub fn new(sink: Option<Sink>, rate_hz: f64) -> Result<StreamOptions> {
        if !(rate_hz.is_finite() && rate_hz > 0.0) {
            bail!("--rerun-hz: expected a rate > 0, got {rate_hz}");
        }
        Ok(StreamOptions { sink, rate_hz })
    }

    /// The sink, if a stream was asked for.
    pub fn sink(&self) -> Option<&Sink> {
        self.sink.as_ref()
    }

    /// Frames a simulated second.
    pub fn rate_hz(&self) -> f64 {
        self.rate_hz
    }

    /// The file a `save` sink writes, if that is the sink.
    pub fn save_file(&self) -> Option<&std::path::Path> {
        match &self.sink {
            Some(Sink::Save(file)) => Some(file),
            _ => None,
        }
    }

    /// Refuses a `save` of `scenario` that would write more than
    /// [`crate::headless::RRD_LIMIT_BYTES`] (a run of a known length; an endless session has
    /// none to check against).
    pub fn check_size(&self, scenario: &Scenario) -> Result<()> {
        match self.save_file() {
            Some(file) => crate::headless::check_rrd_size(scenario, self.rate_hz, file),
            None => Ok(()),
        }
    }
}

/// The sink `--rerun MODE [TARGET]` asks for: `save FILE.rrd`, `serve` (bound to `bind`, the
/// web viewer on `web_port`, the data on `grpc_port`), `connect [ADDR]` or `spawn`; `None`
/// for no `--rerun`.
pub fn sink_from_args(
    args: &[String],
    bind: &str,
    web_port: u16,
    grpc_port: u16,
) -> Result<Option<Sink>> {
    let target = args.get(1).cloned();
    Ok(Some(match args.first().map(String::as_str) {
        None => return Ok(None),
        Some("save") => Sink::Save(
            target
                .context("--rerun save: give the file, e.g. --rerun save run.rrd")?
                .into(),
        ),
        Some("serve") => Sink::Serve {
            bind: bind.to_string(),
            web_port,
            grpc_port,
        },
        Some("connect") => Sink::Connect(target),
        Some("spawn") => Sink::Spawn,
        Some(other) => {
            bail!("--rerun `{other}`: expected save FILE.rrd, serve, connect [ADDR] or spawn")
        }
    }))
}

/// A run's stream as [`StreamOptions`] ask for it, opened on the run's first look (time 0:
/// the stream logs the world as the run starts it) and fed at every look after.
pub struct Streamer {
    options: StreamOptions,
    obstacles: Vec<ObstacleSpec>,
    stream: Option<RerunStream>,
}

impl Streamer {
    /// The stream `options` ask for (none: every look does nothing), of a run among
    /// `obstacles`.
    pub fn new(options: StreamOptions, obstacles: &[ObstacleSpec]) -> Streamer {
        Streamer {
            options,
            obstacles: obstacles.to_vec(),
            stream: None,
        }
    }

    /// The options it streams by.
    pub fn options(&self) -> &StreamOptions {
        &self.options
    }

    /// Looks at `w` (opening the stream on the first look). Returns the viewer's address when
    /// this look opened a stream that serves one (`serve`), for the caller to show.
    pub fn observe(&mut self, w: &WorldRun) -> Result<Option<String>> {
        let Some(sink) = &self.options.sink else {
            return Ok(None);
        };
        let mut opened = None;
        let st = match self.stream.as_mut() {
            Some(st) => st,
            None => {
                let st = RerunStream::new(sink, w, &self.obstacles, self.options.rate_hz)?;
                opened = st.url.clone();
                self.stream.insert(st)
            }
        };
        st.observe(w)?;
        Ok(opened)
    }

    /// Frames sent so far.
    pub fn frames(&self) -> u64 {
        self.stream.as_ref().map_or(0, |s| s.frames)
    }

    /// The address of the web viewer the stream serves, if it serves one.
    pub fn url(&self) -> Option<&str> {
        self.stream.as_ref().and_then(|s| s.url.as_deref())
    }

    /// Whether a stream was opened.
    pub fn is_open(&self) -> bool {
        self.stream.is_some()
    }

    /// Sends what is left and closes the file (its last flush's failure is the error); the
    /// server, for `serve`, which serves while it is held.
    pub fn finish(self) -> Result<Option<Served>> {
        match self.stream {
            Some(st) => Ok(st.finish()?),
            None => Ok(None),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn options_refuse_bad_rates_and_default_to_no_stream() {
        let d = StreamOptions::default();
        assert!(d.sink().is_none());
        assert_eq!(d.rate_hz(), 30.0);
        for hz in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            let e = StreamOptions::new(None, hz).unwrap_err();
            assert!(e.to_string().contains("expected a rate > 0"), "{e}");
        }
        let o = StreamOptions::new(Some(Sink::Save("a.rrd".into())), 5.0).unwrap();
        assert_eq!(o.save_file(), Some(std::path::Path::new("a.rrd")));
    }

    #[test]
    fn sinks_parse_from_the_command_lines_words() {
        let words = |w: &[&str]| w.iter().map(|s| s.to_string()).collect::<Vec<_>>();
        assert_eq!(sink_from_args(&[], "127.0.0.1", 9090, 9876).unwrap(), None);
        assert_eq!(
            sink_from_args(&words(&["save", "x.rrd"]), "b", 1, 2).unwrap(),
            Some(Sink::Save("x.rrd".into()))
        );
        assert_eq!(
            sink_from_args(&words(&["serve"]), "b", 1, 2).unwrap(),
            Some(Sink::Serve {
                bind: "b".into(),
                web_port: 1,
                grpc_port: 2
            })
        );
        assert!(sink_from_args(&words(&["save"]), "b", 1, 2)
            .unwrap_err()
            .to_string()
            .contains("give the file"));
        assert!(sink_from_args(&words(&["stream"]), "b", 1, 2)
            .unwrap_err()
            .to_string()
            .contains("expected save FILE.rrd"));
    }
}
