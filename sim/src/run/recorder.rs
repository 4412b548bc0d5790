//! The recorder: an [`Observer`] that turns the run into frames at the
//! scene's cadence and hands them, over a channel, to a writer thread that
//! owns the HDF5 file (no HDF5 call happens on the simulation's threads).
//! The writer flushes at a bounded interval of wall time, so a killed run
//! keeps every frame written before its last flush.
//!
//! The queue is bounded by frames and by time, and drained in batches: the
//! writer runs in the idle scheduling class, on a core the simulation leaves
//! free. When the simulation uses every core it gets almost no time, frames
//! queue up, and once [`QUEUE_BYTES`] of them wait (or the oldest has waited
//! half of `record.flush_seconds`) the simulation lends it a core: its passes
//! run on one thread ([`Alone`]) until the writer has written and flushed them
//! all. The simulation goes on at one thread's speed instead of stopping, and
//! no thread of it waits for a core the writer took. Should the queue fill
//! again while a core is lent, the simulation waits.
//! A frame reaches the disk within `record.flush_seconds` either way.

use crate::model::contact::RollingModel;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::mpsc::{Receiver, RecvTimeoutError, Sender, SyncSender, channel, sync_channel};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use schemas::{Frame, Provenance, RunSummary, StaticData, Status, WallInfo, WriteError, WriteOptions, Writer};

use crate::engine::numbering::by_id;
use crate::engine::snapshot::{ContactInputs, ContactModel, complete_frame, fill_frame, fill_frame_deferred, frame_of};
use crate::engine::world::World;
use crate::par::Alone;
use crate::run::column::{Column, Observer, Phase, PhaseOutcome, top};
use crate::run::scene::{PhaseRecord, PhaseSettings, RecordSettings};

/// Frames that may wait for the writer, in bytes of frame data, before the
/// simulation waits for it to write them all (2 to [`QUEUE_FRAMES`] frames).
const QUEUE_BYTES: usize = 64 << 20;

/// At most this many frames wait for the writer.
const QUEUE_FRAMES: usize = 256;

/// A frame on its way to the writer: with `inputs`, its contact records are
/// still to be computed from them (on the writer's thread, see
/// [`complete_frame`]).
#[derive(Default)]
struct FrameJob {
    frame: Frame,
    inputs: Option<ContactInputs>,
}

