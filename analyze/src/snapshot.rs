//! Pictures of the grains at a time: discs to scale, rods drawn as the
//! line through their discs' centres as well, coloured by speed (blue at
//! rest to red at the frame's fastest), by grain, or static (grey-blue)
//! against flowing (orange) as [`crate::motion`] classifies them; straight
//! segments (fitted failure planes, say) can be drawn over them, and force
//! chains: each contact a segment between the two centres (a wall contact:
//! from the centre to the contact point), its width and darkness growing
//! with the normal force. A key under the picture says what the colours
//! and the widths mean.

use std::path::Path;

use plotters::prelude::*;
use schemas::{ReadError, Recording};

/// What the colour of a disc says.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Colour {
    /// |v| of the disc, from blue (0) to red (the frame's largest).
    Speed,
    /// One colour per grain.
    Grain,
    /// Static grains grey-blue, flowing grains orange (see `analyze failure`).
    Motion,
    /// Sleeping grains grey-blue, awake grains orange (runs with `integration.sleep`).
    Sleep,
}

/// A polyline drawn over a picture, in (x, y) of the run (L).
pub type Polyline = Vec<(f64, f64)>;

/// Colour of static grains in pictures.
pub const STATIC: RGBColor = RGBColor(90, 110, 150);
/// Colour of flowing grains in pictures.
pub const FLOWING: RGBColor = RGBColor(240, 140, 30);

/// What the discs' colours say, for the picture's key.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Key {
    /// Speed from blue (0) to red (the fastest disc's, L/T).
    Speed { fastest: f64 },
    /// One colour per grain.
    Grain,
    /// Static against flowing.
    Motion,
    /// Asleep against awake, and how many sleep.
    Sleep { asleep: usize },
}

/// The colour of every disc of frame `k` of `rec`, and the key to them.
pub fn disc_colours(rec: &Recording, k: usize, colour: Colour) -> anyhow::Result<(Vec<RGBColor>, Key)> {
    let st = &rec.statics;
    Ok(match colour {
        Colour::Speed => {
            let v = rec.disc_values("velocity", k)?;
            let speed: Vec<f64> = v.chunks_exact(2).map(|v| v[0].hypot(v[1])).collect();
            let fastest = speed.iter().copied().fold(0.0, f64::max).max(1e-12);
            (
                speed.iter().map(|s| ramp(s / fastest)).collect(),
                Key::Speed { fastest },
            )
        }
        Colour::Grain => (
            st.grain
                .iter()
                .map(|&g| {
                    let g = g as usize;
                    RGBColor(
                        (37 * g % 200 + 40) as u8,
                        (91 * g % 200 + 40) as u8,
                        (53 * g % 200 + 40) as u8,
                    )
                })
                .collect(),
            Key::Grain,
        ),
        Colour::Motion => {
            let scale = crate::motion::RunScale::of(rec)?;
            let is_static = crate::motion::classify(rec, k, scale, crate::motion::Thresholds::default())?;
            (motion_colours(rec, &is_static), Key::Motion)
        }
        Colour::Sleep => {
            let asleep = sleepers(rec, k)?;
            let count = asleep.iter().filter(|&&a| a).count();
            (motion_colours(rec, &asleep), Key::Sleep { asleep: count })
        }
    })
}

/// Which grains sleep at frame `k`: none when the frame counts no sleepers
/// (`observables/sleeping`), otherwise those whose recorded velocity and
/// angular velocity are exactly zero, as a sleeper's are (an awake grain's
/// are not: its kicks move it off zero). Fails when the two disagree.
pub fn sleepers(rec: &Recording, k: usize) -> anyhow::Result<Vec<bool>> {
    let counted = rec.frame(k, false)?.observables.sleeping as usize;
    let g = rec.statics.grains();
    if counted == 0 {
        return Ok(vec![false; g]);
    }
    let v = rec.grain_values("velocity", k)?;
    let w = rec.grain_values("angular_velocity", k)?;
    let asleep: Vec<bool> = (0..g)
        .map(|i| v[2 * i] == 0.0 && v[2 * i + 1] == 0.0 && w[i] == 0.0)
        .collect();
    let found = asleep.iter().filter(|&&a| a).count();
    anyhow::ensure!(
        found == counted,
        "{}: frame {k} counts {counted} sleeping grains, but {found} have zero velocities",
        rec.path().display()
    );
    Ok(asleep)
}

