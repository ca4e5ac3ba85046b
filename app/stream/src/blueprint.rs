//! The default layout's messages, with what re_sdk's blueprint builder cannot set: each time
//! series view's time axis and visible range cover the whole run, so a plot opens on
//! everything so far rather than on the moments round the time cursor.
//!
//! The builder's messages are captured from a stream in memory, the views that are time
//! series are found among them by their class, and their properties are logged at
//! `view/<id>/TimeAxis` and `view/<id>/VisibleTimeRanges` in the same blueprint store.

use crate::rerun::{self, log::Chunk, log::LogMsg, StoreKind};
use crate::StreamError;
use re_sdk_types::blueprint::archetypes::{TimeAxis, ViewBlueprint, VisibleTimeRanges};
use re_sdk_types::datatypes::{TimeRange, VisibleTimeRange};

/// `blueprint`'s messages and the command that activates it.
pub(crate) fn messages(
    blueprint: &rerun::blueprint::Blueprint,
) -> Result<
    (
        Vec<LogMsg>,
        rerun::external::re_log_types::BlueprintActivationCommand,
    ),
    StreamError,
> {
    let (mem, storage) = rerun::RecordingStreamBuilder::new("dynasim").memory()?;
    blueprint.send(
        &mem,
        rerun::blueprint::BlueprintActivation {
            make_active: true,
            make_default: true,
        },
    )?;
    let _ = mem.flush_blocking();
    let mut msgs = Vec::new();
    let mut activation = None;
    for m in storage.take() {
        match m {
            LogMsg::BlueprintActivationCommand(cmd) => activation = Some(cmd),
            m if m.store_id().kind() == StoreKind::Blueprint => msgs.push(m),
            _ => {}
        }
    }
    let activation =
        activation.ok_or_else(|| StreamError::Worker("the layout has no activation".into()))?;
    Ok((msgs, activation))
}

/// Adds to `msgs` (a blueprint's) the properties that make every time series view show the
/// whole of `timeline`.
pub(crate) fn whole_run_in_plots(
    msgs: &mut Vec<LogMsg>,
    timeline: &str,
) -> Result<(), StreamError> {
    let class = ViewBlueprint::descriptor_class_identifier().component;
    let mut store = None;
    let mut plots = Vec::new();
    for m in msgs.iter() {
        if let LogMsg::ArrowMsg(id, arrow) = m {
            store = Some(id.clone());
            let Ok(chunk) = Chunk::from_arrow_msg(arrow) else {
                continue;
            };
            let time_series = chunk
                .iter_slices::<String>(class)
                .any(|v| v.iter().any(|s| s.as_str() == "TimeSeries"));
            if time_series {
                plots.push(chunk.entity_path().clone());
            }
        }
    }
    let Some(store) = store else {
        return Ok(());
    };
    let (props, storage) = rerun::RecordingStreamBuilder::new(store.application_id().clone())
        .recording_id(store.recording_id().clone())
        .blueprint()
        .memory()?;
    props.set_time_sequence("blueprint", 0);
    for view in &plots {
        props.log(
            format!("{view}/TimeAxis"),
            &TimeAxis::new().with_view_range(TimeRange::EVERYTHING),
        )?;
        props.log(
            format!("{view}/VisibleTimeRanges"),
            &VisibleTimeRanges::new([VisibleTimeRange {
                timeline: timeline.into(),
                range: TimeRange::EVERYTHING,
            }]),
        )?;
    }
    let _ = props.flush_blocking();
    msgs.extend(
        storage
            .take()
            .into_iter()
            .filter(|m| matches!(m, LogMsg::ArrowMsg(..))),
    );
    Ok(())
}