enum Message {
    Frame(Box<FrameJob>),
    Checkpoint(&'static str, Box<Frame>),
    /// The preparation lasted this long: move earlier frames' time origin.
    WallsRemoved(f64),
    Summary(RunSummary),
    /// Reply once everything sent before is written and flushed.
    Sync(SyncSender<()>),
    /// Clear the [`Alone`] request once everything sent before is written
    /// and flushed.
    Lend,
    Finish(Status),
}

/// The static data of a world, as recorded (in id order).
pub fn static_data(world: &World) -> StaticData {
    let d = &world.discs;
    let g = &world.grains;
    let ids = world.numbering();
    let by_disc = |v: &[f64]| {
        let mut out = Vec::new();
        by_id(&ids.disc_id, v, &mut out);
        out
    };
    let by_grain = |v: &[f64]| {
        let mut out = Vec::new();
        by_id(&ids.grain_id, v, &mut out);
        out
    };
    let grain_ids: Vec<u32> = d.grain.iter().map(|&k| ids.grain_id[k as usize]).collect();
    let mut grain = Vec::new();
    by_id(&ids.disc_id, &grain_ids, &mut grain);
    StaticData {
        discs_per_grain: (d.len() / g.len().max(1)) as u32,
        radius: by_disc(&d.radius),
        disc_mass: by_disc(&d.mass),
        grain,
        body_offset: by_disc(&d.offset),
        grain_mass: by_grain(&g.mass),
        grain_inertia: by_grain(&g.inertia),
        walls: world
            .walls
            .iter()
            .map(|w| WallInfo {
                name: w.name.to_string(),
                normal: w.normal,
                offset: w.offset,
            })
            .collect(),
    }
}

/// The provenance of a column run.
pub fn provenance(column: &Column, prepared_from: Option<String>) -> Provenance {
    let s = &column.scene;
    Provenance {
        scene_toml: s.to_toml(),
        scene_name: s.name.clone(),
        seed: s.seed,
        program: "sim".into(),
        program_version: env!("CARGO_PKG_VERSION").into(),
        created: schemas::now_rfc3339(),
        law: s.contact.law.name().into(),
        half_width: s.column.half_width,
        dt: column.world.settings().dt,
        placement_height: column.placement_height,
        prepared_from,
        origin: crate::run::origin::of_this_run(column.world.settings().threads),
    }
}

/// Records a run into one HDF5 file.
pub struct Recorder {
    path: PathBuf,
    sender: Option<Sender<Message>>,
    /// Frames the writer has written, sent back to be filled again (no
    /// allocation per frame on the simulation's thread).
    spare: Receiver<Box<FrameJob>>,
    /// Frames sent and not yet written (the writer counts them down).
    queued: Arc<AtomicUsize>,
    /// When the oldest frame sent since the last hand-over was sent.
    queued_since: Option<Instant>,
    /// How many frames may wait (set from the first frame's size).
    queue_frames: usize,
    /// How long the oldest frame may wait before a hand-over: half of
    /// `record.flush_seconds`, so that it is on disk within the whole.
    hand_over_after: Duration,
    thread: Option<JoinHandle<Result<(), WriteError>>>,
    settings: RecordSettings,
    phase: Phase,
    record: PhaseRecord,
    /// Phase time of the next frame.
    next: f64,
    last_step: Option<u64>,
    /// The time origin is at wall removal (always, once the collapse runs).
    origin_at_removal: bool,
    /// R0 of the column (length), for a = H0/R0 in the summary.
    half_width: f64,
    stop: Arc<AtomicBool>,
    failed: Arc<AtomicBool>,
    /// Set while the writer catches up: the simulation runs on one thread
    /// and leaves it the other cores.
    alone: Alone,
}

impl Recorder {
    /// Creates the file and starts the writer thread. `stop` is the flag
    /// signals set; the run stops at the next step once it is set.
    pub fn start(
        path: &Path,
        column: &Column,
        prepared_from: Option<String>,
        stop: Arc<AtomicBool>,
    ) -> Result<Recorder, WriteError> {
        let settings = column.scene.record.clone();
        let statics = static_data(&column.world);
        let provenance = provenance(column, prepared_from);
        let opts = WriteOptions {
            compression: settings.compression,
            compress_floats: settings.compress_floats,
            rolling_torque: column.world.settings().contact.rolling.on(),
            rolling_spring: column.world.settings().contact.rolling.model == RollingModel::Epsd,
            ..WriteOptions::default()
        };
        let (sender, receiver) = channel::<Message>();
        let (spare_tx, spare) = sync_channel::<Box<FrameJob>>(QUEUE_FRAMES);
        let model = ContactModel::of(&column.world);
        let queued = Arc::new(AtomicUsize::new(0));
        let thread_queued = queued.clone();
        let (ready_tx, ready_rx) = sync_channel::<Result<(), WriteError>>(1);
        let failed = Arc::new(AtomicBool::new(false));
        let flush = Duration::from_secs_f64(settings.flush_seconds);
        let alone = column.world.alone();
        let thread_alone = alone.clone();
        let thread_path = path.to_path_buf();
        let thread_failed = failed.clone();
        let thread = std::thread::Builder::new()
            .name("recorder".into())
            .spawn(move || {
                match Writer::create(&thread_path, &statics, &provenance, opts) {
                    Ok(w) => {
                        // Created at normal priority (the run waits for it); the
                        // frames are written in the idle class.
                        lower_priority();
                        let _ = ready_tx.send(Ok(()));
                        let r = write_loop(
                            w,
                            &model,
                            receiver,
                            (spare_tx, &thread_queued),
                            flush,
                            &thread_failed,
                            &thread_alone,
                        );
                        thread_alone.set(false);
                        r
                    }
                    Err(e) => {
                        let _ = ready_tx.send(Err(e));
                        Ok(())
                    }
                }
            })
            .map_err(|e| WriteError {
                path: path.display().to_string(),
                message: format!("cannot start the writer thread: {e}"),
            })?;
        let ready = ready_rx.recv().unwrap_or_else(|_| {
            Err(WriteError {
                path: path.display().to_string(),
                message: "the writer thread ended before creating the file".into(),
            })
        });
        if let Err(e) = ready {
            let _ = thread.join();
            return Err(e);
        }
        Ok(Recorder {
            path: path.to_path_buf(),
            sender: Some(sender),
            spare,
            queued,
            queued_since: None,
            queue_frames: 0,
            hand_over_after: flush / 2,
            thread: Some(thread),
            record: settings.phase(false),
            settings,
            phase: Phase::Preparation,
            next: 0.0,
            last_step: None,
            origin_at_removal: false,
            half_width: column.scene.column.half_width,
            stop,
            failed,
            alone,
        })
    }

    pub fn path(&self) -> &Path {
        &self.path
    }

    fn send(&mut self, m: Message) {
        let gone = match &self.sender {
            Some(s) => s.send(m).is_err(),
            None => true,
        };
        if gone {
            self.failed.store(true, Ordering::Relaxed);
        }
    }

