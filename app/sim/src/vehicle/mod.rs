//! Vehicles as data: the file format ([`spec`]), its validation and compilation (the
//! `compile` and `actuator_tables` modules, one function per table), the compiled
//! [`VehicleModel`] the hydrodynamic step evaluates, and live tuning of a file's coefficients
//! ([`crate::tuning`]).

mod actuator_tables;
pub(crate) mod compile;
pub mod kernel;
/// The actuator groups a vehicle file may define and the console, the scenario's commands,
/// the autopilots, trim, the manoeuvres and the recovery flight drive by name (the scenario's
/// command keys for them are [`crate::scenario::GROUP_KEYS`]).
pub mod groups {
    /// All rudders.
    pub const RUDDER: &str = "rudder";
    /// Stern planes.
    pub const STERN_PLANE: &str = "stern_plane";
    /// Bow planes.
    pub const BOW_PLANE: &str = "bow_plane";
    /// Main screws.
    pub const MAIN: &str = "main";
    /// Lateral tunnel thrusters.
    pub const LATERAL: &str = "lateral";
    /// Vertical tunnel thrusters.
    pub const VERTICAL: &str = "vertical";
}
pub mod spec;
pub mod terms;

use crate::environment::Water;
use crate::error::{parse_toml, InputError};
use crate::math::Mat6;
use glam::DVec3;
use spec::VehicleSpec;
use std::path::Path;
use terms::{Polynomial, Term};

/// Most propellers and thrusters a vehicle may have.
pub const MAX_PROPELLERS: usize = 16;

/// What kind of actuator an actuator index refers to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ActuatorKind {
    /// A fin; value in rad.
    Fin,
    /// A propeller or thruster; value in rpm.
    Propeller,
}

/// Static description of one actuator: limits and dynamics.
#[derive(Debug, Clone, PartialEq)]
pub struct ActuatorSpec {
    /// Unique name.
    pub name: String,
    /// Fin or propeller.
    pub kind: ActuatorKind,
    /// Symmetric saturation (rad or rpm).
    pub limit: f64,
    /// Slew-rate limit (rad/s or rpm/s); infinite when none.
    pub rate_limit: f64,
    /// First-order lag (s); 0 when none.
    pub time_constant_s: f64,
}

/// A fin's lifting-surface model, compiled.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FinLift {
    /// Index of the fin among the fins.
    pub fin: usize,
    /// Fin position (m, body).
    pub position_m: DVec3,
    /// Unit force direction for positive deflection (body).
    pub force_axis: DVec3,
    /// `½ ρ S CLα` (N s²/m² per rad).
    pub lift_gain: f64,
    /// `½ ρ S k` (N s²/m² per rad²).
    pub drag_gain: f64,
    /// Include local incidence.
    pub incidence: bool,
    /// Angle-of-attack clamp (rad).
    pub stall_rad: f64,
}

/// A propeller or thruster, compiled.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Propeller {
    /// Position (m, body).
    pub position_m: DVec3,
    /// Unit thrust direction (body).
    pub axis: DVec3,
    /// `T = c n|n|` (N/rpm²).
    pub thrust_n_per_rpm2: f64,
    /// Advance term (N/(rpm·m/s)).
    pub thrust_advance: f64,
    /// Reaction torque `Q = c n|n|` about the axis (N·m/rpm²).
    pub torque_nm_per_rpm2: f64,
    /// `1/u0²` of the speed attenuation, 0 when none.
    pub attenuation_inv_speed2: f64,
}

/// One cross-flow strip.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Strip {
    /// Station (m).
    pub x_m: f64,
    /// `½ ρ Cdy h dx`.
    pub ky: f64,
    /// `½ ρ Cdz b dx`.
    pub kz: f64,
}

/// The slipstream factor, compiled.
#[derive(Debug, Clone, PartialEq)]
pub struct Slipstream {
    /// Propeller indices averaged for n.
    pub propellers: Vec<usize>,
    /// `√(c/2) · L · k`, per rad/s (so that `a = gain · |n|` is a speed).
    pub gain: f64,
    /// `√(c/2 · L² + 1) − 1`.
    pub normaliser: f64,
}

