//! [`Simulation`]: the one type every front end (CLI, C ABI, FMU, Python, trace) drives.
//!
//! A lattice step follows §2.4 of the paper, as named stages timed by [`Counters`]:
//!
//! 1. **move**: particle velocities interpolated (2.6) with the scene's `ib_kernel`
//!    (trilinear by default), positions by (2.5) —
//!    of `u + F` by default, the momentum the scheme actually streams (see
//!    [`CouplingVelocity`]), or of `u` alone as in the paper;
//! 2. **fluid**: φ (if needed) and the flow, Eqs. (2.10)–(2.21), with the node forces F(x, t);
//! 3. **forces**: membrane forces F_j(t+Δt) (2.1)–(2.4), spread to the nodes (2.7)–(2.9);
//! 4. **measure**: D_xz, inclination, centroid, A/A0, V/V0, and the watchdog.
//!
//! Scene time t* is the paper's (tΓ in shear, tū/D in the pipe). [`Simulation::advance`]
//! runs whole lattice steps up to the requested time and carries the remainder, so repeated
//! calls never drift. The fluid runs in the scene's `precision` (f64 or f32, a
//! [`FluidState`]); the membrane, the coupling and the observables are f64 either way. A blow-up stops the run with an [`ErrorKind::Unstable`] error, keeps the
//! last good observables, and every later step returns the same error.

use crate::config::{BodySpec, InteriorMarker, Scene, SceneConfig, SceneKind, ShapeKind};
use crate::coupling;
use crate::error::{Error, ErrorKind, Result, short, try_filled, try_with_capacity};
use crate::fluid::{FluidParams, FluidState, NodeForce, StepReport, Values, with_fluid};
use crate::limits::MAX_STEPS_PER_CALL;
use crate::membrane::{Membrane, Mesh, Moduli, Shape, WatchLimits, measure};
use crate::watchdog;
use nalgebra::Vector3;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

/// Stops a running [`Simulation::advance`], `advance_to` or `run_steps` call of its simulation
/// from any thread: the call returns an [`ErrorKind::Cancelled`] error before its next
/// lattice step, with the steps done so far kept and the time set to match them. A cancel
/// while no call runs has no effect: each call starts uncancelled.
#[derive(Clone, Debug, Default)]
pub struct CancelHandle(Arc<AtomicBool>);

impl CancelHandle {
    /// Asks the running call to stop at its next step boundary.
    pub fn cancel(&self) {
        self.0.store(true, Ordering::Relaxed);
    }

    fn is_cancelled(&self) -> bool {
        self.0.load(Ordering::Relaxed)
    }

    fn reset(&self) {
        self.0.store(false, Ordering::Relaxed);
    }
}

/// Least wall-clock time between two calls of the `poll` of [`Simulation::advance_polling`].
pub const POLL_INTERVAL: Duration = Duration::from_millis(20);

/// What a front end reads after each step.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Observables {
    /// Scene time t* (the sum of the spans requested by [`Simulation::advance`]).
    pub time: f64,
    /// Lattice steps since the drive started.
    pub steps: u64,
    /// Taylor parameter D_xz (0 without a body).
    pub d_xz: f64,
    /// Inclination of the major axis to x in the x–z plane, radians.
    pub inclination: f64,
    /// Centroid as fractions of the domain, `x/L_x, y/L_y, z/L_z` (unwrapped on periodic axes).
    pub centroid: [f64; 3],
    /// A/A0.
    pub area: f64,
    /// V/V0.
    pub volume: f64,
    /// Largest |u| over the fluid nodes.
    pub max_velocity: f64,
    /// Position of the marker particle (lattice coordinates).
    pub marker: [f64; 3],
    /// Total φ over the fluid, when computed (else NaN).
    pub phi_total: f64,
    /// Volume put back by the volume correction since the start, over V0: the leak of the
    /// coupling that it cancelled (0 when the correction is off or there is no body).
    pub volume_added: f64,
}

/// What a front end reads of one body after each step: the per-body part of
/// [`Observables`] (which carries body 0's values), listed for front ends by
/// [`crate::interface::BODY_OUTPUTS`].
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct BodyObservables {
    /// Taylor parameter D_xz = (L − B)/(L + B) in the x–z plane.
    pub d_xz: f64,
    /// Inclination of the major axis to x in the x–z plane, radians.
    pub inclination: f64,
    /// Centroid as fractions of the domain (unwrapped on periodic axes).
    pub centroid: [f64; 3],
    /// A/A0.
    pub area: f64,
    /// V/V0.
    pub volume: f64,
    /// Volume put back by the volume correction since the start, over V0.
    pub volume_added: f64,
}

/// Wall-clock time spent in each stage of the step.
#[derive(Clone, Copy, Debug, Default)]
pub struct Counters {
    /// Stage 1: interpolation and particle motion.
    pub moving: Duration,
    /// Stage 2: the fluid.
    pub fluid: Duration,
    /// Stage 3: membrane forces and spreading.
    pub forces: Duration,
    /// Stage 4: measurements and watchdog.
    pub measuring: Duration,
    /// Lattice steps counted.
    pub steps: u64,
    /// The part of `moving` that interpolates the velocity (and F) to the particles.
    pub interpolation: Duration,
    /// The part of `forces` spent on contact: loading the meshes, binning, pair and wall forces.
    pub contact: Duration,
    /// The part of `forces` spent on the membrane forces, Eq. (2.4).
    pub membrane: Duration,
    /// The part of `forces` that spreads them to the nodes and sums the force density (and,
    /// when the membranes mark fluid B, marks it).
    pub spreading: Duration,
}

/// Something that records a run (the MCAP trace writer): told of every input change and of
/// the end of every [`Simulation::advance`] call. An error from it is returned by the call
/// that triggered it; the simulation's state is unaffected.
pub trait Recorder: Send {
    /// The inputs changed (they are already applied to `sim`).
    fn inputs_changed(&mut self, sim: &Simulation) -> Result<()>;
    /// `sim` finished an `advance` (a communication step) or `run_steps` call.
    fn advanced(&mut self, sim: &Simulation) -> Result<()>;
    /// Flush and close; called once, by [`Simulation::set_recorder`] or on drop.
    fn finish(&mut self) -> Result<()>;
}

