//! What a recorded file holds, as plain data: the header written once
//! (static grain data and provenance) and the frames written as the run goes.
//! The writer takes these types and the reader returns them, so a round trip
//! compares with `==`.

/// Grains and discs, fixed for the whole run.
#[derive(Clone, Debug, PartialEq)]
pub struct StaticData {
    /// N_l, discs per grain.
    pub discs_per_grain: u32,
    /// Per disc: radius (L), mass (M), grain index, offset b_k of the disc
    /// centre from its grain's centre along the grain axis (L).
    pub radius: Vec<f64>,
    pub disc_mass: Vec<f64>,
    pub grain: Vec<u32>,
    pub body_offset: Vec<f64>,
    /// Per grain: mass (M), moment of inertia about its centre (M L²).
    pub grain_mass: Vec<f64>,
    pub grain_inertia: Vec<f64>,
    /// The walls: name, outward normal of the half plane the grains live
    /// in, and the wall's offset (a point p on the wall satisfies n·p = offset).
    pub walls: Vec<WallInfo>,
}

impl StaticData {
    pub fn discs(&self) -> usize {
        self.radius.len()
    }
    pub fn grains(&self) -> usize {
        self.grain_mass.len()
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct WallInfo {
    pub name: String,
    pub normal: [f64; 2],
    pub offset: f64,
}

/// Where a run came from and what it is.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Provenance {
    /// The full scene, every setting, as TOML.
    pub scene_toml: String,
    pub scene_name: String,
    pub seed: u64,
    pub program: String,
    pub program_version: String,
    /// RFC 3339, UTC.
    pub created: String,
    /// The contact law's name (wca, linear, hertz).
    pub law: String,
    /// R0 (L).
    pub half_width: f64,
    /// dt (T).
    pub dt: f64,
    /// Height of the region the grains were placed in (L), which sets the
    /// impact speed of the time-step choice; kept so a restart chooses the same dt.
    pub placement_height: f64,
    /// A run restarted from a recorded preparation: that file and frame.
    pub prepared_from: Option<String>,
    /// Which engine made the run, and where and how it ran.
    pub origin: Origin,
}

/// Which engine made a run and where it ran. Every field is empty (and
/// `threads` 0) in files written before these were recorded.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Origin {
    /// The engine's git commit (40 hex digits), or "unknown" when it was
    /// built outside a git checkout.
    pub commit: String,
    /// "clean", or "dirty" when tracked files differed from `commit` at
    /// build time, or "unknown".
    pub tree: String,
    /// The build profile and optimisation level, e.g. "release, opt-level 3".
    pub profile: String,
    /// The widest vector unit the build uses: "avx512", "avx2" or "scalar".
    pub vector_path: String,
    /// The target features the build was compiled for, comma separated.
    pub target_features: String,
    /// The CPU model of the host that ran it.
    pub host_cpu: String,
    /// Threads the simulation ran on.
    pub threads: u64,
    /// The command line that started the run, each argument shell-quoted.
    pub command_line: String,
}

impl Origin {
    /// The commit in short form, with "-dirty" for a dirty tree: "01df657",
    /// "01df657-dirty"; "unrecorded" for a file written before commits were.
    pub fn engine(&self) -> String {
        if self.commit.is_empty() {
            return "unrecorded".into();
        }
        let short = if self.commit.len() >= 7 && self.commit.bytes().all(|b| b.is_ascii_hexdigit()) {
            &self.commit[..7]
        } else {
            &self.commit[..]
        };
        match self.tree.as_str() {
            "dirty" => format!("{short}-dirty"),
            _ => short.to_string(),
        }
    }
}

/// The two phases; the recorded time has its origin at wall removal, so
/// preparation frames have t ≤ 0.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Phase {
    Preparation = 0,
    Collapse = 1,
}

impl Phase {
    pub fn from_code(code: u8) -> Option<Phase> {
        match code {
            0 => Some(Phase::Preparation),
            1 => Some(Phase::Collapse),
            _ => None,
        }
    }
    pub fn name(self) -> &'static str {
        match self {
            Phase::Preparation => "preparation",
            Phase::Collapse => "collapse",
        }
    }
}

/// Number of energy observables ([`crate::layout::ENERGY_OBSERVABLES`]).
pub const ENERGIES: usize = 11;

