//! Names, units and version of the file layout (described for people in
//! `schemas/LAYOUT.md`, which a test checks against what the writer writes).

/// Version of this layout; the reader refuses any other.
pub const SCHEMA_VERSION: u32 = 1;
/// H5MD version followed where it fits.
pub const H5MD_VERSION: [i32; 2] = [1, 1];
/// Name and version of the extension module (orientation, contacts, …).
pub const MODULE: &str = "granular_column";
pub const MODULE_VERSION: [i32; 2] = [1, 0];

pub const DISCS: &str = "particles/discs";
pub const GRAINS: &str = "particles/grains";
pub const OBSERVABLES: &str = "observables";
pub const CONTACTS: &str = "contacts";
pub const WALL_CONTACTS: &str = "wall_contacts";
pub const PARAMETERS: &str = "parameters";
pub const RUN: &str = "run";
pub const CHECKPOINTS: &str = "checkpoints";
/// The state at the end of the preparation, just before the walls go.
pub const PREPARED: &str = "checkpoints/prepared";

/// The shared step and time of every time-dependent element.
pub const STEP: &str = "particles/discs/position/step";
pub const TIME: &str = "particles/discs/position/time";

/// Units, as H5MD unit strings in the simulation's own units: L is the
/// length in which the mean diameter is 0.6, T the time in which g = 9.81 L T⁻²,
/// M the mass in which the density is ρ (8 by default) M L⁻³.
pub mod unit {
    pub const LENGTH: &str = "L";
    pub const TIME: &str = "T";
    pub const MASS: &str = "M";
    pub const VELOCITY: &str = "L T-1";
    pub const ANGLE: &str = "rad";
    pub const ANGULAR_VELOCITY: &str = "rad T-1";
    pub const FORCE: &str = "M L T-2";
    pub const TORQUE: &str = "M L2 T-2";
    pub const ENERGY: &str = "M L2 T-2";
    pub const INERTIA: &str = "M L2";
}

/// Time-dependent per-grain elements under [`GRAINS`]: (name, components, unit).
pub const GRAIN_SERIES: [(&str, usize, &str); 6] = [
    ("position", 2, unit::LENGTH),
    ("velocity", 2, unit::VELOCITY),
    ("orientation", 1, unit::ANGLE),
    ("angular_velocity", 1, unit::ANGULAR_VELOCITY),
    ("force", 2, unit::FORCE),
    ("torque", 1, unit::TORQUE),
];

/// Scalar observables under [`OBSERVABLES`]: (name, unit). The last three,
/// [`OPTIONAL_ENERGIES`], are absent from files written before rolling
/// resistance, tangential damping and sleeping grains, and read there as zero.
pub const ENERGY_OBSERVABLES: [(&str, &str); crate::frame::ENERGIES] = [
    ("kinetic_energy_translation", unit::ENERGY),
    ("kinetic_energy_rotation", unit::ENERGY),
    ("potential_energy_gravity", unit::ENERGY),
    ("potential_energy_elastic", unit::ENERGY),
    ("dissipated_normal_damping", unit::ENERGY),
    ("dissipated_friction", unit::ENERGY),
    ("dissipated_drag", unit::ENERGY),
    ("dissipated_wall_removal", unit::ENERGY),
    ("dissipated_rolling", unit::ENERGY),
    ("dissipated_tangential_damping", unit::ENERGY),
    ("dissipated_sleep", unit::ENERGY),
];

/// The energy observable files before rolling resistance lack.
pub const SINCE_ROLLING: &str = "dissipated_rolling";

/// The energy observable files before tangential damping lack.
pub const SINCE_TANGENTIAL_DAMPING: &str = "dissipated_tangential_damping";

/// The energy observable files before sleeping grains lack.
pub const SINCE_SLEEP: &str = "dissipated_sleep";

/// Energy observables a file may lack (written before they existed): read as zero.
pub const OPTIONAL_ENERGIES: [&str; 3] = [SINCE_ROLLING, SINCE_TANGENTIAL_DAMPING, SINCE_SLEEP];

/// Count observables under [`OBSERVABLES`] beside `contact_count`: grains
/// asleep at the frame and sleepers woken since the run began. Files written
/// before sleeping grains lack them (read as zero).
pub const SLEEP_COUNTS: [&str; 2] = ["sleeping", "wake_events"];

/// Per-contact datasets of the ragged contact layouts (name, unit); the
/// index datasets (`pair`, or `disc` and `wall`) and `sliding` come beside them.
pub const CONTACT_FIELDS: [(&str, &str); 4] = [
    ("normal_force", unit::FORCE),
    ("tangential_force", unit::FORCE),
    ("overlap", unit::LENGTH),
    ("tangential_spring", unit::LENGTH),
];

/// The per-contact dataset of runs with rolling resistance, beside the
/// [`CONTACT_FIELDS`] (absent from the others).
pub const ROLLING_TORQUE: (&str, &str) = ("rolling_torque", unit::TORQUE);

/// The per-contact rolling spring θ_r of runs with EPSD rolling resistance
/// (restart state, as the tangential spring), beside [`ROLLING_TORQUE`].
pub const ROLLING_SPRING: (&str, &str) = ("rolling_spring", unit::ANGLE);

/// The scene setting that records contacts, for messages.
pub const RECORD_CONTACTS_SETTING: &str = "record.<phase>.contacts";