    fn send_frame(&mut self, t: f64, world: &World) {
        let phase = match self.phase {
            Phase::Preparation => schemas::Phase::Preparation,
            Phase::Collapse => schemas::Phase::Collapse,
        };
        let mut job = self.spare.try_recv().unwrap_or_default();
        if self.record.contacts {
            // The contact records are built on the writer's thread.
            let inputs = job.inputs.get_or_insert_with(ContactInputs::default);
            fill_frame_deferred(world, phase as u8, t, &mut job.frame, inputs);
        } else {
            fill_frame(world, phase as u8, t, false, &mut job.frame);
            job.inputs = None;
        }
        self.last_step = Some(world.steps);
        if self.queue_frames == 0 {
            let bytes = frame_bytes(&job.frame) + job.inputs.as_ref().map_or(0, |i| i.bytes());
            self.queue_frames = (QUEUE_BYTES / bytes.max(1)).clamp(2, QUEUE_FRAMES);
        }
        self.queued.fetch_add(1, Ordering::SeqCst);
        self.send(Message::Frame(job));
        self.queued_since.get_or_insert_with(Instant::now);
        if self.queued.load(Ordering::SeqCst) >= self.queue_frames {
            self.hand_over();
        }
    }

    /// Lets the writer catch up with every frame sent (nothing to do when
    /// it has kept up: it flushes on its own): the simulation goes on, on
    /// one thread ([`Alone`]), until the writer has written and flushed
    /// them, so that the writer has a core of its own and no thread of the
    /// simulation waits for one it took. When the writer has not caught up
    /// with the last such request yet, the simulation waits for it.
    fn hand_over(&mut self) {
        self.queued_since = None;
        if self.queued.load(Ordering::SeqCst) == 0 {
            return;
        }
        if !self.alone.is_set() {
            self.alone.set(true);
            self.send(Message::Lend);
            return;
        }
        // A reply channel of its own: should the writer end without
        // replying, the reply's sender is gone and the wait ends.
        let (reply, replied) = sync_channel(1);
        self.send(Message::Sync(reply));
        if replied.recv().is_err() {
            self.failed.store(true, Ordering::Relaxed);
        }
    }

    /// Writes the summary, the final state (unless already written) and the
    /// status, then waits for the writer to close the file.
    pub fn finish(mut self, status: Status, world: &World, summary: RunSummary) -> Result<(), WriteError> {
        if self.last_step != Some(world.steps) {
            // The world's clock is the phase time (reset at wall removal).
            self.send_frame(world.time, world);
        }
        self.send(Message::Summary(summary));
        self.send(Message::Finish(status));
        self.sender = None;
        match self.thread.take().map(|t| t.join()) {
            Some(Ok(r)) => r,
            _ => Err(WriteError {
                path: self.path.display().to_string(),
                message: "the writer thread panicked".into(),
            }),
        }
    }
}

impl Observer for Recorder {
    fn phase_started(&mut self, phase: Phase, _settings: &PhaseSettings, world: &World) {
        self.phase = phase;
        // The phases may record different things: the queue is sized anew.
        self.queue_frames = 0;
        self.record = self.settings.phase(phase == Phase::Collapse);
        if phase == Phase::Collapse && !self.origin_at_removal {
            // Started from a recorded preparation: no frame to move.
            self.send(Message::WallsRemoved(0.0));
            self.origin_at_removal = true;
        }
        self.send_frame(0.0, world);
        self.next = self.record.interval;
    }

    fn stepped(&mut self, _phase: Phase, t: f64, world: &World) {
        if self
            .queued_since
            .is_some_and(|since| since.elapsed() >= self.hand_over_after)
        {
            self.hand_over();
        }
        let interval = self.record.interval;
        // Half a step of slack, so that frames fall on the step nearest their time.
        if interval > 0.0 && t + 0.5 * world.settings().dt >= self.next {
            self.send_frame(t, world);
            while self.next <= t + 0.5 * world.settings().dt {
                self.next += interval;
            }
        }
    }

    fn phase_ended(&mut self, phase: Phase, outcome: &PhaseOutcome, world: &World) {
        if self.last_step != Some(world.steps) {
            self.send_frame(outcome.duration, world);
        }
        if phase == Phase::Preparation {
            let mut prepared = frame_of(world, schemas::Phase::Preparation as u8, 0.0, true);
            prepared.time = 0.0;
            self.send(Message::Checkpoint("prepared", Box::new(prepared)));
            self.send(Message::WallsRemoved(outcome.duration));
            self.origin_at_removal = true;
            let h0 = top(world);
            self.send(Message::Summary(RunSummary {
                initial_height: Some(h0),
                aspect_ratio: Some(h0 / self.half_width),
                preparation_stop: Some(outcome.reason.describe().into()),
                ..RunSummary::default()
            }));
        }
    }