/// Scalar observables of one frame (energies in M L² T⁻²).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Observables {
    pub kinetic_translation: f64,
    pub kinetic_rotation: f64,
    /// −Σ M·(g·X).
    pub potential_gravity: f64,
    /// Σ u(δ) + ½·κ_t·ξ² (+ ½·k_r·θ_r² with EPSD rolling resistance) over
    /// pair and wall contacts.
    pub potential_elastic: f64,
    /// Work dissipated since the start of the run.
    pub dissipated_damping: f64,
    pub dissipated_friction: f64,
    pub dissipated_drag: f64,
    /// Work of the rolling torques (zero without rolling resistance, and in
    /// files written before it existed).
    pub dissipated_rolling: f64,
    /// Elastic energy of the wall contacts when the walls were removed.
    pub dissipated_wall_removal: f64,
    /// Work of the tangential dashpot γ_t (zero without one, and in files
    /// written before it existed).
    pub dissipated_tangential_damping: f64,
    /// Kinetic energy of grains when they fell asleep (zero without
    /// sleeping grains, and in files written before them).
    pub dissipated_sleep: f64,
    /// Pair plus wall contacts with δ > 0.
    pub contacts: u64,
    /// Grains asleep, and sleepers woken since the run began (zero without
    /// sleeping grains).
    pub sleeping: u64,
    pub wake_events: u64,
}

impl Observables {
    /// The energies in the order of [`crate::layout::ENERGY_OBSERVABLES`].
    pub fn energies(&self) -> [f64; ENERGIES] {
        [
            self.kinetic_translation,
            self.kinetic_rotation,
            self.potential_gravity,
            self.potential_elastic,
            self.dissipated_damping,
            self.dissipated_friction,
            self.dissipated_drag,
            self.dissipated_wall_removal,
            self.dissipated_rolling,
            self.dissipated_tangential_damping,
            self.dissipated_sleep,
        ]
    }

    /// The inverse of [`Observables::energies`].
    pub fn from_energies(e: [f64; ENERGIES], contacts: u64) -> Observables {
        Observables {
            kinetic_translation: e[0],
            kinetic_rotation: e[1],
            potential_gravity: e[2],
            potential_elastic: e[3],
            dissipated_damping: e[4],
            dissipated_friction: e[5],
            dissipated_drag: e[6],
            dissipated_wall_removal: e[7],
            dissipated_rolling: e[8],
            dissipated_tangential_damping: e[9],
            dissipated_sleep: e[10],
            contacts,
            sleeping: 0,
            wake_events: 0,
        }
    }

    /// Kinetic + potential + dissipated: constant up to the integrator's error.
    pub fn budget(&self) -> f64 {
        self.energies().iter().sum()
    }

    /// Work dissipated since the start of the run.
    pub fn dissipated(&self) -> f64 {
        self.dissipated_damping
            + self.dissipated_friction
            + self.dissipated_drag
            + self.dissipated_wall_removal
            + self.dissipated_rolling
            + self.dissipated_tangential_damping
            + self.dissipated_sleep
    }
}

/// Disc–disc contacts of a frame, one entry per contact (δ > 0).
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Contacts {
    /// Disc indices (i, j), i < j; forces act on i, the opposite on j.
    pub pair: Vec<[u32; 2]>,
    /// F_n along n = (x_i − x_j)/|x_i − x_j| and F_t along n rotated by +90° (M L T⁻²).
    pub normal_force: Vec<f64>,
    pub tangential_force: Vec<f64>,
    /// δ (L).
    pub overlap: Vec<f64>,
    /// ξ, the tangential spring (L): restart state.
    pub tangential_spring: Vec<f64>,
    /// 1 when the spring sits at the Coulomb cap.
    pub sliding: Vec<u8>,
    /// M_r, the rolling torque on i (−M_r on j) (M L² T⁻²): one per contact
    /// in runs with rolling resistance, empty otherwise.
    pub rolling_torque: Vec<f64>,
    /// θ_r, the rolling spring (rad, the integral of ω_i − ω_j): restart
    /// state, one per contact in runs with EPSD rolling resistance, empty
    /// otherwise.
    pub rolling_spring: Vec<f64>,
}