/// Kinematic-mode calibration, in SI.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Kinematic {
    /// Surge speed per main-screw rpm (m/s/rpm).
    pub speed_mps_per_rpm: f64,
    /// Curvature at full rudder (1/m).
    pub curvature_per_m_at_full_rudder: f64,
    /// Pitch rate at full plane (rad/s).
    pub pitch_rate_radps_at_full_plane: f64,
    /// Sway speed per lateral rpm.
    pub lateral_mps_per_rpm: f64,
    /// Heave speed per vertical rpm.
    pub vertical_mps_per_rpm: f64,
}

/// A vehicle ready to simulate: every coefficient in SI, every name resolved to an index.
/// Two models are equal when every compiled number is (as `f64` compare).
#[derive(Debug, Clone, PartialEq)]
pub struct VehicleModel {
    /// The file it came from, for panels that show or edit coefficients.
    pub spec: VehicleSpec,
    /// Water the SI coefficients were computed for.
    pub water: Water,
    /// Mass (kg).
    pub mass_kg: f64,
    /// Weight (N).
    pub weight_n: f64,
    /// Buoyancy (N).
    pub buoyancy_n: f64,
    /// Centre of gravity (m, body).
    pub cg_m: DVec3,
    /// Centre of buoyancy (m, body).
    pub cb_m: DVec3,
    /// Rigid-body mass matrix.
    pub m_rb: Mat6,
    /// Added mass matrix.
    pub m_a: Mat6,
    /// `(M_RB + M_A)⁻¹`.
    pub m_inv: Mat6,
    /// Add C_A(ν_r)ν_r.
    pub added_mass_coriolis: bool,
    /// Hydrodynamic terms, as written.
    pub terms: Vec<Term>,
    /// The same terms grouped by monomial, as evaluated.
    pub polynomial: Polynomial,
    /// Cross-flow strips.
    pub strips: Vec<Strip>,
    /// The fins' drag against rolling (N·m·s²): a moment −K p|p|.
    pub roll_drag_nms2: f64,
    /// Fin lifting surfaces.
    pub fin_lifts: Vec<FinLift>,
    /// Propellers, in actuator order after the fins.
    pub propellers: Vec<Propeller>,
    /// The slipstream factor.
    pub slipstream: Option<Slipstream>,
    /// Actuators: fins first, then propellers.
    pub actuators: Vec<ActuatorSpec>,
    /// Actuator groups, each a list of actuator indices.
    pub groups: Vec<(String, Vec<usize>)>,
    /// Kinematic calibration.
    pub kinematic: Option<Kinematic>,
    /// The strips and fins above laid out for the step: built by [`VehicleModel::compile`]; a model whose fields are
    /// changed one by one must call [`VehicleModel::refresh_kernel`].
    pub kernel: kernel::ForceKernel,
}

impl VehicleModel {
    /// Reads, validates and compiles a vehicle file.
    pub fn load(path: &Path, water: Water) -> Result<VehicleModel, InputError> {
        let text = crate::files::read_toml_text(path).map_err(|source| InputError::Read {
            path: path.to_path_buf(),
            source,
        })?;
        Self::from_toml(path, &text, water)
    }

    /// Parses, validates and compiles vehicle TOML text; `path` names it in errors.
    pub fn from_toml(path: &Path, text: &str, water: Water) -> Result<VehicleModel, InputError> {
        let spec: VehicleSpec = parse_toml(path, text)?;
        Self::compile(path, spec, water)
    }

    /// Rebuilds [`VehicleModel::kernel`] from the model's fields (after editing them).
    pub fn refresh_kernel(&mut self) {
        self.kernel = kernel::ForceKernel::new(&self.strips, &self.fin_lifts);
    }

    /// Number of fins.
    pub fn fin_count(&self) -> usize {
        self.actuators
            .iter()
            .filter(|a| a.kind == ActuatorKind::Fin)
            .count()
    }

    /// The actuator index of `name`.
    pub fn actuator_index(&self, name: &str) -> Option<usize> {
        self.actuators.iter().position(|a| a.name == name)
    }

    /// The members of group `name`.
    pub fn group(&self, name: &str) -> Option<&[usize]> {
        self.groups
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, g)| g.as_slice())
    }
}
