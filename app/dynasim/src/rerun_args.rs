//! `--rerun` and its options, shared by `dynasim run` and `dynasim window` (and the window's
//! default session): which rerun sink, at what rate, bound where; the command line's face of
//! [`StreamOptions`].

use anyhow::Result;
use dynasim_ops::streaming::{sink_from_args, StreamOptions};

/// Streaming to rerun, for `run` and `window`.
#[derive(Debug, Clone, clap::Args)]
pub struct RerunArgs {
    /// Stream to rerun: `save FILE.rrd`, `serve` (rerun's web viewer, from this process),
    /// `connect [ADDR]` (a running viewer; default rerun+http://127.0.0.1:9876/proxy) or
    /// `spawn` (start the native viewer).
    #[arg(long, num_args = 1..=2, value_names = ["MODE", "TARGET"])]
    pub rerun: Vec<String>,
    /// Frames per simulated second sent to rerun.
    #[arg(long, default_value_t = StreamOptions::DEFAULT_RATE_HZ)]
    pub rerun_hz: f64,
    /// Address `--rerun serve` binds to.
    #[arg(long, default_value = "127.0.0.1")]
    pub rerun_bind: String,
    /// HTTP port of `--rerun serve`'s web viewer.
    #[arg(long, default_value_t = 9090)]
    pub rerun_web_port: u16,
    /// gRPC port of `--rerun serve`'s data.
    #[arg(long, default_value_t = 9876)]
    pub rerun_grpc_port: u16,
}

impl Default for RerunArgs {
    /// No stream; the command line's defaults for the rest (30 Hz, 127.0.0.1, ports 9090 and
    /// 9876).
    fn default() -> RerunArgs {
        RerunArgs {
            rerun: Vec::new(),
            rerun_hz: StreamOptions::DEFAULT_RATE_HZ,
            rerun_bind: "127.0.0.1".into(),
            rerun_web_port: 9090,
            rerun_grpc_port: 9876,
        }
    }
}

impl RerunArgs {
    /// The stream asked for (none without `--rerun`), its sink and rate checked.
    pub fn options(&self) -> Result<StreamOptions> {
        let sink = sink_from_args(
            &self.rerun,
            &self.rerun_bind,
            self.rerun_web_port,
            self.rerun_grpc_port,
        )?;
        StreamOptions::new(sink, self.rerun_hz)
    }
}
