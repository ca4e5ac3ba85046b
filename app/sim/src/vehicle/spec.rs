//! The vehicle file format (TOML), as read from `assets/vehicles/*.toml` or a user's own file.
//!
//! Every table rejects unknown fields, so a misspelt coefficient is an error, never a silent zero.
//! The format is documented field by field in `assets/vehicles/README.md`.

use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// A whole vehicle file.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct VehicleSpec {
    /// Short name, the one scenarios use (`vehicle = "nps-auv"`).
    pub name: String,
    /// One line for listings.
    pub description: String,
    /// Where the numbers come from.
    #[serde(default)]
    pub reference: String,
    /// Overall hull length (m); the `L` of the prime system.
    pub length_m: f64,
    /// Hull beam (m), for drawing and collision.
    pub beam_m: f64,
    /// Hull height (m), for drawing and collision.
    pub height_m: f64,
    /// Mass properties and hydrostatics.
    pub mass: MassSpec,
    /// Added mass derivatives.
    pub added_mass: AddedMassSpec,
    /// Hydrodynamic derivatives, as polynomial terms per degree of freedom.
    pub hydro: HydroSpec,
    /// Cross-flow drag by strip theory.
    #[serde(default)]
    pub crossflow: Option<CrossflowSpec>,
    /// Control fins (rudders, planes).
    #[serde(default)]
    pub fins: Vec<FinSpec>,
    /// Screws and tunnel thrusters.
    #[serde(default)]
    pub propellers: Vec<PropellerSpec>,
    /// Healey & Lienard's propeller-wash factor ε, usable as the factor `eps` in terms.
    #[serde(default)]
    pub slipstream: Option<SlipstreamSpec>,
    /// Named actuator groups (DYNASIM's "rudders together", "main RPMs paired", ...).
    #[serde(default)]
    pub groups: BTreeMap<String, Vec<String>>,
    /// Calibration of the kinematic (no dynamics) mode.
    #[serde(default)]
    pub kinematic: Option<KinematicSpec>,
    /// Autopilot gains for missions.
    #[serde(default)]
    pub autopilot: Option<AutopilotGains>,
}

/// Mass properties, in the body frame (x forward, y starboard, z down) about the body origin.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct MassSpec {
    /// Mass (kg).
    pub mass_kg: f64,
    /// Weight (N); `mass_kg · g` when omitted.
    #[serde(default)]
    pub weight_n: Option<f64>,
    /// Buoyancy (N).
    pub buoyancy_n: f64,
    /// Centre of gravity from the body origin (m).
    pub cg_m: [f64; 3],
    /// Centre of buoyancy from the body origin (m).
    pub cb_m: [f64; 3],
    /// Moment of inertia about the body x axis through the origin (kg·m²).
    pub ixx_kgm2: f64,
    /// Moment of inertia about y (kg·m²).
    pub iyy_kgm2: f64,
    /// Moment of inertia about z (kg·m²).
    pub izz_kgm2: f64,
    /// Product of inertia Ixy (kg·m²); the inertia matrix holds `-Ixy` off the diagonal (Fossen).
    #[serde(default)]
    pub ixy_kgm2: f64,
    /// Product of inertia Iyz (kg·m²).
    #[serde(default)]
    pub iyz_kgm2: f64,
    /// Product of inertia Ixz (kg·m²).
    #[serde(default)]
    pub ixz_kgm2: f64,
}

/// How coefficients are scaled.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum Scaling {
    /// Nondimensional in the prime system (Fossen 2021, App. D): forces by ½ρL², moments by
    /// ½ρL³, one more L for each angular-rate factor (or angular acceleration).
    Prime,
    /// Dimensional SI values, used as they are.
    Dimensional,
}

/// Added mass derivatives (SNAME names such as `Xudot`, `Yrdot`, `Nvdot`).
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct AddedMassSpec {
    /// Scaling of the derivatives.
    pub scaling: Scaling,
    /// Add the added-mass Coriolis and centripetal terms C_A(ν_r)ν_r (Kirchhoff's equations,
    /// Munk moment included). Leave false when the hydrodynamic derivatives already contain
    /// them, as Healey & Lienard's and Prestero's combined coefficients do.
    pub coriolis: bool,
    /// The derivatives, `"<F><a>dot" = value` with F in XYZKMN and a in uvwpqr.
    pub derivatives: BTreeMap<String, f64>,
}