/// One body's membrane, its per-step scratch and its observables.
#[derive(Clone, Debug)]
struct Body {
    membrane: Membrane,
    velocities: Vec<Vector3<f64>>,
    /// F_j of each vertex: the membrane's (Eq. 2.4) plus contact.
    forces: Vec<Vector3<f64>>,
    /// The mesh watchdog's scratch: one unit normal per triangle.
    normals: Vec<Vector3<f64>>,
    /// The spread force density F interpolated to each vertex, for the velocity `u + sF`
    /// (empty when s = 0).
    density_at: Vec<Vector3<f64>>,
    marker: usize,
    limits: WatchLimits,
    /// The multiple s of F in the particles' velocity `u + sF`
    /// ([`CouplingVelocity::force_share`]).
    force_share: f64,
    /// The interpolation and spreading kernel.
    kernel: coupling::IbKernel,
    /// The observables, updated when a step passes the watchdog.
    obs: BodyObservables,
    /// Reference area and volume (A0, V0).
    reference: (f64, f64),
    /// Whether V0 is restored after each move ([`Membrane::restore_volume`]).
    volume_correction: bool,
    /// The volume the correction put back in the current step, added to
    /// [`Observables::volume_added`] only when the step passes the watchdog.
    volume_restored: f64,
    /// K¹ over the pre-flight's explicit-coupling limit, quoted by the mesh watchdog so
    /// that a fault can be told apart as "too soft" (small) or "too stiff" (near 1).
    k1_fraction: f64,
}

/// The runtime inputs, as ratios of the scene's nominal drive.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Inputs {
    /// Wall speed over the nominal u_w (1 = nominal, 0 = off, < 0 reversed).
    pub wall_velocity: f64,
    /// Pressure drop over the nominal Δp.
    pub pressure_drop: f64,
}

/// A rayon pool owned by one simulation whose threads are joined when it is dropped, so no
/// worker outlives the instance (a host may unload the library right after).
struct Workers {
    pool: Option<rayon::ThreadPool>,
    handles: std::sync::Arc<std::sync::Mutex<Vec<std::thread::JoinHandle<()>>>>,
}

impl Workers {
    fn new(threads: usize) -> Result<Self> {
        let handles = std::sync::Arc::new(std::sync::Mutex::new(Vec::new()));
        let sink = handles.clone();
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .spawn_handler(move |t| {
                let h = std::thread::Builder::new().name(format!("capsule-lbm-{}", t.index())).spawn(|| t.run())?;
                sink.lock().expect("worker list").push(h);
                Ok(())
            })
            .build()
            .map_err(|e| Error::new(ErrorKind::Internal, format!("thread pool: {e}")))?;
        Ok(Workers { pool: Some(pool), handles })
    }

    fn install<T: Send>(&self, f: impl FnOnce() -> T + Send) -> T {
        self.pool.as_ref().expect("pool lives until drop").install(f)
    }
}

impl Drop for Workers {
    fn drop(&mut self) {
        drop(self.pool.take());
        let handles = std::mem::take(&mut *self.handles.lock().unwrap_or_else(|e| e.into_inner()));
        for h in handles {
            let _ = h.join();
        }
    }
}

/// The simulation: scene, fluid, bodies, inputs, clock and watchdog state.
pub struct Simulation {
    scene: Scene,
    fluid: FluidState,
    bodies: Vec<Body>,
    /// The shares ω(Ψ)F of every body's vertex forces, body by body (Eqs. 2.7–2.8).
    node_forces: Vec<NodeForce>,
    /// The spread force density F(x) as a field, for the streamed velocity.
    force_density: Option<coupling::ForceDensity>,
    /// The contact's scratch, when the scene has contact.
    contact: Option<crate::contact::ContactCells>,
    /// The deepest crossing of two membranes found by the last force evaluation.
    crossing: Option<crate::contact::Crossing>,
    /// Each body's fluid-B marker, when the membranes mark it (η ≠ 1).
    interiors: Vec<crate::interior::Interior>,
    inputs: Inputs,
    /// Body 0's observables and the fluid's.
    obs: Observables,
    fault: Option<Error>,
    counters: Counters,
    recorder: Option<Box<dyn Recorder>>,
    workers: Workers,
    cancel: CancelHandle,
}

impl Drop for Simulation {
    fn drop(&mut self) {
        if let Some(mut r) = self.recorder.take() {
            let _ = r.finish();
        }
    }
}

/// Version of the snapshot format written by [`Simulation::snapshot`] (its layout: see
/// [`SNAPSHOT_MAGIC`]); `CHANGELOG.md` records what each version changed.
pub const SNAPSHOT_VERSION: u32 = 5;

/// The first bytes of a snapshot. Then, little-endian: the version (u32), the payload's
/// length in bytes (u64) and its CRC-32 (IEEE, u32); then the payload, the state in
/// postcard (the scene JSON, inputs, observables, fields, membrane and fault).
pub const SNAPSHOT_MAGIC: [u8; 8] = *b"CAPSLBM\x01";

/// Bytes of the header before the payload.
const SNAPSHOT_HEADER: usize = 8 + 4 + 8 + 4;

/// Everything needed to continue a run bit for bit.
#[derive(Serialize, Deserialize)]
struct Snapshot {
    /// The scene file as JSON (postcard is not self-describing, and the config skips its
    /// unset keys when serialised).
    config: String,
    inputs: Inputs,
    obs: Observables,
    /// The flow field in the scene's precision (the tag must match the scene's `precision`).
    flow: Values,
    phi: Option<Values>,
    /// Each body's vertex positions and observables.
    bodies: Vec<(Vec<[f64; 3]>, BodyObservables)>,
    node_forces: Vec<([usize; 3], [f64; 3])>,
    fault: Option<String>,
}

impl Simulation {
    /// A simulation of `json` (None = the embedded default scene; see [`SceneConfig::from_json`]).
    pub fn from_json(json: Option<&str>) -> Result<Self> {
        Self::new(Scene::resolve(SceneConfig::from_json(json)?)?)
    }

    /// A simulation of a resolved scene: builds the body, equilibrates at rest for the
    /// scene's `equilibration_steps`, then starts the drive at t* = 0.
    pub fn new(scene: Scene) -> Result<Self> {
        let mut sim = Self::build(scene)?;
        sim.equilibrate()?;
        Ok(sim)
    }

