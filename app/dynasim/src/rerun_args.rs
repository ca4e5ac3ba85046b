//! `--rerun` and its options, shared by `dynasim run` and `dynasim window` (and the window's
//! default session): which rerun sink, at what rate, bound where.

use anyhow::{bail, Context, Result};

/// Streaming to rerun, for `run` and `window`.
#[derive(Debug, Clone, clap::Args)]
pub struct RerunArgs {
    /// Stream to rerun: `save FILE.rrd`, `serve` (rerun's web viewer, from this process),
    /// `connect [ADDR]` (a running viewer; default rerun+http://127.0.0.1:9876/proxy) or
    /// `spawn` (start the native viewer).
    #[arg(long, num_args = 1..=2, value_names = ["MODE", "TARGET"])]
    pub rerun: Vec<String>,
    /// Frames per simulated second sent to rerun.
    #[arg(long, default_value_t = 30.0)]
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
            rerun_hz: 30.0,
            rerun_bind: "127.0.0.1".into(),
            rerun_web_port: 9090,
            rerun_grpc_port: 9876,
        }
    }
}

impl RerunArgs {
    /// The sink asked for, if any, and the rate checked.
    pub fn sink(&self) -> Result<Option<dynasim_stream::Sink>> {
        if !(self.rerun_hz.is_finite() && self.rerun_hz > 0.0) {
            bail!("--rerun-hz: expected a rate > 0, got {}", self.rerun_hz);
        }
        rerun_sink(
            &self.rerun,
            &self.rerun_bind,
            self.rerun_web_port,
            self.rerun_grpc_port,
        )
    }
}

/// The rerun sink `--rerun MODE [TARGET]` asks for.
fn rerun_sink(
    args: &[String],
    bind: &str,
    web_port: u16,
    grpc_port: u16,
) -> Result<Option<dynasim_stream::Sink>> {
    use dynasim_stream::Sink;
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