    fn should_stop(&self) -> bool {
        self.stop.load(Ordering::Relaxed) || self.failed.load(Ordering::Relaxed)
    }
}

impl Drop for Recorder {
    fn drop(&mut self) {
        // Dropped without finish (a panic on the simulation side): close the file as failed.
        if let Some(s) = self.sender.take() {
            let _ = s.send(Message::Finish(Status::Failed(
                "the run ended without closing the recording".into(),
            )));
        }
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

/// Puts the calling (writer) thread in the idle scheduling class: it runs on
/// cores the simulation leaves free instead of preempting a worker, which
/// would stall every fork-join step of the force loop. Should the writer fall
/// behind, the hand-over lends it a core (see [`Recorder::hand_over`]).
fn lower_priority() {
    #[cfg(target_os = "linux")]
    // SAFETY: sched_setscheduler with pid 0 changes the calling thread only;
    // the parameter struct is valid for the call.
    unsafe {
        let param = libc::sched_param { sched_priority: 0 };
        let _ = libc::sched_setscheduler(0, libc::SCHED_IDLE, &param);
    }
}

/// Bytes of data in a frame.
fn frame_bytes(f: &Frame) -> usize {
    let per_disc = f.disc_position.len() + f.disc_velocity.len();
    let per_grain = f.grain_position.len()
        + f.grain_velocity.len()
        + f.grain_orientation.len()
        + f.grain_angular_velocity.len()
        + f.grain_force.len()
        + f.grain_torque.len();
    // A contact row: two indices, four values, a flag.
    let contacts = f.contacts.as_ref().map_or(0, |c| c.len()) + f.wall_contacts.as_ref().map_or(0, |c| c.len());
    8 * (per_disc + per_grain) + 41 * contacts
}

/// The writer thread: writes what arrives (frames go back through `spare`
/// once written, and are counted off `queued`; a frame's contact records
/// are computed here first, with `model`), flushes when `flush` has passed
/// since the last flush and something is unwritten, closes on Finish.
fn write_loop(
    mut w: Writer,
    model: &ContactModel,
    receiver: Receiver<Message>,
    (spare, queued): (SyncSender<Box<FrameJob>>, &AtomicUsize),
    flush: Duration,
    failed: &AtomicBool,
    alone: &Alone,
) -> Result<(), WriteError> {
    let mut last_flush = Instant::now();
    let mut dirty = false;
    let mut error: Option<WriteError> = None;
    let status = loop {
        let message = match receiver.recv_timeout(flush) {
            Ok(m) => Some(m),
            Err(RecvTimeoutError::Timeout) => None,
            Err(RecvTimeoutError::Disconnected) => {
                break Status::Failed("the run ended without closing the recording".into());
            }
        };
        let mut ack = None;
        let mut lend = false;
        if let Some(m) = message {
            let result = match m {
                Message::Finish(status) => break status,
                Message::Sync(reply) => {
                    ack = Some(reply);
                    Ok(())
                }
                Message::Lend => {
                    lend = true;
                    Ok(())
                }
                Message::Frame(mut job) => {
                    let written = if error.is_some() {
                        Ok(())
                    } else {
                        if let Some(inputs) = &job.inputs {
                            complete_frame(model, inputs, &mut job.frame);
                        }
                        w.append(&job.frame)
                    };
                    queued.fetch_sub(1, Ordering::SeqCst);
                    let _ = spare.try_send(job);
                    written
                }
                _ if error.is_some() => Ok(()),
                Message::Checkpoint(name, f) => w.write_checkpoint(name, &f),
                Message::WallsRemoved(d) => w.set_origin_at_wall_removal(d),
                Message::Summary(s) => w.write_summary(&s),
            };
            dirty |= ack.is_none() && !lend;
            if let Err(e) = result {
                failed.store(true, Ordering::Relaxed);
                error.get_or_insert(e);
            }
        }
        if dirty && error.is_none() && (ack.is_some() || lend || last_flush.elapsed() >= flush) {
            if let Err(e) = w.flush() {
                failed.store(true, Ordering::Relaxed);
                error.get_or_insert(e);
            }
            last_flush = Instant::now();
            dirty = false;
        }
        // A hand-over is answered once what came before it is written and
        // flushed.
        if let Some(reply) = ack {
            let _ = reply.send(());
        }
        if lend {
            alone.set(false);
        }
    };
    let status = match &error {
        Some(e) => Status::Failed(format!("recording: {e}")),
        None => status,
    };
    let closed = w.finish(&status);
    match error {
        Some(e) => Err(e),
        None => closed,
    }
}