    fn build(scene: Scene) -> Result<Self> {
        let workers = Workers::new(scene.threads)?;
        let mut bodies = try_with_capacity(scene.bodies.len(), "the bodies")?;
        for spec in &scene.bodies {
            bodies.push(make_body(spec, scene.nu)?);
        }
        let shares: usize = bodies.iter().map(Body::node_share_count).sum();
        let node_forces = try_filled(shares, NodeForce { node: [0; 3], force: [0.0; 3] }, "the node forces")?;
        let force_density = match bodies.iter().any(|b| b.force_share != 0.0) {
            true => Some(coupling::ForceDensity::new(&scene.grid)?),
            false => None,
        };
        let contact = match scene.contact {
            Some(c) => {
                let counts: Vec<usize> = bodies.iter().map(|b| b.membrane.mesh.positions.len()).collect();
                Some(crate::contact::ContactCells::new(c, &scene.grid, &counts)?)
            }
            None => None,
        };
        let phi0 = initial_phase(&scene, &bodies);
        let params = FluidParams {
            viscosity_ratio: if scene.fluid_b().is_some() { scene.viscosity_ratio } else { 1.0 },
            phase_field: scene.phase_field,
            viscosity_from_phi: scene.interior_marker == InteriorMarker::PhaseField,
            ..FluidParams::with_viscosity(scene.nu)
        };
        let mut fluid = FluidState::new(scene.precision, scene.grid.clone(), params, phi0, scene.threads)?;
        let u0 = scene.initial_velocity;
        if u0 != [0.0; 3] {
            fluid.set_velocity(|_| u0);
        }
        let interiors = match scene.fluid_b() {
            Some(InteriorMarker::Membrane) => vec![Default::default(); bodies.len()],
            _ => Vec::new(),
        };
        let mut sim = Simulation {
            scene,
            fluid,
            bodies,
            node_forces,
            force_density,
            contact,
            crossing: None,
            interiors,
            inputs: Inputs { wall_velocity: 0.0, pressure_drop: 0.0 },
            obs: Observables::default(),
            fault: None,
            counters: Counters::default(),
            recorder: None,
            workers,
            cancel: CancelHandle::default(),
        };
        sim.spread_forces();
        sim.measure(None);
        Ok(sim)
    }

    /// Rest steps (drive off), then the nominal drive.
    fn equilibrate(&mut self) -> Result<()> {
        self.apply_inputs();
        for _ in 0..self.scene.equilibration_steps {
            self.lattice_step()?;
        }
        self.obs.steps = 0;
        self.obs.time = 0.0;
        let nominal = match self.scene.kind {
            SceneKind::Shear => Inputs { wall_velocity: 1.0, pressure_drop: 0.0 },
            _ => Inputs { wall_velocity: 0.0, pressure_drop: 1.0 },
        };
        self.inputs = nominal;
        self.apply_inputs();
        self.measure(None);
        Ok(())
    }

    /// The resolved scene.
    pub fn scene(&self) -> &Scene {
        &self.scene
    }

    /// The current inputs.
    pub fn inputs(&self) -> Inputs {
        self.inputs
    }

    /// The latest observables (those of the last good step).
    pub fn observables(&self) -> &Observables {
        &self.obs
    }

    /// Time spent per stage so far.
    pub fn counters(&self) -> &Counters {
        &self.counters
    }

    /// The error that stopped the run, if any.
    pub fn fault(&self) -> Option<&Error> {
        self.fault.as_ref()
    }

    /// The fluid (read-only), in the scene's precision.
    pub fn fluid(&self) -> &FluidState {
        &self.fluid
    }

    /// Sets the wall speed as a ratio of the nominal u_w (shear; no effect elsewhere).
    pub fn set_wall_velocity(&mut self, ratio: f64) -> Result<()> {
        let limit = crate::config::speed_limit(self.scene.nu);
        let uw = self.scene.wall_velocity;
        if !ratio.is_finite() || (ratio * uw).abs() > limit {
            let range = if uw > 0.0 {
                format!("finite, |ratio| ≤ {} (|u_w| ≤ {})", short(limit / uw), short(limit))
            } else {
                "finite".to_string()
            };
            return Err(Error::out_of_range("wall_velocity", short(ratio), &range));
        }
        self.inputs.wall_velocity = ratio;
        self.apply_inputs();
        self.notify(|r, s| r.inputs_changed(s))
    }

    /// Sets the pressure drop as a ratio of the nominal Δp (pipe, periodic; no effect in shear).
    pub fn set_pressure_drop(&mut self, ratio: f64) -> Result<()> {
        let limit = crate::config::speed_limit(self.scene.nu);
        let peak = crate::config::DUCT_PEAK_TO_MEAN * self.scene.drive_scale;
        let max = if self.scene.kind == SceneKind::Pipe { limit / peak } else { 1e6 };
        if !ratio.is_finite() || ratio.abs() > max {
            return Err(Error::out_of_range(
                "pressure_drop",
                short(ratio),
                &format!("finite, |ratio| ≤ {}", short(max)),
            ));
        }
        self.inputs.pressure_drop = ratio;
        self.apply_inputs();
        self.notify(|r, s| r.inputs_changed(s))
    }

    fn apply_inputs(&mut self) {
        let uw = self.scene.wall_velocity * self.inputs.wall_velocity;
        let p = self.fluid.params_mut();
        p.wall_velocity = [[[0.0; 3]; 2]; 3];
        if self.scene.kind == SceneKind::Shear {
            p.wall_velocity[2] = [[-uw, 0.0, 0.0], [uw, 0.0, 0.0]];
        }
        let lx = self.scene.grid.length[0] as f64;
        p.body_force = [self.scene.pressure_drop * self.inputs.pressure_drop / lx, 0.0, 0.0];
    }

    /// Advances the scene time by `dt` (t* units), running whole lattice steps; refuses a
    /// `dt` that implies more than [`MAX_STEPS_PER_CALL`] of them.
    pub fn advance(&mut self, dt: f64) -> Result<()> {
        self.advance_polling(dt, &mut || false)
    }

    /// [`Simulation::advance`], calling `poll` between lattice steps (at most every
    /// [`POLL_INTERVAL`]); when it returns true the call stops as cancelled (see
    /// [`CancelHandle`]). Front ends pass their interrupt check (Python's signals).
    pub fn advance_polling(&mut self, dt: f64, poll: &mut dyn FnMut() -> bool) -> Result<()> {
        if !dt.is_finite() || dt < 0.0 {
            return Err(Error::out_of_range("dt", short(dt), "finite and ≥ 0"));
        }
        let t = self.obs.time + dt;
        let target = self.target_steps("dt", dt, t)?;
        self.run_to(t, target, poll)
    }

    /// The handle that cancels this simulation's running call from another thread.
    pub fn cancel_handle(&self) -> CancelHandle {
        self.cancel.clone()
    }

    /// Advances the scene time to exactly `t` (t* units): runs the lattice steps up to
    /// ⌊t · steps_per_time⌋ and carries the remainder, so repeated calls never drift. Refuses
    /// a `t` that implies more than [`MAX_STEPS_PER_CALL`] steps from now.
    pub fn advance_to(&mut self, t: f64) -> Result<()> {
        self.advance_to_polling(t, &mut || false)
    }

    /// [`Simulation::advance_to`], calling `poll` between lattice steps as
    /// [`Simulation::advance_polling`] does.
    pub fn advance_to_polling(&mut self, t: f64, poll: &mut dyn FnMut() -> bool) -> Result<()> {
        if !t.is_finite() || t < self.obs.time {
            return Err(Error::out_of_range(
                "t",
                short(t),
                &format!("finite and ≥ the current time {}", self.obs.time),
            ));
        }
        let target = self.target_steps("t", t, t)?;
        self.run_to(t, target, poll)
    }