/// The force chains of one frame: a segment per contact pushing with
/// f_n > 0, and the mean f_n, the pictures' scale (a single hard impact
/// can carry a hundred times the mean: scaled by the largest, the network
/// would vanish).
#[derive(Clone, Debug, PartialEq)]
pub struct Chains {
    /// From, to (L) and f_n (M L T⁻²).
    pub segments: Vec<([f64; 2], [f64; 2], f64)>,
    pub mean: f64,
}

/// Chains of this many times the mean f_n and more are drawn alike (widest, black).
pub const CHAIN_SATURATION: f64 = 3.0;

/// The force chains of frame `k`: disc–disc contacts from centre to centre,
/// wall contacts from the disc's centre to the contact point
/// x − (r − δ/2)·n. The message names the setting when the frame holds no
/// contacts.
pub fn force_chains(rec: &Recording, k: usize) -> anyhow::Result<Chains> {
    let f = rec.frame(k, true)?;
    let (Some(pairs), Some(walls)) = (f.contacts.as_ref(), f.wall_contacts.as_ref()) else {
        anyhow::bail!(
            "{}: frame {k} (t = {}) holds no contacts: record them with record.collapse.contacts = true \
             (record.preparation.contacts for the preparation)",
            rec.path().display(),
            f.time
        );
    };
    let st = &rec.statics;
    let at = |d: usize| [f.disc_position[2 * d], f.disc_position[2 * d + 1]];
    let mut segments = Vec::with_capacity(pairs.len() + walls.len());
    for c in 0..pairs.len() {
        let [i, j] = pairs.pair[c].map(|d| d as usize);
        segments.push((at(i), at(j), pairs.normal_force[c]));
    }
    for c in 0..walls.len() {
        let d = walls.disc[c] as usize;
        let n = st.walls[walls.wall[c] as usize].normal;
        let reach = st.radius[d] - 0.5 * walls.overlap[c];
        let x = at(d);
        segments.push((x, [x[0] - reach * n[0], x[1] - reach * n[1]], walls.normal_force[c]));
    }
    segments.retain(|s| s.2 > 0.0);
    let mean = segments.iter().map(|s| s.2).sum::<f64>() / segments.len().max(1) as f64;
    Ok(Chains { segments, mean })
}

/// A chain's width (pixels) and grey level for f_n/(3·mean) = `t`: 1 px
/// and light grey at 0, `widest` px and black from 1 on.
fn chain_style(t: f64, widest: f64) -> (u32, RGBColor) {
    let t = t.clamp(0.0, 1.0);
    let grey = (190.0 * (1.0 - t)) as u8;
    ((1.0 + (widest - 1.0) * t).round() as u32, RGBColor(grey, grey, grey))
}

/// The widest chain (pixels): six, or less where the discs are drawn small
/// (0.6 of the mean disc radius in pixels, at least 1.5).
fn widest_chain(rec: &Recording, scale: f64) -> f64 {
    let r = &rec.statics.radius;
    let mean = r.iter().sum::<f64>() / r.len().max(1) as f64;
    (0.6 * mean * scale).clamp(1.5, 6.0)
}

/// Disc colours from a per-grain static/flowing classification.
pub fn motion_colours(rec: &Recording, is_static: &[bool]) -> Vec<RGBColor> {
    rec.statics
        .grain
        .iter()
        .map(|&g| if is_static[g as usize] { STATIC } else { FLOWING })
        .collect()
}

/// Blue → red through white for t in [0, 1].
fn ramp(t: f64) -> RGBColor {
    let t = t.clamp(0.0, 1.0);
    let (r, g, b) = if t < 0.5 {
        let s = 2.0 * t;
        (s, s, 1.0)
    } else {
        let s = 2.0 * (1.0 - t);
        (1.0, s, s)
    };
    RGBColor((255.0 * r) as u8, (255.0 * g) as u8, (255.0 * b) as u8)
}

/// Draws frame `k` of `rec` to `path` (.png or .svg), 1200 pixels wide,
/// over x ∈ [−span, span] and y ∈ [0, height] (L), with its force chains
/// when `contacts`.
pub fn draw(
    rec: &Recording,
    k: usize,
    path: &Path,
    colour: Colour,
    contacts: bool,
    (span, height): (f64, f64),
) -> anyhow::Result<()> {
    let (colours, key) = disc_colours(rec, k, colour)?;
    let chains = if contacts { Some(force_chains(rec, k)?) } else { None };
    draw_with(rec, k, path, (&colours, key), chains.as_ref(), &[], (span, height))
}