/// Hydrodynamic derivatives as polynomial terms: for each degree of freedom a table of
/// `"monomial" = coefficient`, where the monomial multiplies factors with `*`: relative body
/// velocities `u v w p q r`, their magnitudes `|u|`…`|r|`, the relative speed `U`, fin names
/// (the fin's effective angle in rad) and `eps` (the slipstream factor, which needs a `u`).
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct HydroSpec {
    /// Scaling of the coefficients; with `prime`, each term must be of degree 2 in velocity.
    pub scaling: Scaling,
    /// Surge force terms.
    #[serde(default, rename = "X")]
    pub x: BTreeMap<String, f64>,
    /// Sway force terms.
    #[serde(default, rename = "Y")]
    pub y: BTreeMap<String, f64>,
    /// Heave force terms.
    #[serde(default, rename = "Z")]
    pub z: BTreeMap<String, f64>,
    /// Roll moment terms.
    #[serde(default, rename = "K")]
    pub k: BTreeMap<String, f64>,
    /// Pitch moment terms.
    #[serde(default, rename = "M")]
    pub m: BTreeMap<String, f64>,
    /// Yaw moment terms.
    #[serde(default, rename = "N")]
    pub n: BTreeMap<String, f64>,
}

/// A number given once for every strip, or once per strip.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(untagged)]
pub enum PerStrip {
    /// The same value for every strip.
    All(f64),
    /// One value per strip, in the order of `x_m`.
    Each(Vec<f64>),
}

/// Cross-flow drag by strip theory: each strip at `x` of length `dx`, height `h` and width `b`
/// feels a drag along its cross-flow velocity `(v + x r, w − x q)` of
/// `½ρ (Cdy h v_l² + Cdz b w_l²) / |v_cf|` per unit cross-flow velocity.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct CrossflowSpec {
    /// Drag coefficient for sideways flow.
    pub cd_y: f64,
    /// Drag coefficient for vertical flow.
    pub cd_z: f64,
    /// Strip stations along the body x axis (m).
    pub x_m: Vec<f64>,
    /// Strip lengths (m).
    pub dx_m: PerStrip,
    /// Strip heights, seen by sideways flow (m).
    pub height_m: PerStrip,
    /// Strip widths, seen by vertical flow (m).
    pub width_m: PerStrip,
}

/// One control fin.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct FinSpec {
    /// Unique actuator name; also the factor name in hydrodynamic terms.
    pub name: String,
    /// Deflection limit, symmetric (deg).
    pub limit_deg: f64,
    /// Slew-rate limit (deg/s); none when omitted.
    #[serde(default)]
    pub rate_degps: Option<f64>,
    /// First-order lag time constant (s); none when omitted.
    #[serde(default)]
    pub time_constant_s: Option<f64>,
    /// Centre of pressure of the fin in the body frame (m).
    pub position_m: [f64; 3],
    /// Direction from root to tip in the body frame.
    pub span_axis: [f64; 3],
    /// Span (m), for drawing.
    pub span_m: f64,
    /// Chord (m), for drawing.
    pub chord_m: f64,
    /// Lifting-surface model; when absent the fin acts only through hydro terms that name it.
    #[serde(default)]
    pub lift: Option<FinLiftSpec>,
}

/// A fin as a lifting surface: lift `½ρ S CLα α u_f²` along `force_axis`.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct FinLiftSpec {
    /// Planform area S (m²).
    pub area_m2: f64,
    /// Lift-curve slope CLα (1/rad).
    pub lift_slope_per_rad: f64,
    /// Body-frame direction of the force a positive deflection produces.
    pub force_axis: [f64; 3],
    /// Include the local flow angle at the fin (v + ω×r) in the angle of attack. Leave false
    /// when the hull derivatives already contain the fins' contribution to damping.
    pub incidence: bool,
    /// Drag coefficient on α² (1/rad²): induced drag `½ρ S k α² u_f²` against the flow.
    #[serde(default)]
    pub drag_per_rad2: f64,
    /// Stall angle (deg): the angle of attack is clamped to ± this.
    #[serde(default)]
    pub stall_deg: Option<f64>,
}

/// A screw or tunnel thruster.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct PropellerSpec {
    /// Unique actuator name.
    pub name: String,
    /// Shaft speed limit, symmetric (rpm).
    pub max_rpm: f64,
    /// Shaft acceleration limit (rpm/s); none when omitted.
    #[serde(default)]
    pub rate_rpmps: Option<f64>,
    /// First-order lag time constant (s); none when omitted.
    #[serde(default)]
    pub time_constant_s: Option<f64>,
    /// Where the thrust acts, body frame (m).
    pub position_m: [f64; 3],
    /// Body-frame direction of the thrust at positive rpm.
    pub axis: [f64; 3],
    /// Diameter (m), for drawing.
    pub diameter_m: f64,
    /// Thrust at zero advance: `T = c n|n|` with n in rpm (N/rpm²).
    pub thrust_n_per_rpm2: f64,
    /// Advance-speed term, for n > 0: `+ c_J n u_a` with u_a the inflow along the axis
    /// (N per rpm per m/s; usually negative).
    #[serde(default)]
    pub thrust_advance_n_per_rpm_mps: f64,
    /// Shaft torque reacting on the hull about the axis: `Q = c n|n|` (N·m/rpm²); a right-handed
    /// screw gives a negative value.
    #[serde(default)]
    pub torque_nm_per_rpm2: f64,
    /// Tunnel thrusters lose thrust with forward speed: `T / (1 + (u/u0)²)` with this u0 (m/s).
    #[serde(default)]
    pub attenuation_speed_mps: Option<f64>,
}