    /// The lattice step count at scene time `t`, the target of a call whose argument `name`
    /// is `value`; an error when it is not finite or more than [`MAX_STEPS_PER_CALL`] ahead.
    fn target_steps(&self, name: &str, value: f64, t: f64) -> Result<u64> {
        let spt = self.scene.steps_per_time;
        let target = (t * spt + 1e-9).floor();
        let ahead = target - self.obs.steps as f64;
        if !(target.is_finite() && ahead <= MAX_STEPS_PER_CALL as f64) {
            return Err(Error::out_of_range(
                name,
                short(value),
                &format!(
                    "it implies {} lattice steps ({} per t*), at most {} per call",
                    short(ahead),
                    short(spt),
                    short(MAX_STEPS_PER_CALL as f64)
                ),
            ));
        }
        Ok(target as u64)
    }

    /// Runs the lattice steps up to `target` and sets the time to `t`; a cancel (the handle
    /// or `poll`) stops it at a step boundary with the time of the steps done.
    fn run_to(&mut self, t: f64, target: u64, poll: &mut dyn FnMut() -> bool) -> Result<()> {
        self.refuse_if_faulted()?;
        let done = self.steps_until(target, poll);
        if done.as_ref().is_err_and(|e| e.kind() == ErrorKind::Cancelled) {
            self.obs.time = self.obs.time.max(self.obs.steps as f64 / self.scene.steps_per_time);
            self.notify(|r, s| r.advanced(s))?;
        }
        done?;
        self.obs.time = t;
        self.notify(|r, s| r.advanced(s))
    }

    /// Lattice steps until `target`, checking the cancel handle before each and calling
    /// `poll` every [`POLL_INTERVAL`]; a cancel is an [`ErrorKind::Cancelled`] error.
    fn steps_until(&mut self, target: u64, poll: &mut dyn FnMut() -> bool) -> Result<()> {
        self.cancel.reset();
        let (first, mut polled) = (self.obs.steps, Instant::now());
        while self.obs.steps < target {
            let due = polled.elapsed() >= POLL_INTERVAL;
            if due {
                polled = Instant::now();
            }
            if self.cancel.is_cancelled() || (due && poll()) {
                self.cancel.reset();
                return Err(Error::new(
                    ErrorKind::Cancelled,
                    format!(
                        "cancelled after {} of {} lattice steps (t* = {})",
                        self.obs.steps - first,
                        target - first,
                        short(self.obs.steps as f64 / self.scene.steps_per_time)
                    ),
                ));
            }
            self.lattice_step()?;
        }
        Ok(())
    }

    /// Runs `n` lattice steps (scene time advances by `n / steps_per_time`), at most
    /// [`MAX_STEPS_PER_CALL`].
    pub fn run_steps(&mut self, n: u64) -> Result<()> {
        self.run_steps_polling(n, &mut || false)
    }

    /// [`Simulation::run_steps`] with `poll` as in [`Simulation::advance_polling`].
    pub fn run_steps_polling(&mut self, n: u64, poll: &mut dyn FnMut() -> bool) -> Result<()> {
        if n > MAX_STEPS_PER_CALL {
            let range = format!("at most {} lattice steps per call", short(MAX_STEPS_PER_CALL as f64));
            return Err(Error::out_of_range("n", n, &range));
        }
        let target = self.obs.steps + n;
        let t = target as f64 / self.scene.steps_per_time;
        self.run_to(t, target, poll)
    }

    /// Installs (or, with `None`, removes) the recorder; a previous one is finished first.
    pub fn set_recorder(&mut self, recorder: Option<Box<dyn Recorder>>) -> Result<()> {
        let old = std::mem::replace(&mut self.recorder, recorder);
        match old {
            Some(mut r) => r.finish(),
            None => Ok(()),
        }
    }

    /// Whether a recorder is installed.
    pub fn is_recording(&self) -> bool {
        self.recorder.is_some()
    }

    /// Calls `f` on the recorder, if any, with read access to the simulation.
    fn notify(&mut self, f: impl FnOnce(&mut dyn Recorder, &Simulation) -> Result<()>) -> Result<()> {
        let Some(mut r) = self.recorder.take() else { return Ok(()) };
        let result = f(r.as_mut(), self);
        self.recorder = Some(r);
        result
    }

    fn refuse_if_faulted(&self) -> Result<()> {
        match &self.fault {
            Some(e) => Err(Error::new(ErrorKind::Unstable, format!("the run has stopped: {e}"))),
            None => Ok(()),
        }
    }

    /// One lattice step, §2.4.
    fn lattice_step(&mut self) -> Result<()> {
        let t0 = Instant::now();
        self.move_particles();
        let t1 = Instant::now();
        let report = {
            let (fluid, forces) = (&mut self.fluid, &self.node_forces[..]);
            self.workers.install(|| fluid.step(forces))
        };
        let t2 = Instant::now();
        let [contact, membrane, spreading] = self.spread_forces();
        let t3 = Instant::now();
        let step = self.obs.steps + 1;
        let verdict = self.check(&report, step);
        if verdict.is_ok() {
            self.obs.steps = step;
            for b in &mut self.bodies {
                b.obs.volume_added += b.volume_restored;
            }
            self.measure(Some(&report));
        }
        let t4 = Instant::now();
        let c = &mut self.counters;
        c.moving += t1 - t0;
        c.fluid += t2 - t1;
        c.forces += t3 - t2;
        c.measuring += t4 - t3;
        c.contact += contact;
        c.membrane += membrane;
        c.spreading += spreading;
        c.steps += 1;
        verdict.inspect_err(|e| self.fault = Some(e.clone()))
    }

    /// Stage 1: u_j(t) by (2.6), r_j(t+1) = r_j(t) + u_j(t) by (2.5); then, if enabled, the
    /// volume correction (the force buffer is free here: stage 3 overwrites it). Body by
    /// body on the pool; each body's arithmetic is the same for any thread count.
    fn move_particles(&mut self) {
        let t0 = Instant::now();
        let Simulation { bodies, fluid, workers, .. } = self;
        with_fluid!(&*fluid, fluid => workers.install(|| bodies.par_iter_mut().for_each(|b| b.interpolate(fluid))));
        let t1 = Instant::now();
        workers.install(|| bodies.par_iter_mut().for_each(Body::advance));
        self.counters.interpolation += t1 - t0;
    }