/// Pixels of the key under a picture: one row, or two on pictures too
/// narrow for the chains' key beside the discs'.
fn key_height(width: u32, chains: bool) -> u32 {
    if chains && width < WIDE_KEY { 110 } else { 60 }
}

/// The narrowest picture whose key fits on one row.
const WIDE_KEY: u32 = 1150;

/// Draws frame `k` with the given disc colours and their key, force chains
/// and polylines (L, in red) over it.
pub fn draw_with(
    rec: &Recording,
    k: usize,
    path: &Path,
    (colours, key): (&[RGBColor], Key),
    chains: Option<&Chains>,
    lines: &[Polyline],
    (span, height): (f64, f64),
) -> anyhow::Result<()> {
    crate::plot::register_font();
    let f = rec.frame(k, false)?;
    let (scale, tall) = layout(PICTURE_WIDTH, span, height);
    let picture = Picture {
        colours,
        key,
        chains,
        lines,
        span,
        scale,
        tall,
    };
    crate::plot::on_backend!(
        path,
        (PICTURE_WIDTH, tall + key_height(PICTURE_WIDTH, chains.is_some())),
        paint(rec, &f, &picture, &title(&f))
    )
}

/// Width of a picture (pixels).
const PICTURE_WIDTH: u32 = 1200;

/// Pixels per length and the height of the grains' part of a picture
/// `width` pixels wide over x ∈ [−span, span], y ∈ [0, height].
fn layout(width: u32, span: f64, height: f64) -> (f64, u32) {
    let scale = width as f64 / (2.0 * span);
    (scale, ((height * scale) as u32).max(100) + 40)
}

fn title(f: &schemas::Frame) -> String {
    format!(
        "t = {:.3} ({})",
        f.time,
        if f.phase == 0 { "preparation" } else { "collapse" }
    )
}

/// Writes `frames` of `rec` as an animated GIF (`fps` frames a second,
/// `width` pixels wide, one frame in memory at a time) or, for `.mp4`, as
/// PNG frames in a scratch folder encoded by `ffmpeg`, which must be on
/// the PATH. Every frame is drawn over the span and height of all of them.
pub fn movie(
    rec: &Recording,
    frames: &[usize],
    path: &Path,
    (colour, contacts): (Colour, bool),
    fps: f64,
    width: u32,
) -> anyhow::Result<()> {
    anyhow::ensure!(!frames.is_empty(), "{}: no frame to draw", rec.path().display());
    anyhow::ensure!(fps > 0.0 && fps <= 100.0, "--fps must be in (0, 100], not {fps}");
    schemas::refuse_special(path)?;
    crate::plot::register_font();
    let (span, height) = extent(rec, frames)?;
    let (scale, tall) = layout(width, span, height);
    let size = (width, tall + key_height(width, contacts));
    let each = |k: usize, draw: &mut dyn FnMut(&schemas::Frame, &Picture) -> anyhow::Result<()>| {
        let (colours, key) = disc_colours(rec, k, colour)?;
        let chains = if contacts { Some(force_chains(rec, k)?) } else { None };
        let f = rec.frame(k, false)?;
        let picture = Picture {
            colours: &colours,
            key,
            chains: chains.as_ref(),
            lines: &[],
            span,
            scale,
            tall,
        };
        draw(&f, &picture)
    };
    match path.extension().and_then(|e| e.to_str()).unwrap_or("") {
        "gif" => {
            if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
                std::fs::create_dir_all(dir)?;
            }
            let partial = schemas::partial_path(path);
            let delay = (1000.0 / fps).round() as u32;
            let root = BitMapBackend::gif(&partial, size, delay)
                .map_err(|e| anyhow::anyhow!("{}: {e}", partial.display()))?
                .into_drawing_area();
            for &k in frames {
                each(k, &mut |f, pic| paint(root.clone(), rec, f, pic, &title(f)))?;
            }
            drop(root);
            schemas::rename_into_place(&partial, path)?;
        }
        "mp4" => {
            let ffmpeg = which("ffmpeg").ok_or_else(|| {
                anyhow::anyhow!(
                    "{}: an MP4 needs ffmpeg on the PATH, and there is none; write a .gif instead \
                     (or install ffmpeg)",
                    path.display()
                )
            })?;
            let scratch = std::env::temp_dir().join(format!("analyze-movie-{}", std::process::id()));
            std::fs::create_dir_all(&scratch)?;
            for (n, &k) in frames.iter().enumerate() {
                let png = scratch.join(format!("frame-{n:05}.png"));
                each(k, &mut |f, pic| {
                    let root = BitMapBackend::new(&png, size).into_drawing_area();
                    paint(root, rec, f, pic, &title(f))
                })?;
            }
            let partial = path.with_extension("partial.mp4");
            let out = std::process::Command::new(ffmpeg)
                .args(["-y", "-loglevel", "error", "-framerate", &format!("{fps}"), "-i"])
                .arg(scratch.join("frame-%05d.png"))
                // yuv420p needs even sides.
                .args(["-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2", "-pix_fmt", "yuv420p"])
                .arg(&partial)
                .output()?;
            std::fs::remove_dir_all(&scratch).ok();
            anyhow::ensure!(
                out.status.success(),
                "{}: ffmpeg failed: {}",
                path.display(),
                String::from_utf8_lossy(&out.stderr)
            );
            schemas::rename_into_place(&partial, path)?;
        }
        other => anyhow::bail!("{}: movie type {other:?} unknown: use .gif or .mp4", path.display()),
    }
    Ok(())
}