/// Healey & Lienard (1993)'s propeller factor ε, usable as `eps` in hydrodynamic terms:
/// `η = k n / u`, `Ct = c/2 · L² η|η|`, `ε = −1 + sgn(n)(√(Ct+1) − 1)/(√(c/2·L²+1) − 1)`.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SlipstreamSpec {
    /// The screws whose mean shaft speed is n.
    pub propellers: Vec<String>,
    /// k in `η = k n / u`, with n in rad/s (m/rad).
    pub advance_m_per_rad: f64,
    /// c in `Ct = c/2 · L² η|η|`.
    pub ct_coeff: f64,
}

/// How commands map to motion in kinematic mode.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct KinematicSpec {
    /// Surge speed per main-screw rpm (m/s/rpm).
    pub speed_mps_per_rpm: f64,
    /// Turning radius with the rudder group at its limit (m).
    pub turn_radius_m_at_full_rudder: f64,
    /// Pitch rate with the stern-plane group at its limit (deg/s).
    pub pitch_rate_degps_at_full_plane: f64,
    /// Sway speed per lateral-thruster rpm (m/s/rpm).
    #[serde(default)]
    pub lateral_mps_per_rpm: f64,
    /// Heave speed per vertical-thruster rpm (m/s/rpm).
    #[serde(default)]
    pub vertical_mps_per_rpm: f64,
}

/// Autopilot gains, as a vehicle file's `[autopilot]` table (scenarios may override).
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct AutopilotGains {
    /// Heading: rudder (rad) per rad of heading error.
    pub heading_kp: f64,
    /// Heading: integral gain (1/s).
    pub heading_ki: f64,
    /// Heading: rudder per rad/s of yaw rate (s).
    pub heading_kd: f64,
    /// Pitch: stern plane (rad) per rad of pitch error.
    pub pitch_kp: f64,
    /// Pitch: integral gain (1/s).
    pub pitch_ki: f64,
    /// Pitch: plane per rad/s of pitch rate (s).
    pub pitch_kd: f64,
    /// Depth: pitch (rad) per m of depth error.
    pub depth_kp: f64,
    /// Depth: integral gain (rad/(m·s)).
    pub depth_ki: f64,
    /// Depth: pitch (rad) per m/s of depth rate (damping; 0 when omitted).
    #[serde(default)]
    pub depth_kd: f64,
    /// Depth: the largest pitch it asks for (deg).
    pub max_pitch_deg: f64,
    /// Speed: rpm per m/s of speed error, on top of the feedforward.
    pub speed_kp: f64,
    /// Speed: integral gain (rpm/(m·s)).
    pub speed_ki: f64,
    /// Yaw-rate loop for curvature commands: rudder (rad) per rad/s of yaw-rate error.
    pub yaw_rate_kp: f64,
    /// Station keeping on the tunnel thrusters, for vehicles that have them.
    #[serde(default)]
    pub hover: Option<HoverGains>,
}

/// Gains of the hover (station-keeping) controller, in the vehicle's `[autopilot.hover]`:
/// PD loops asking for forces, which each thruster's `T = c n|n|` turns into rpm.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct HoverGains {
    /// Main screws together: N per m of along-body position error.
    pub surge_kp: f64,
    /// Main screws together: N per m/s of surge.
    pub surge_kd: f64,
    /// Lateral thrusters together: N per m of sideways error.
    pub sway_kp: f64,
    /// Lateral thrusters together: N per m/s of sway.
    pub sway_kd: f64,
    /// Vertical thrusters together: N per m of depth error.
    pub heave_kp: f64,
    /// Vertical thrusters together: N per m/s of heave.
    pub heave_kd: f64,
    /// Lateral thrusters in opposition: N (each) per rad of heading error.
    pub yaw_kp: f64,
    /// Lateral thrusters in opposition: N (each) per rad/s of yaw rate.
    pub yaw_kd: f64,
}