    /// Stage 3: F_j by (2.4) plus contact, spread to the nodes by (2.7)–(2.9). The membrane
    /// forces and the spreading run body by body on the pool, each body into its own part of
    /// the node shares, so the shares, and their sum, do not depend on the thread count.
    /// Returns the time spent on contact, on the membrane forces and on the spreading.
    fn spread_forces(&mut self) -> [Duration; 3] {
        let t0 = Instant::now();
        if let Some(c) = self.contact.as_mut() {
            let bodies = &self.bodies;
            for (i, b) in bodies.iter().enumerate() {
                c.load(i, &b.membrane.mesh);
            }
            self.crossing = c.compute(|i| &bodies[i].membrane.mesh);
        }
        let t1 = Instant::now();
        let Simulation { bodies, contact, node_forces, fluid, workers, .. } = self;
        let contact = contact.as_ref();
        workers.install(|| {
            bodies.par_iter_mut().enumerate().for_each(|(i, b)| b.total_forces(contact.map(|c| c.forces(i))))
        });
        let t2 = Instant::now();
        let grid = fluid.grid();
        workers.install(|| each_body_with_shares(bodies, node_forces, &|b, shares| b.spread(grid, shares)));
        self.assign_density();
        self.paint_interiors();
        [t1 - t0, t2 - t1, t2.elapsed()]
    }

    /// Fluid B's viscosity where the membranes enclose it, for the next fluid step, when
    /// the membranes mark it (one body per worker; the marks do not depend on the count).
    fn paint_interiors(&mut self) {
        let Simulation { bodies, fluid, interiors, workers, .. } = self;
        if interiors.is_empty() {
            return;
        }
        let grid = fluid.grid();
        workers.install(|| {
            interiors.par_iter_mut().zip(bodies.par_iter()).for_each(|(m, b)| m.mark(grid, &b.membrane.mesh))
        });
        fluid.paint_interior(interiors.iter().map(|m| &m.block));
    }

    /// The force density F(x) from the node shares, and each body's F at its vertices.
    fn assign_density(&mut self) {
        let Simulation { bodies, node_forces, force_density, fluid, workers, .. } = self;
        if let Some(d) = force_density.as_mut() {
            workers.install(|| d.assign(node_forces));
            let (d, grid) = (&*d, fluid.grid());
            workers.install(|| bodies.par_iter_mut().for_each(|b| b.sample_density(grid, d)));
        }
    }

    /// `message` about body `i`, naming it when the scene has several.
    fn about_body(&self, i: usize, message: String) -> String {
        about_body(self.bodies.len(), i, message)
    }

    /// Stage 4a: the watchdog.
    fn check(&mut self, report: &StepReport, step: u64) -> Result<()> {
        watchdog::check_fluid(report, self.scene.nu, step).map_err(|e| {
            let at = Vector3::from(report.max_speed_at.map(|v| v as f64));
            let gap =
                |b: &Body| b.membrane.mesh.positions.iter().map(|r| (r - at).norm()).fold(f64::INFINITY, f64::min);
            let nearest = self.bodies.iter().enumerate().map(|(i, b)| (gap(b), i)).min_by(|a, b| a.0.total_cmp(&b.0));
            match nearest {
                Some((gap, i)) => {
                    let body = self.about_body(i, format!("{gap:.1} Δx from the membrane"));
                    Error::new(e.kind(), format!("{} ({body}; {})", e.message(), self.bodies[i].stiffness()))
                }
                None => e,
            }
        })?;
        let (bodies, grid) = (&mut self.bodies, self.fluid.grid());
        let fault = self.workers.install(|| {
            bodies.par_iter_mut().enumerate().find_map_first(|(i, b)| b.fault(grid, step).err().map(|m| (i, m)))
        });
        if let Some((i, e)) = fault {
            return Err(Error::new(e.kind(), self.about_body(i, e.message().to_string())));
        }
        match &self.crossing {
            Some(c) => Err(crate::contact::crossing_error(c, step)),
            None => Ok(()),
        }
    }

    /// Stage 4b: the observables.
    fn measure(&mut self, report: Option<&StepReport>) {
        let l = self.scene.grid.length.map(|v| v as f64);
        if let Some(r) = report {
            self.obs.max_velocity = r.max_speed;
            self.obs.phi_total = r.phi_total.unwrap_or(f64::NAN);
        } else {
            self.obs.phi_total = self.fluid.phi_total().unwrap_or(f64::NAN);
        }
        let bodies = &mut self.bodies;
        self.workers.install(|| bodies.par_iter_mut().for_each(|b| b.measure(l)));
        let Some(b) = self.bodies.first() else {
            self.obs.centroid = [0.5; 3];
            self.obs.area = 1.0;
            self.obs.volume = 1.0;
            return;
        };
        let o = &b.obs;
        (self.obs.d_xz, self.obs.inclination, self.obs.centroid) = (o.d_xz, o.inclination, o.centroid);
        (self.obs.area, self.obs.volume, self.obs.volume_added) = (o.area, o.volume, o.volume_added);
        let m = b.membrane.mesh.positions[b.marker];
        self.obs.marker = [m.x, m.y, m.z];
    }

    /// Fluid velocity at point `xyz` (lattice coordinates) by trilinear interpolation.
    pub fn sample_velocity(&self, xyz: [f64; 3]) -> Result<[f64; 3]> {
        let l = self.scene.grid.length;
        for a in 0..3 {
            if !xyz[a].is_finite() || (self.fluid.walled(a) && !(xyz[a] >= 0.0 && xyz[a] <= l[a] as f64)) {
                return Err(Error::out_of_range(
                    &format!("xyz[{a}]"),
                    short(xyz[a]),
                    &format!("finite, in [0, {}] on a walled axis", l[a]),
                ));
            }
        }
        let u =
            with_fluid!(&self.fluid, f => coupling::interpolate(f, coupling::IbKernel::Trilinear, &Vector3::from(xyz)));
        Ok([u.x, u.y, u.z])
    }

    /// Number of bodies in the scene.
    pub fn body_count(&self) -> usize {
        self.bodies.len()
    }

    /// The observables of body `body` (0-based), or `None` past [`Simulation::body_count`].
    pub fn body_observables(&self, body: usize) -> Option<BodyObservables> {
        self.bodies.get(body).map(|b| b.obs)
    }

    /// The membrane of body `body`, or `None` past [`Simulation::body_count`].
    pub fn body_membrane(&self, body: usize) -> Option<&Membrane> {
        self.bodies.get(body).map(|b| &b.membrane)
    }

    /// The force F_j on each vertex of body `body` as last spread: the membrane's (Eq. 2.4)
    /// plus contact.
    pub fn body_forces(&self, body: usize) -> Option<&[Vector3<f64>]> {
        self.bodies.get(body).map(|b| &b.forces[..])
    }

    /// Body 0's current vertex positions (empty without a body).
    pub fn vertices(&self) -> &[Vector3<f64>] {
        self.bodies.first().map_or(&[], |b| &b.membrane.mesh.positions)
    }