/// The first `name` on the PATH.
fn which(name: &str) -> Option<std::path::PathBuf> {
    std::env::var_os("PATH").and_then(|paths| {
        std::env::split_paths(&paths)
            .map(|dir| dir.join(name))
            .find(|p| p.is_file())
    })
}

/// What one picture draws, and where.
struct Picture<'a> {
    colours: &'a [RGBColor],
    key: Key,
    chains: Option<&'a Chains>,
    lines: &'a [Polyline],
    span: f64,
    scale: f64,
    tall: u32,
}

fn paint<DB: DrawingBackend>(
    root: DrawingArea<DB, plotters::coord::Shift>,
    rec: &Recording,
    f: &schemas::Frame,
    pic: &Picture,
    title: &str,
) -> anyhow::Result<()>
where
    DB::ErrorType: 'static,
{
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| anyhow::anyhow!("{e}");
    root.fill(&WHITE).map_err(err)?;
    let (span, scale) = (pic.span, pic.scale);
    let floor = pic.tall as i32 - 20;
    let px = |x: f64, y: f64| (((x + span) * scale) as i32, floor - (y * scale) as i32);
    root.draw(&PathElement::new(
        vec![(0, floor), (root.dim_in_pixel().0 as i32, floor)],
        BLACK,
    ))
    .map_err(err)?;
    let st = &rec.statics;
    // Under force chains the discs are paler, so that the chains stand out.
    let fade = if pic.chains.is_some() { 0.55 } else { 1.0 };
    for (i, p) in f.disc_position.chunks_exact(2).enumerate() {
        let c = pic.colours[i].mix(fade);
        let r = (st.radius[i] * scale).max(1.0) as i32;
        root.draw(&Circle::new(px(p[0], p[1]), r, c.filled())).map_err(err)?;
        root.draw(&Circle::new(px(p[0], p[1]), r, BLACK.mix(0.4 * fade)))
            .map_err(err)?;
    }
    let nl = st.discs_per_grain as usize;
    if nl > 1 {
        for g in 0..st.grains() {
            let pts: Vec<(i32, i32)> = (g * nl..(g + 1) * nl)
                .map(|k| px(f.disc_position[2 * k], f.disc_position[2 * k + 1]))
                .collect();
            // Faint under force chains, which are drawn in greys too.
            let axis = BLACK.mix(if pic.chains.is_some() { 0.15 } else { 1.0 });
            root.draw(&PathElement::new(pts, axis.stroke_width(2))).map_err(err)?;
        }
    }
    if let Some(chains) = pic.chains {
        let full = CHAIN_SATURATION * chains.mean.max(1e-300);
        let mut order: Vec<usize> = (0..chains.segments.len()).collect();
        // Weak chains first, so that strong ones are drawn over them.
        order.sort_by(|&a, &b| chains.segments[a].2.total_cmp(&chains.segments[b].2));
        for s in order.into_iter().map(|k| &chains.segments[k]) {
            let (w, c) = chain_style(s.2 / full, widest_chain(rec, scale));
            root.draw(&PathElement::new(
                vec![px(s.0[0], s.0[1]), px(s.1[0], s.1[1])],
                c.stroke_width(w),
            ))
            .map_err(err)?;
        }
    }
    for l in pic.lines {
        let pts: Vec<(i32, i32)> = l.iter().map(|&(x, y)| px(x, y)).collect();
        root.draw(&PathElement::new(pts, RED.stroke_width(3))).map_err(err)?;
    }
    root.draw(&Text::new(title.to_string(), (10, 10), ("sans-serif", 20)))
        .map_err(err)?;
    paint_key(&root, pic, err)?;
    root.present().map_err(err)?;
    Ok(())
}

