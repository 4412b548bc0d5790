//! Coarse-grained stress of a settled column between its walls: the
//! vertical momentum balance of the grains above each height.

use std::sync::Arc;
use std::sync::atomic::AtomicBool;

use analyze::fields::{self, Grid, Kernel, coarse_grain};
use schemas::{Recording, RunSummary, Status};

/// The tests here run one at a time: pvpython, started by one, inherits
/// (by fork) the descriptors of files another has open for writing, and
/// with them HDF5's lock on those files until it exits.
static ONE_AT_A_TIME: std::sync::Mutex<()> = std::sync::Mutex::new(());

/// In the settled column, at every height y away from the floor and the
/// free surface (three mean diameters), the coarse-grained σ_yy summed
/// across the row, ∫ σ_yy dx, carries the weight of the grains above y
/// less what the side walls hold up by friction above y (Janssen's
/// effect), to 2 % (seen: 1.6·10⁻³ at worst over 32 rows; both sides
/// spread by the same kernel). σ_xx/σ_yy at mid-height is printed (1.17).
#[test]
fn a_settled_column_carries_its_weight() {
    let _alone = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let dir = std::env::temp_dir().join(format!("analyze-fields-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("settled.h5");
    let text = "seed = 2\n[column]\ngrains = 300\nhalf_width = 4.0\n[collapse]\nduration = 0.001\n";
    let scene = sim::run::scene::Scene::parse(text, "settled", &["run.threads=1".into()]).unwrap();
    let mut column = sim::run::column::Column::new(scene).unwrap();
    let mut r = sim::run::recorder::Recorder::start(&path, &column, None, Arc::new(AtomicBool::new(false))).unwrap();
    column.run(&mut r).unwrap();
    r.finish(Status::Completed, &column.world, RunSummary::default())
        .unwrap();

    let rec = Recording::open(&path).unwrap();
    let state = rec.checkpoint("prepared").unwrap();
    let st = &rec.statics;
    let particles = fields::state::particles(st, &state);
    let branches = fields::state::branches(st, &state).expect("the checkpoint holds its contacts");
    let top = particles.iter().map(|p| p.position[1] + p.radius).fold(0.0, f64::max);
    let d = 2.0 * st.radius.iter().sum::<f64>() / st.radius.len() as f64;
    let kernel = Kernel::Lucy { width: d };
    let grid = Grid::covering(-4.0 - 2.0 * d, 4.0 + 2.0 * d, -2.0 * d, top + 2.0 * d, d / 2.0);
    let f = coarse_grain(grid, kernel, &particles, &branches);
    let g = 9.81;
    let row = |j: usize, value: &dyn Fn(usize) -> f64| (0..grid.nx).map(|i| value(j * grid.nx + i)).sum::<f64>();
    let row_mass: Vec<f64> = (0..grid.ny)
        .map(|j| row(j, &|k| f.density[k]) * grid.cell * grid.cell)
        .collect();
    // The side walls' upward pull on the grains, spread by the same kernel
    // from each contact point, as a "density" of force per unit area.
    let walls = state.wall_contacts.as_ref().unwrap();
    let pulls: Vec<fields::Particle> = (0..walls.len())
        .filter(|&c| st.walls[walls.wall[c] as usize].name != "floor")
        .map(|c| {
            let (k, n) = (walls.disc[c] as usize, st.walls[walls.wall[c] as usize].normal);
            fields::Particle {
                position: [
                    state.disc_position[2 * k] - st.radius[k] * n[0],
                    state.disc_position[2 * k + 1],
                ],
                velocity: [0.0; 2],
                // t = n rotated by +90°: its vertical part is n_x.
                mass: walls.normal_force[c] * n[1] + walls.tangential_force[c] * n[0],
                radius: 0.0,
                axis: None,
            }
        })
        .collect();
    let pull = coarse_grain(grid, kernel, &pulls, &[]);
    let row_held: Vec<f64> = (0..grid.ny)
        .map(|j| row(j, &|k| pull.density[k]) * grid.cell * grid.cell)
        .collect();
    let mut checked = 0;
    let mut worst: f64 = 0.0;
    for j in 0..grid.ny {
        let y = grid.centre(j * grid.nx)[1];
        if y < 3.0 * d || y > top - 3.0 * d {
            continue;
        }
        let sigma_yy = row(j, &|k| f.stress(k)[2]) * grid.cell;
        let weight = g * (row_mass[j + 1..].iter().sum::<f64>() + 0.5 * row_mass[j]);
        let held = row_held[j + 1..].iter().sum::<f64>() + 0.5 * row_held[j];
        let error = (sigma_yy - (weight - held)) / weight;
        worst = worst.max(error.abs());
        assert!(
            error.abs() < 0.02,
            "y = {y:.2}: ∫σ_yy dx = {sigma_yy:.3}, weight {weight:.3}, walls hold {held:.3}"
        );
        checked += 1;
    }
    assert!(checked >= 10, "{checked} rows checked");
    let mid = (0..grid.len())
        .filter(|&k| {
            let c = grid.centre(k);
            c[0].abs() < 2.0 && (c[1] - 0.5 * top).abs() < 0.5 * d
        })
        .map(|k| f.stress(k))
        .fold([0.0; 3], |a, s| [a[0] + s[0], a[1] + s[1], a[2] + s[2]]);
    eprintln!(
        "settled column: {checked} rows, worst balance error {worst:.2e}; σ_xx/σ_yy at mid-height {:.3}",
        mid[0] / mid[2]
    );
}

/// The fields schemas/LAYOUT.md's table of field files lists, sorted; the
/// rows marked "rods only" when `rods`.
fn documented_fields(rods: bool) -> Vec<String> {
    let layout = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../schemas/LAYOUT.md")).unwrap();
    let table = &layout[layout.find("## Field files").expect("the section")..];
    let mut documented: Vec<String> = table
        .lines()
        .filter(|l| l.starts_with("| `fields/") && (rods || !l.contains("rods only")))
        .flat_map(|l| {
            l.split('|')
                .nth(1)
                .unwrap()
                .split(',')
                .map(|n| n.trim().trim_matches('`').to_string())
        })
        .map(|n| n.trim_start_matches("fields/").to_string())
        .collect();
    documented.sort();
    documented
}

/// `analyze fields`' file round-trips the fields of the frames it was
/// given (exactly: the file holds what the coarse-graining computed), says
/// how it was made, ParaView opens its two sidecars (pvpython), and a
/// recording without contacts is refused naming the setting that records
/// them.
#[test]
fn the_field_file_holds_the_computed_fields() {
    let _alone = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let dir = std::env::temp_dir().join(format!("analyze-fieldfile-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let record = |name: &str, contacts: bool| {
        let path = dir.join(name);
        let text = "seed = 5\n[column]\ngrains = 120\nhalf_width = 3.0\n[preparation]\nduration = 1.5\n\
                    [collapse]\nduration = 0.3\n";
        let sets = [
            "run.threads=1".to_string(),
            format!("record.collapse.contacts={contacts}"),
            format!("record.preparation.contacts={contacts}"),
            "record.preparation.interval=0.5".to_string(),
        ];
        let scene = sim::run::scene::Scene::parse(text, "fields", &sets).unwrap();
        let mut column = sim::run::column::Column::new(scene).unwrap();
        let mut r =
            sim::run::recorder::Recorder::start(&path, &column, None, Arc::new(AtomicBool::new(false))).unwrap();
        column.run(&mut r).unwrap();
        r.finish(Status::Completed, &column.world, RunSummary::default())
            .unwrap();
        Recording::open(&path).unwrap()
    };
    let rec = record("with.h5", true);
    let frames: Vec<usize> = (0..rec.frames()).filter(|&k| rec.phases[k] == 1).collect();
    let kernel = Kernel::Gaussian { width: 0.6 };
    let out = dir.join("with-fields.h5");
    let groups: Vec<Vec<usize>> = frames.iter().map(|&k| vec![k]).collect();
    let grid = fields::file::write(&rec, &groups, kernel, 0.3, &out).unwrap();
    let file = schemas::fields::FieldFile::open(&out).unwrap();
    assert_eq!((file.grid.nx, file.grid.ny, file.grid.cell), (grid.nx, grid.ny, 0.3));
    assert_eq!(file.times.len(), frames.len());
    assert_eq!(file.text("kernel").unwrap(), "gaussian");
    assert_eq!(file.number("kernel_width").unwrap(), 0.6);
    assert_eq!(file.number("kernel_cutoff").unwrap(), kernel.cutoff());
    let k = frames.len() - 1;
    let state = rec.frame(frames[k], true).unwrap();
    let again = coarse_grain(
        grid,
        kernel,
        &fields::state::particles(&rec.statics, &state),
        &fields::state::branches(&rec.statics, &state).unwrap(),
    );
    assert_eq!(file.times[k], state.time);
    assert_eq!(file.field("density", k).unwrap(), again.density);
    assert_eq!(
        file.field("contact_stress", k).unwrap(),
        again.contact_stress.as_flattened()
    );
    let pressure = file.field("pressure", k).unwrap();
    let friction = file.field("friction", k).unwrap();
    for c in 0..grid.len() {
        let (p, tau) = fields::pressure_and_shear(again.stress(c));
        assert_eq!(pressure[c], p);
        assert!(p <= 0.0 && friction[c].is_nan() || friction[c] == tau / p);
    }
    assert!(!schemas::partial_path(&out).exists());
    // schemas/LAYOUT.md's table of field files lists exactly the fields written.
    let mut names = file.names().unwrap();
    names.sort();
    let documented = documented_fields(false);
    assert_eq!(names, documented, "fields written against schemas/LAYOUT.md");

    // Averaged over the first two frames: the arithmetic mean of their
    // fields (exactly, up to one rounding), at the mean of their times.
    let pair = vec![frames[0], frames[1]];
    let averaged = dir.join("averaged-fields.h5");
    let pair_grid = fields::file::write(&rec, std::slice::from_ref(&pair), kernel, 0.3, &averaged).unwrap();
    let mean_file = schemas::fields::FieldFile::open(&averaged).unwrap();
    let each: Vec<fields::Fields> = pair
        .iter()
        .map(|&j| {
            let s = rec.frame(j, true).unwrap();
            let b = fields::state::branches(&rec.statics, &s).unwrap();
            coarse_grain(pair_grid, kernel, &fields::state::particles(&rec.statics, &s), &b)
        })
        .collect();
    assert!(each[0].density != each[1].density, "two different states");
    assert_eq!(mean_file.times, vec![0.5 * (rec.times[pair[0]] + rec.times[pair[1]])]);
    let rho = mean_file.field("density", 0).unwrap();
    for (c, got) in rho.iter().enumerate() {
        let want = 0.5 * (each[0].density[c] + each[1].density[c]);
        assert!(
            (got - want).abs() <= 1e-15 * want.abs().max(1e-300),
            "cell {c}: {got} against {want}"
        );
    }
    // ParaView opens both sidecars: times, the grid in the x–y plane, a value.
    let density = file.field("density", k).unwrap();
    let peak = (0..density.len())
        .max_by(|&a, &b| density[a].total_cmp(&density[b]))
        .unwrap();
    let script = concat!(env!("CARGO_MANIFEST_DIR"), "/../tests/python/check_fields_paraview.py");
    let pv = std::process::Command::new("pvpython")
        .arg("--force-offscreen-rendering")
        .arg(script)
        .arg(std::fs::canonicalize(&out).unwrap())
        .args([
            frames.len().to_string(),
            grid.nx.to_string(),
            grid.ny.to_string(),
            format!("{:e}", grid.x0),
            format!("{:e}", grid.y0),
            format!("{:e}", grid.cell),
            k.to_string(),
            peak.to_string(),
            format!("{:e}", density[peak]),
        ])
        .output()
        .expect("pvpython (Debian's python3-paraview, installed by tests/setup.sh)");
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&pv.stdout),
        String::from_utf8_lossy(&pv.stderr)
    );
    assert!(
        pv.status.success() && text.matches("check_fields_paraview: ").count() == 2,
        "{text}"
    );

    let without = record("without.h5", false);
    let frames: Vec<usize> = (0..without.frames()).filter(|&k| without.phases[k] == 1).collect();
    let groups: Vec<Vec<usize>> = frames.iter().map(|&k| vec![k]).collect();
    let e = fields::file::write(&without, &groups, kernel, 0.3, &dir.join("without-fields.h5")).unwrap_err();
    assert!(e.to_string().contains("record.collapse.contacts"), "{e}");

    // The preparation's frames (times before wall removal, negative): chosen
    // among phase 0 only, coarse-grained at their own times, and refused
    // naming record.preparation.contacts when their contacts are missing.
    let chosen = analyze::profile::choose_phase_frames(&rec, 0, &[-0.7], Some(0.5));
    assert!(chosen.len() >= 3, "{chosen:?}");
    assert!(chosen.iter().all(|&k| rec.phases[k] == 0 && rec.times[k] <= 0.0));
    assert_eq!(chosen[0], (0..rec.frames()).find(|&k| rec.phases[k] == 0).unwrap());
    let prepared = dir.join("preparation-fields.h5");
    let groups: Vec<Vec<usize>> = chosen.iter().map(|&k| vec![k]).collect();
    fields::file::write(&rec, &groups, kernel, 0.3, &prepared).unwrap();
    let times: Vec<f64> = chosen.iter().map(|&k| rec.times[k]).collect();
    assert_eq!(schemas::fields::FieldFile::open(&prepared).unwrap().times, times);
    // On the command line, --times alone gives those frames only; with
    // --every, the grid, the first and last frames, and the times.
    let times_only = dir.join("times-only.h5");
    let with_every = dir.join("times-every.h5");
    for (args, out) in [
        (&["--times", "0.1"][..], &times_only),
        (&["--times", "0.1", "--every", "0.1"], &with_every),
    ] {
        let o = std::process::Command::new(env!("CARGO_BIN_EXE_analyze"))
            .arg("fields")
            .arg(dir.join("with.h5"))
            .args(args)
            .arg("-o")
            .arg(out)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    let nearest = analyze::profile::nearest_phase_frames(&rec, 1, &[0.1]);
    assert_eq!(nearest.len(), 1);
    assert_eq!(
        schemas::fields::FieldFile::open(&times_only).unwrap().times,
        vec![rec.times[nearest[0]]]
    );
    let gridded = analyze::profile::choose_phase_frames(&rec, 1, &[0.1], Some(0.1));
    assert!(gridded.len() >= 3, "{gridded:?}");
    assert_eq!(
        schemas::fields::FieldFile::open(&with_every).unwrap().times,
        gridded.iter().map(|&k| rec.times[k]).collect::<Vec<_>>()
    );
    let chosen = analyze::profile::choose_phase_frames(&without, 0, &[], Some(0.5));
    let groups: Vec<Vec<usize>> = chosen.iter().map(|&k| vec![k]).collect();
    let e = fields::file::write(&without, &groups, kernel, 0.3, &dir.join("without-prep.h5")).unwrap_err();
    assert!(e.to_string().contains("record.preparation.contacts"), "{e}");
}

/// A column of rods: each rod's discs lie along its recorded axis
/// (cos θ, sin θ) (10⁻⁹), the field file adds Q, S and the director
/// (as schemas/LAYOUT.md lists them), and Q in a cell is the disc-area
/// weighted mean of 2 u ⊗ u − 1 computed here from the grains (10⁻¹²),
/// with S in [0, 1] and a unit director wherever a disc is.
#[test]
fn rods_give_their_orientation_field() {
    let _alone = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let dir = std::env::temp_dir().join(format!("analyze-rodfields-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("rods.h5");
    let text = "seed = 3\n[column]\ngrains = 60\ndiscs_per_grain = 3\nhalf_width = 3.0\n[preparation]\n\
                duration = 1.5\n[collapse]\nduration = 0.3\n";
    let scene = sim::run::scene::Scene::parse(text, "rods", &["run.threads=1".into()]).unwrap();
    let mut column = sim::run::column::Column::new(scene).unwrap();
    let mut r = sim::run::recorder::Recorder::start(&path, &column, None, Arc::new(AtomicBool::new(false))).unwrap();
    column.run(&mut r).unwrap();
    r.finish(Status::Completed, &column.world, RunSummary::default())
        .unwrap();
    let rec = Recording::open(&path).unwrap();
    let st = &rec.statics;
    let k = rec.frames() - 1;
    let state = rec.frame(k, true).unwrap();
    let particles = fields::state::particles(st, &state);
    for g in 0..60 {
        let discs: Vec<usize> = (0..st.discs()).filter(|&d| st.grain[d] as usize == g).collect();
        let (a, b) = (particles[discs[0]].position, particles[*discs.last().unwrap()].position);
        let u = particles[discs[0]].axis.expect("a rod's disc has an axis");
        let v = [b[0] - a[0], b[1] - a[1]];
        let cross = u[0] * v[1] - u[1] * v[0];
        assert!(
            cross.abs() < 1e-9 * v[0].hypot(v[1]),
            "rod {g}: axis {u:?}, discs along {v:?}"
        );
    }
    let kernel = Kernel::Lucy { width: 0.6 };
    let out = dir.join("rods-fields.h5");
    let grid = fields::file::write(&rec, &[vec![k]], kernel, 0.3, &out).unwrap();
    let file = schemas::fields::FieldFile::open(&out).unwrap();
    let mut names = file.names().unwrap();
    names.sort();
    assert_eq!(
        names,
        documented_fields(true),
        "rod fields written against schemas/LAYOUT.md"
    );
    let q = file.field("orientation_tensor", 0).unwrap();
    let s = file.field("nematic_order", 0).unwrap();
    let director = file.field("director", 0).unwrap();
    let phi = kernel.evaluator();
    let mut checked = 0;
    for c in 0..grid.len() {
        let centre = grid.centre(c);
        let (mut w_sum, mut sum) = (0.0, [0.0; 3]);
        for p in &particles {
            let (dx, dy) = (centre[0] - p.position[0], centre[1] - p.position[1]);
            let w = std::f64::consts::PI * p.radius * p.radius * phi.at(dx * dx + dy * dy);
            let u = p.axis.unwrap();
            w_sum += w;
            sum[0] += w * (2.0 * u[0] * u[0] - 1.0);
            sum[1] += w * 2.0 * u[0] * u[1];
            sum[2] += w * (2.0 * u[1] * u[1] - 1.0);
        }
        if w_sum == 0.0 {
            assert!(q[3 * c].is_nan() && s[c].is_nan());
            continue;
        }
        for (n, v) in sum.iter().enumerate() {
            assert!(
                (q[3 * c + n] - v / w_sum).abs() < 1e-12,
                "cell {c}: {} against {}",
                q[3 * c + n],
                v / w_sum
            );
        }
        assert!((-1e-12..=1.0 + 1e-12).contains(&s[c]), "S = {}", s[c]);
        assert!((director[2 * c].hypot(director[2 * c + 1]) - 1.0).abs() < 1e-12);
        checked += 1;
    }
    assert!(checked > 100, "{checked} cells with discs");
}