    /// Body 0's triangles (empty without a body).
    pub fn triangles(&self) -> &[[u32; 3]] {
        self.bodies.first().map_or(&[], |b| &b.membrane.mesh.triangles)
    }

    /// Moves every membrane particle of every body to `f(position)` (the reference states
    /// stay), then recomputes the forces. For tests and prescribed initial deformations.
    pub fn deform_membrane(&mut self, f: impl Fn(Vector3<f64>) -> Vector3<f64>) {
        for b in &mut self.bodies {
            for r in b.membrane.mesh.positions.iter_mut() {
                *r = f(*r);
            }
        }
        self.spread_forces();
        self.measure(None);
    }

    /// Real node counts `[nx, ny, nz]` of the fields returned below (walls included).
    pub fn field_shape(&self) -> [usize; 3] {
        self.fluid.grid().n
    }

    /// A copy of the velocity at every real node, C order `(x, y, z, component)`, or an
    /// out-of-memory error.
    pub fn velocity_field(&self) -> Result<Vec<f64>> {
        self.node_values("a copy of the velocity field", 3, |n, out| out.extend(self.fluid.velocity(n)))
    }

    /// A copy of the pressure p at every real node, C order `(x, y, z)`, lattice units; an
    /// out-of-memory error when the copy cannot be allocated.
    pub fn pressure_field(&self) -> Result<Vec<f64>> {
        self.node_values("a copy of the pressure field", 1, |n, out| out.push(self.fluid.pressure(n)))
    }

    /// A copy of φ at every real node, C order `(x, y, z)`, when φ is computed; an
    /// out-of-memory error when the copy cannot be allocated.
    pub fn phi_field(&self) -> Result<Option<Vec<f64>>> {
        if !self.fluid.has_phase() {
            return Ok(None);
        }
        let phi = |n, out: &mut Vec<f64>| out.push(self.fluid.phi(n).unwrap_or(f64::NAN));
        self.node_values("a copy of φ", 1, phi).map(Some)
    }

    /// The viscosity μ at every real node, C order `(x, y, z)`: μ_A outside the bodies and
    /// μ_B = η μ_A in fluid B, blended across the interface (see [`crate::fluid::series_viscosity`]).
    pub fn viscosity_field(&self) -> Result<Vec<f64>> {
        self.node_values("a copy of μ", 1, |n, out| out.push(self.fluid.viscosity(n)))
    }

    /// `per_node` values from `push(node, out)` at every real node, C order `(x, y, z)`, or an
    /// out-of-memory error naming `what`.
    fn node_values(&self, what: &str, per_node: usize, push: impl Fn([usize; 3], &mut Vec<f64>)) -> Result<Vec<f64>> {
        let [nx, ny, nz] = self.fluid.grid().n;
        let mut out = try_with_capacity(nx * ny * nz * per_node, what)?;
        for x in 0..nx {
            for y in 0..ny {
                for z in 0..nz {
                    push([x, y, z], &mut out);
                }
            }
        }
        Ok(out)
    }

    /// The plane `y = j` (real node index): velocity, C order `(x, z, component)`, and φ
    /// `(x, z)` when computed.
    pub fn slice_y(&self, j: usize) -> Result<(Vec<f64>, Option<Vec<f64>>)> {
        let [nx, ny, nz] = self.fluid.grid().n;
        if j >= ny {
            return Err(Error::out_of_range("j", j, &format!("0 ≤ j < {ny}")));
        }
        let mut u = try_with_capacity(nx * nz * 3, "a velocity slice")?;
        let mut phi = match self.fluid.has_phase() {
            true => Some(try_with_capacity(nx * nz, "a φ slice")?),
            false => None,
        };
        for x in 0..nx {
            for z in 0..nz {
                u.extend_from_slice(&self.fluid.velocity([x, j, z]));
                if let Some(p) = phi.as_mut() {
                    p.push(self.fluid.phi([x, j, z]).unwrap_or(f64::NAN));
                }
            }
        }
        Ok((u, phi))
    }

    /// Body 0's membrane, if any.
    pub fn membrane(&self) -> Option<&Membrane> {
        self.body_membrane(0)
    }

    /// Serialises the full state (versioned, no pointers) for checkpoints and FMI states.
    /// The fluid fields keep their precision, so f32 and f64 runs both continue bit for bit.
    /// Every buffer is reserved up front: an allocation that fails is an out-of-memory error.
    pub fn snapshot(&self) -> Result<Vec<u8>> {
        let (flow, phi) = self.fluid.values()?;
        let s = Snapshot {
            config: serde_json::to_string(&self.scene.config).expect("config serialises"),
            inputs: self.inputs,
            obs: self.obs,
            flow,
            phi,
            bodies: self
                .bodies
                .iter()
                .map(|b| (b.membrane.mesh.positions.iter().map(|p| [p.x, p.y, p.z]).collect(), b.obs))
                .collect(),
            node_forces: self.node_forces.iter().map(|n| (n.node, n.force)).collect(),
            fault: self.fault.as_ref().map(|e| e.message().to_string()),
        };
        let encoding = |e: postcard::Error| Error::new(ErrorKind::Internal, format!("snapshot encoding: {e}"));
        let len = postcard::experimental::serialized_size(&s).map_err(encoding)?;
        let mut out = try_with_capacity(SNAPSHOT_HEADER + len, "the snapshot")?;
        out.extend_from_slice(&SNAPSHOT_MAGIC);
        out.extend_from_slice(&SNAPSHOT_VERSION.to_le_bytes());
        out.extend_from_slice(&(len as u64).to_le_bytes());
        out.extend_from_slice(&[0; 4]); // the CRC-32, written below
        let mut out = postcard::to_extend(&s, out).map_err(encoding)?;
        let crc = crc32fast::hash(&out[SNAPSHOT_HEADER..]);
        out[SNAPSHOT_HEADER - 4..SNAPSHOT_HEADER].copy_from_slice(&crc.to_le_bytes());
        Ok(out)
    }

    /// Rebuilds a simulation from [`Simulation::snapshot`] bytes.
    pub fn restore(bytes: &[u8]) -> Result<Self> {
        let s = decode_snapshot(bytes)?;
        let mut sim = Self::build(Scene::resolve(SceneConfig::from_json(Some(&s.config))?)?)?;
        sim.load(s)?;
        Ok(sim)
    }

    /// Overwrites this simulation's state with `bytes` from a simulation of the same scene.
    /// The bytes are checked (header, version, checksum) and decoded in full before anything
    /// is replaced: on an error the simulation is exactly as it was.
    pub fn restore_into(&mut self, bytes: &[u8]) -> Result<()> {
        let s = decode_snapshot(bytes)?;
        let mut theirs = SceneConfig::from_json(Some(&s.config))?;
        theirs.threads = self.scene.config.threads; // results do not depend on the thread count
        if theirs != self.scene.config {
            return Err(Error::invalid("the state belongs to a different scene"));
        }
        self.load(s)
    }

