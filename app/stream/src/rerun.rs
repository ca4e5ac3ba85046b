//! The part of rerun's SDK the stream uses, under the names the `rerun` crate gives them. We
//! depend on rerun's `re_sdk` and `re_sdk_types` rather than on the `rerun` umbrella crate,
//! whose mandatory dependencies (the Rerun Data Platform client with its OAuth, TLS and crypto
//! crates, the dataframe engine) a logging program never calls and every cold build paid for.

pub use re_sdk::log::TimeColumn;
pub use re_sdk::*;
pub use re_sdk_types::archetypes::*;
pub use re_sdk_types::components::{Color, FillMode, Text, TextLogLevel, TriangleIndices};
pub use re_sdk_types::datatypes::{Angle, Quaternion, RotationAxisAngle};