/// The key under the picture: what the discs' colours mean, and, with
/// chains, what their widths and shades mean.
fn paint_key<DB: DrawingBackend, E: Fn(DrawingAreaErrorKind<DB::ErrorType>) -> anyhow::Error>(
    root: &DrawingArea<DB, plotters::coord::Shift>,
    pic: &Picture,
    err: E,
) -> anyhow::Result<()>
where
    DB::ErrorType: 'static,
{
    let top = pic.tall as i32 + 10;
    let font = ("sans-serif", 16);
    let text = |s: String, x: i32, y: i32| root.draw(&Text::new(s, (x, y), font));
    match pic.key {
        Key::Speed { fastest } => {
            text("speed |v|:".into(), 10, top + 12).map_err(&err)?;
            let (x0, w) = (100, 240);
            for s in 0..w {
                let c = ramp(s as f64 / (w - 1) as f64);
                root.draw(&Rectangle::new([(x0 + s, top + 8), (x0 + s + 1, top + 30)], c.filled()))
                    .map_err(&err)?;
            }
            root.draw(&Rectangle::new([(x0, top + 8), (x0 + w, top + 30)], BLACK))
                .map_err(&err)?;
            text("0".into(), x0 - 4, top + 34).map_err(&err)?;
            text(format!("{fastest:.3} L/T (fastest disc)"), x0 + w - 40, top + 34).map_err(&err)?;
        }
        Key::Grain => {
            text("colours: one per grain".into(), 10, top + 12).map_err(&err)?;
        }
        Key::Motion | Key::Sleep { .. } => {
            let names = match pic.key {
                Key::Sleep { asleep } => [format!("asleep ({asleep})"), "awake".to_string()],
                _ => ["static".to_string(), "flowing".to_string()],
            };
            for (n, (c, name)) in [STATIC, FLOWING].into_iter().zip(names).enumerate() {
                let x = 10 + 150 * n as i32;
                root.draw(&Circle::new((x + 8, top + 18), 8, c.filled()))
                    .map_err(&err)?;
                text(name, x + 22, top + 10).map_err(&err)?;
            }
        }
    }
    if let Some(chains) = pic.chains {
        let (x0, top) = if root.dim_in_pixel().0 >= WIDE_KEY {
            (470, top)
        } else {
            (10, top + 50)
        };
        text("normal force f_n:".into(), x0, top + 12).map_err(&err)?;
        for (n, times) in [1.0, 2.0, CHAIN_SATURATION].into_iter().enumerate() {
            let x = x0 + 150 + 170 * n as i32;
            let (w, c) = chain_style(times / CHAIN_SATURATION, 6.0);
            root.draw(&PathElement::new(
                vec![(x, top + 20), (x + 40, top + 20)],
                c.stroke_width(w),
            ))
            .map_err(&err)?;
            let more = if times == CHAIN_SATURATION { " and more" } else { "" };
            text(format!("{}{more}", three_digits(times * chains.mean)), x + 48, top + 12).map_err(&err)?;
        }
        text(
            "M·L/T²: the frame's mean f_n, twice and three times it".into(),
            x0 + 150,
            top + 36,
        )
        .map_err(&err)?;
    }
    Ok(())
}

/// `x` to three significant digits, for keys.
fn three_digits(x: f64) -> String {
    let digits = (2 - x.abs().max(1e-300).log10().floor() as i32).max(0) as usize;
    format!("{x:.digits$}")
}

/// The span and height that hold every disc of `frames`.
pub fn extent(rec: &Recording, frames: &[usize]) -> Result<(f64, f64), ReadError> {
    let r = &rec.statics.radius;
    let (mut span, mut height) = (rec.provenance.half_width.max(1.0), 1.0f64);
    for &k in frames {
        let f = rec.frame(k, false)?;
        for (p, r) in f.disc_position.chunks_exact(2).zip(r) {
            span = span.max(p[0].abs() + r);
            height = height.max(p[1] + r);
        }
    }
    Ok((1.02 * span, 1.05 * height))
}