    /// Checks every part of `s` against this simulation, then overwrites the state (nothing
    /// changes on an error).
    fn load(&mut self, s: Snapshot) -> Result<()> {
        let bad = || Error::invalid("snapshot does not match the scene's sizes");
        let (ours, theirs) = (self.fluid.precision(), s.flow.precision());
        if ours != theirs {
            return Err(Error::invalid(format!(
                "snapshot fields are {} but the scene's `precision` is {}",
                theirs.name(),
                ours.name()
            )));
        }
        let n = self.fluid.grid().n;
        let body_fits = s.bodies.len() == self.bodies.len()
            && s.bodies.iter().zip(&self.bodies).all(|((pos, _), b)| pos.len() == b.membrane.mesh.positions.len())
            && s.node_forces.len() == self.bodies.iter().map(Body::node_share_count).sum::<usize>()
            && s.node_forces.iter().all(|(node, _)| (0..3).all(|a| node[a] < n[a]));
        if !(s.inputs.wall_velocity.is_finite() && s.inputs.pressure_drop.is_finite()) {
            return Err(Error::invalid("snapshot inputs are not finite"));
        }
        // The last fallible step: it changes nothing when it fails.
        if !body_fits || !self.fluid.load_values(s.flow, s.phi) {
            return Err(bad());
        }
        for (b, (pos, obs)) in self.bodies.iter_mut().zip(s.bodies) {
            for (r, p) in b.membrane.mesh.positions.iter_mut().zip(pos) {
                *r = Vector3::from(p);
            }
            b.obs = obs;
        }
        self.node_forces.clear();
        self.node_forces.extend(s.node_forces.into_iter().map(|(node, force)| NodeForce { node, force }));
        self.crossing = None; // a saved state passed the watchdog
        self.assign_density();
        self.paint_interiors();
        self.inputs = s.inputs;
        self.apply_inputs();
        self.obs = s.obs;
        self.fault = s.fault.map(|m| Error::new(ErrorKind::Unstable, m));
        Ok(())
    }
}

/// The payload of [`Simulation::snapshot`] bytes, after checking the magic, the version,
/// the length and the CRC-32, decoded in full.
fn decode_snapshot(bytes: &[u8]) -> Result<Snapshot> {
    let not_ours = || Error::invalid("state bytes are not a capsule-lbm snapshot");
    if bytes.len() < SNAPSHOT_HEADER || bytes[..8] != SNAPSHOT_MAGIC {
        // Versions up to 3 were bare postcard, starting with their version number.
        if let Some(&v @ 1..=3) = bytes.first() {
            return Err(Error::invalid(format!(
                "snapshot version {v} is not supported (this build reads {SNAPSHOT_VERSION})"
            )));
        }
        return Err(not_ours());
    }
    let word = |at: usize, n: usize| bytes[at..at + n].iter().rev().fold(0u64, |w, &b| w << 8 | u64::from(b));
    let version = word(8, 4);
    if version != u64::from(SNAPSHOT_VERSION) {
        return Err(Error::invalid(format!(
            "snapshot version {version} is not supported (this build reads {SNAPSHOT_VERSION})"
        )));
    }
    let (len, crc) = (word(12, 8), word(20, 4) as u32);
    let payload = &bytes[SNAPSHOT_HEADER..];
    if payload.len() as u64 != len {
        return Err(Error::invalid(format!(
            "snapshot is {} bytes long but its header says {}: truncated or extended",
            bytes.len(),
            SNAPSHOT_HEADER as u64 + len.min(u64::MAX - SNAPSHOT_HEADER as u64)
        )));
    }
    let actual = crc32fast::hash(payload);
    if actual != crc {
        return Err(Error::invalid(format!(
            "snapshot checksum mismatch (CRC-32 {actual:08x}, header {crc:08x}): the state is corrupted"
        )));
    }
    let (s, rest): (Snapshot, _) =
        postcard::take_from_bytes(payload).map_err(|e| Error::invalid(format!("snapshot payload: {e}")))?;
    if !rest.is_empty() {
        return Err(not_ours());
    }
    Ok(s)
}

/// Runs `f(body, shares)` for every body on the current pool, `shares` being the body's own
/// run of [`Body::node_share_count`] entries of `all` (the bodies' runs in body order).
fn each_body_with_shares(
    bodies: &mut [Body],
    all: &mut [NodeForce],
    f: &(impl Fn(&mut Body, &mut [NodeForce]) + Sync),
) {
    match bodies {
        [] => {}
        [b] => f(b, all),
        _ => {
            let (left, right) = bodies.split_at_mut(bodies.len() / 2);
            let (mine, theirs) = all.split_at_mut(left.iter().map(Body::node_share_count).sum());
            rayon::join(|| each_body_with_shares(left, mine, f), || each_body_with_shares(right, theirs, f));
        }
    }
}

/// `message` about body `i` of `count`, naming it when there are several.
fn about_body(count: usize, i: usize, message: String) -> String {
    match count {
        1 => message,
        _ => format!("bodies[{i}]: {message}"),
    }
}

impl Body {
    /// The node shares its spreading writes: one per stencil node of each vertex.
    fn node_share_count(&self) -> usize {
        self.kernel.points() * self.membrane.mesh.positions.len()
    }

    /// The particles' velocities, Eq. (2.6): `u`, plus `s F` when the force share s ≠ 0.
    fn interpolate<R: crate::real::Real>(&mut self, fluid: &crate::fluid::Fluid<R>) {
        let kernel = self.kernel;
        for (v, r) in self.velocities.iter_mut().zip(&self.membrane.mesh.positions) {
            *v = coupling::interpolate(fluid, kernel, r);
        }
        for (v, f) in self.velocities.iter_mut().zip(&self.density_at) {
            *v += f * self.force_share;
        }
    }

    /// F interpolated to each vertex from `density` (none when s = 0): the same stencils
    /// as the spreading that produced it, read while the nodes it touched are in cache.
    fn sample_density(&mut self, grid: &crate::grid::Grid, density: &coupling::ForceDensity) {
        for (f, r) in self.density_at.iter_mut().zip(&self.membrane.mesh.positions) {
            *f = coupling::interpolate_force(grid, self.kernel, density, r);
        }
    }

    /// The mesh watchdog and the wall check of step `step` on `grid`.
    fn fault(&mut self, grid: &crate::grid::Grid, step: u64) -> Result<()> {
        self.membrane
            .check_with(&self.limits, &mut self.normals)
            .map_err(|f| Error::new(ErrorKind::Unstable, format!("step {step}: {f} ({})", self.stiffness())))?;
        watchdog::check_walls(grid, &self.membrane.mesh.positions, step)
    }