impl Contacts {
    pub fn len(&self) -> usize {
        self.pair.len()
    }
    pub fn is_empty(&self) -> bool {
        self.pair.is_empty()
    }
    /// Empties every row, keeping the buffers (a frame refilled).
    pub fn clear(&mut self) {
        let Contacts {
            pair,
            normal_force,
            tangential_force,
            overlap,
            tangential_spring,
            sliding,
            rolling_torque,
            rolling_spring,
        } = self;
        pair.clear();
        sliding.clear();
        for v in [
            normal_force,
            tangential_force,
            overlap,
            tangential_spring,
            rolling_torque,
            rolling_spring,
        ] {
            v.clear();
        }
    }
}

/// Disc–wall contacts of a frame.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct WallContacts {
    pub disc: Vec<u32>,
    /// Index into [`StaticData::walls`].
    pub wall: Vec<u8>,
    /// F_n along the wall normal, F_t along the normal rotated by +90°.
    pub normal_force: Vec<f64>,
    pub tangential_force: Vec<f64>,
    pub overlap: Vec<f64>,
    pub tangential_spring: Vec<f64>,
    pub sliding: Vec<u8>,
    /// M_r on the disc (M L² T⁻²), as for [`Contacts::rolling_torque`].
    pub rolling_torque: Vec<f64>,
    /// θ_r of the disc against the wall (rad), as for [`Contacts::rolling_spring`].
    pub rolling_spring: Vec<f64>,
}

impl WallContacts {
    pub fn len(&self) -> usize {
        self.disc.len()
    }
    pub fn is_empty(&self) -> bool {
        self.disc.is_empty()
    }
    /// Empties every row, keeping the buffers (a frame refilled).
    pub fn clear(&mut self) {
        let WallContacts {
            disc,
            wall,
            normal_force,
            tangential_force,
            overlap,
            tangential_spring,
            sliding,
            rolling_torque,
            rolling_spring,
        } = self;
        disc.clear();
        wall.clear();
        sliding.clear();
        for v in [
            normal_force,
            tangential_force,
            overlap,
            tangential_spring,
            rolling_torque,
            rolling_spring,
        ] {
            v.clear();
        }
    }
}

/// One recorded instant. Vectors of 2-vectors are interleaved (x0, y0, x1, …).
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Frame {
    pub step: u64,
    /// Time since wall removal (T); negative during preparation.
    pub time: f64,
    pub phase: u8,
    /// Per disc (2N values): position (L), velocity (L T⁻¹).
    pub disc_position: Vec<f64>,
    pub disc_velocity: Vec<f64>,
    /// Per grain: centre (2G, L), velocity (2G, L T⁻¹), orientation θ of
    /// the axis (G, rad), angular velocity ω (G, T⁻¹), force (2G, M L T⁻²)
    /// and torque (G, M L² T⁻²) of the last force evaluation.
    pub grain_position: Vec<f64>,
    pub grain_velocity: Vec<f64>,
    pub grain_orientation: Vec<f64>,
    pub grain_angular_velocity: Vec<f64>,
    pub grain_force: Vec<f64>,
    pub grain_torque: Vec<f64>,
    /// Which walls exert force (one flag per wall of [`StaticData::walls`]).
    pub walls_active: Vec<u8>,
    pub observables: Observables,
    /// Present when the scene records contacts in this phase.
    pub contacts: Option<Contacts>,
    pub wall_contacts: Option<WallContacts>,
}

/// How a run ended, as written to `/run@status`.
#[derive(Clone, Debug, PartialEq)]
pub enum Status {
    Running,
    Completed,
    Failed(String),
    Interrupted,
}

impl Status {
    pub fn text(&self) -> String {
        match self {
            Status::Running => "running".into(),
            Status::Completed => "completed".into(),
            Status::Failed(why) => format!("failed: {why}"),
            Status::Interrupted => "interrupted".into(),
        }
    }
    pub fn parse(text: &str) -> Status {
        match text {
            "running" => Status::Running,
            "completed" => Status::Completed,
            "interrupted" => Status::Interrupted,
            other => Status::Failed(other.strip_prefix("failed: ").unwrap_or(other).to_string()),
        }
    }
}

/// What the run measured, written when it ends (or when the walls go).
#[derive(Clone, Debug, PartialEq, Default)]
pub struct RunSummary {
    /// H0 (L) and a = H0/R0, known once the preparation ends.
    pub initial_height: Option<f64>,
    pub aspect_ratio: Option<f64>,
    pub preparation_stop: Option<String>,
    pub collapse_stop: Option<String>,
    /// R∞ and H∞ of the final state (L).
    pub runout: Option<f64>,
    pub final_height: Option<f64>,
    pub wall_seconds: Option<f64>,
}