    /// The observables of the current shape, the centroid over the domain's lengths `l`.
    fn measure(&mut self, l: [f64; 3]) {
        let s: Shape = measure(&self.membrane.mesh);
        self.obs = BodyObservables {
            d_xz: s.d_xz,
            inclination: s.inclination,
            centroid: std::array::from_fn(|a| s.centroid[a] / l[a]),
            area: s.area / self.reference.0,
            volume: s.volume / self.reference.1,
            volume_added: self.obs.volume_added,
        };
    }

    /// Moves the particles by their velocities, Eq. (2.5), then restores V0 when enabled.
    fn advance(&mut self) {
        for (r, v) in self.membrane.mesh.positions.iter_mut().zip(&self.velocities) {
            *r += v;
        }
        if self.volume_correction {
            self.volume_restored = self.membrane.restore_volume(&mut self.forces);
        }
    }

    /// F_j: the membrane's (Eq. 2.4) plus `contact`, when given.
    fn total_forces(&mut self, contact: Option<&[Vector3<f64>]>) {
        self.membrane.forces(&mut self.forces);
        for (f, fc) in self.forces.iter_mut().zip(contact.unwrap_or(&[])) {
            *f += fc;
        }
    }

    /// Writes the node shares of every vertex's force, Eqs. (2.7)–(2.8), over `shares`
    /// ([`Body::node_share_count`] of them), vertex by vertex.
    fn spread(&self, grid: &crate::grid::Grid, shares: &mut [NodeForce]) {
        let per = self.kernel.points();
        for ((r, f), out) in self.membrane.mesh.positions.iter().zip(&self.forces).zip(shares.chunks_exact_mut(per)) {
            coupling::spread_into(grid, self.kernel, r, f, out);
        }
    }

    /// "K1 = … is …% of the explicit-coupling limit" (`G_s = …` for a finite-element law,
    /// "… + bending" when the membrane bends), for watchdog messages.
    fn stiffness(&self) -> String {
        let modulus = match self.membrane.law.shear_modulus() {
            None => format!("K1 = {:.3e}", self.membrane.moduli.k1),
            Some(g_s) => format!("G_s = {g_s:.3e}"),
        };
        let bending = if self.membrane.bending.is_some() { " + bending" } else { "" };
        format!("{modulus}{bending} is {:.0} % of the explicit-coupling limit", 100.0 * self.k1_fraction)
    }
}

/// Builds the body's mesh and membrane from its spec (the mesh is at most `mesh_level` 7,
/// 65 538 vertices; the arrays that scale with the lattice are allocated fallibly).
fn make_body(spec: &BodySpec, nu: f64) -> Result<Body> {
    let c = Vector3::from(spec.center);
    let mesh = match spec.shape {
        ShapeKind::Biconcave => Mesh::biconcave_of(spec.mesh, spec.mesh_level, spec.radius, c, spec.disk_axis),
        _ => Mesh::sphere_of(spec.mesh, spec.mesh_level, spec.radius, c),
    };
    let (n, triangles) = (mesh.positions.len(), mesh.triangles.len());
    let mesh_edge = Mesh::sphere_of(spec.mesh, spec.mesh_level, spec.radius, Vector3::zeros()).mean_edge_length();
    let marker = (0..n).max_by(|&i, &j| mesh.positions[i].z.total_cmp(&mesh.positions[j].z)).unwrap_or(0);
    let moduli = Moduli { k1: spec.k1, c_a: spec.c_a, c_area: spec.c_area, c_v: spec.c_v };
    let membrane = Membrane::with_law(mesh, moduli, spec.law).with_bending(spec.bending_modulus);
    let reference = (membrane.reference.area, membrane.reference.volume);
    Ok(Body {
        membrane,
        velocities: try_filled(n, Vector3::zeros(), "the membrane velocities")?,
        forces: try_filled(n, Vector3::zeros(), "the membrane forces")?,
        normals: try_with_capacity(triangles, "the watchdog's normals")?,
        density_at: if spec.coupling.force_share() == 0.0 {
            Vec::new()
        } else {
            try_filled(n, Vector3::zeros(), "the force density at the membrane")?
        },
        marker,
        limits: WatchLimits::default(),
        force_share: spec.coupling.force_share(),
        kernel: spec.kernel,
        obs: BodyObservables::default(),
        reference,
        volume_correction: spec.volume_correction,
        volume_restored: 0.0,
        k1_fraction: (crate::config::stiffness_equivalent_k1(spec.law, spec.k1, spec.c_a)
            + crate::limits::bending_equivalent_k1(spec.bending_modulus))
            / crate::config::k1_limit(spec.coupling, nu, mesh_edge),
    })
}

/// Initial φ: φ_max inside the bodies, φ_min outside, joined by a tanh profile of one
/// lattice unit over an approximate signed distance to the nearest body's reference surface.
fn initial_phase(scene: &Scene, bodies: &[Body]) -> impl Fn([f64; 3]) -> f64 + use<> {
    let (lo, hi) = crate::fluid::phase::Eos::default().coexistence().unwrap_or((0.0, 1.0));
    let centres: Vec<_> = bodies.iter().map(|b| crate::membrane::metrics::moments(&b.membrane.mesh).centroid).collect();
    let specs = scene.bodies.clone();
    move |x| {
        let d = centres.iter().zip(&specs).map(|(c, spec)| signed_distance(spec, Vector3::from(x) - c));
        match d.reduce(f64::min) {
            Some(d) => lo + (hi - lo) * 0.5 * (1.0 - d.tanh()),
            None => lo,
        }
    }
}

/// Approximate signed distance (negative inside) from the body's centre-relative point `r`:
/// exact for the sphere; for the Evans–Fung disk, the distance along the axis to the surface
/// inside the rim and the in-plane distance to the rim outside it.
fn signed_distance(spec: &BodySpec, r: Vector3<f64>) -> f64 {
    let big_r = spec.radius;
    if spec.shape != ShapeKind::Biconcave {
        return r.norm() - big_r;
    }
    let a = spec.disk_axis;
    let h = r[a].abs();
    let rho = (r.norm_squared() - h * h).max(0.0).sqrt();
    if rho >= big_r {
        return ((rho - big_r).powi(2) + h * h).sqrt();
    }
    let q = rho / big_r;
    let [c0, c1, c2] = crate::membrane::mesh::EVANS_FUNG;
    let half_thickness = 0.5 * big_r * (1.0 - q * q).sqrt() * (c0 + c1 * q * q + c2 * q.powi(4));
    (h - half_thickness).max(rho - big_r)
}
