//! The running scenes: one run per method (two for A/B compare, from the same start with the
//! same hand input), the commands the app sends them, and the bounded history of each run.
//!
//! A [`Session`] owns no thread: a driver calls [`Session::advance`] (the worker thread of
//! [`crate::driver`], paced to wall time, or the app itself once per frame in tests), so the
//! same session steps the same way whichever drives it.

use device_sim::snapshot::Snapshot;
use device_sim::wall1d::{self, Wall1d, Wall1dMethod, Wall1dParams};
use device_sim::wall_follow::{self, WallFollow, WallFollowParams};
use device_sim::Scene;
use glam::DVec2;
use wtdr_core::Error;

use device_sim::History;

/// Which scene runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SceneKind {
    /// The 1-DOF mass pushed into a virtual wall (figs. 5, 9).
    Wall1d,
    /// The two-link brake device following the wall y = 0.2 m (figs. 12, 14).
    WallFollow,
}

impl SceneKind {
    /// Both scenes, in picker order.
    pub const ALL: [SceneKind; 2] = [SceneKind::Wall1d, SceneKind::WallFollow];

    /// Name as the CLI spells it.
    pub const fn name(self) -> &'static str {
        match self {
            SceneKind::Wall1d => "wall1d",
            SceneKind::WallFollow => "wall_follow",
        }
    }

    /// The methods the scene can render with.
    pub fn methods(self) -> &'static [Wall1dMethod] {
        match self {
            SceneKind::Wall1d => &Wall1dMethod::ALL,
            // The two-link device has no physical damper to turn up: `damped` is a wall1d method.
            SceneKind::WallFollow => &[
                Wall1dMethod::Conventional,
                Wall1dMethod::Wtdr,
                Wall1dMethod::Tdpa,
                Wall1dMethod::TdpaVelocity,
            ],
        }
    }

    /// Column names after `t` of the scene's rows (the columns of `wtdr scene`).
    pub fn columns(self) -> &'static [&'static str] {
        match self {
            SceneKind::Wall1d => &wall1d::COLUMNS,
            SceneKind::WallFollow => wall_follow::COLUMNS,
        }
    }
}

/// The parameters of both scenes, and which one runs; the method is chosen per run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SceneParams {
    /// The scene that runs.
    pub kind: SceneKind,
    /// Parameters of `wall1d` (their `method` is replaced by each run's).
    pub wall1d: Wall1dParams,
    /// Parameters of `wall_follow` (their `method` is replaced by each run's).
    pub wall_follow: WallFollowParams,
    /// Factor on every mass and inertia of `wall_follow`'s arm and handle, as `wtdr scene
    /// --mass-scale` (1: the masses of [`SceneParams::wall_follow`]).
    pub mass_scale: f64,
}

impl Default for SceneParams {
    fn default() -> Self {
        Self {
            kind: SceneKind::Wall1d,
            wall1d: Wall1dParams::default(),
            wall_follow: WallFollowParams::default(),
            mass_scale: 1.0,
        }
    }
}

impl SceneParams {
    /// Sample period `T` of the scene that runs, s.
    pub fn period(&self) -> f64 {
        match self.kind {
            SceneKind::Wall1d => self.wall1d.controller.period as f64,
            SceneKind::WallFollow => self.wall_follow.period,
        }
    }

    /// Wall stiffness `k` of the scene that runs, N/m.
    pub fn stiffness(&self) -> f64 {
        match self.kind {
            SceneKind::Wall1d => self.wall1d.controller.stiffness as f64,
            SceneKind::WallFollow => self.wall_follow.stiffness,
        }
    }

    /// Wave impedance `b` of the scene that runs, N·s/m.
    pub fn wave_impedance(&self) -> f64 {
        match self.kind {
            SceneKind::Wall1d => self.wall1d.controller.wave_impedance as f64,
            SceneKind::WallFollow => self.wall_follow.wave_impedance,
        }
    }

    /// `wall1d`'s parameters as `method` runs them: `damped` on a device without damping gets
    /// the scene's default damping, as the paper scene does ([`Wall1dParams::paper`]).
    pub fn wall1d_for(&self, method: Wall1dMethod) -> Wall1dParams {
        let mut p = Wall1dParams {
            method,
            ..self.wall1d
        };
        if method == Wall1dMethod::Damped && p.device_damping == 0.0 {
            p.device_damping = wall1d::DEFAULT_DAMPED_DAMPING;
        }
        p
    }

    /// `wall_follow`'s parameters as `method` runs them, with the masses scaled by
    /// [`SceneParams::mass_scale`].
    pub fn wall_follow_for(&self, method: Wall1dMethod) -> WallFollowParams {
        let (w, s) = (&self.wall_follow, self.mass_scale);
        WallFollowParams {
            method: method.controller_method(),
            link_mass: w.link_mass.map(|m| m * s),
            handle_mass: w.handle_mass * s,
            rotor_inertia: w.rotor_inertia * s,
            ..*w
        }
    }
}

pub use device_sim::scene::Retune;

/// How fast simulated time runs against wall time.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Speed {
    /// Simulated seconds per wall-clock second (1 = real time, 0.1 = ten times slower).
    Factor(f64),
    /// As many samples as the driver's work budget allows.
    Fastest,
}

impl Speed {
    /// The choices of the speed picker.
    pub const CHOICES: [Speed; 5] = [
        Speed::Factor(0.1),
        Speed::Factor(0.25),
        Speed::Factor(1.0),
        Speed::Factor(10.0),
        Speed::Fastest,
    ];

    /// Label of the speed picker.
    pub fn label(self) -> String {
        match self {
            Speed::Factor(1.0) => "real time".to_owned(),
            Speed::Factor(f) if f < 1.0 => format!("{}× slower", (1.0 / f).round()),
            Speed::Factor(f) => format!("{f}× faster"),
            Speed::Fastest => "as fast as it goes".to_owned(),
        }
    }
}

enum Plant {
    Wall1d(Box<Wall1d>),
    WallFollow(Box<WallFollow>),
}

/// One scene running with one method.
pub struct Run {
    method: Wall1dMethod,
    kind: SceneKind,
    plant: Plant,
    row: Vec<f64>,
    history: History,
}

impl Run {
    fn new(params: &SceneParams, method: Wall1dMethod, capacity: usize) -> Result<Self, Error> {
        let plant = match params.kind {
            SceneKind::Wall1d => Plant::Wall1d(Box::new(Wall1d::new(&params.wall1d_for(method))?)),
            SceneKind::WallFollow => {
                Plant::WallFollow(Box::new(WallFollow::new(&params.wall_follow_for(method))?))
            }
        };
        let n = params.kind.columns().len();
        Ok(Self {
            method,
            kind: params.kind,
            plant,
            row: vec![0.0; n],
            history: History::new(params.kind.columns(), capacity.max(1))?,
        })
    }

    fn scene(&mut self) -> &mut dyn Scene {
        match &mut self.plant {
            Plant::Wall1d(s) => s.as_mut(),
            Plant::WallFollow(s) => s.as_mut(),
        }
    }

    /// Retunes the running scene (the caller has validated `params` for this run's method).
    fn retune(&mut self, params: &SceneParams) -> Result<Retune, Error> {
        match &mut self.plant {
            Plant::Wall1d(s) => s.set_params(&params.wall1d_for(self.method)),
            Plant::WallFollow(s) => s.set_params(&params.wall_follow_for(self.method)),
        }
    }

    /// Back to the start, bit for bit; the hand target stays.
    fn restart(&mut self) {
        self.scene().reset();
        self.history.clear();
    }

    /// Sets the two-link hand's target (the wall1d hand has no 2-D target: ignored).
    fn set_hand_target(&mut self, target: Option<DVec2>) -> Result<(), Error> {
        match &mut self.plant {
            Plant::WallFollow(s) => s.set_hand_target(target),
            Plant::Wall1d(_) => Ok(()),
        }
    }

    /// Advances one sample period and records the row of the state it left.
    fn step(&mut self) {
        let scene: &mut dyn Scene = match &mut self.plant {
            Plant::Wall1d(s) => s.as_mut(),
            Plant::WallFollow(s) => s.as_mut(),
        };
        let t = scene.time();
        scene.step(&mut self.row);
        self.history.push(t, &self.row);
    }

    /// The method this run renders the wall with.
    pub fn method(&self) -> Wall1dMethod {
        self.method
    }

    /// The scene this run is.
    pub fn kind(&self) -> SceneKind {
        self.kind
    }

    /// Time of the state the next row will describe, s.
    pub fn time(&self) -> f64 {
        match &self.plant {
            Plant::Wall1d(s) => s.as_ref().time(),
            Plant::WallFollow(s) => s.as_ref().time(),
        }
    }

    /// The run's recent rows.
    pub fn history(&self) -> &History {
        &self.history
    }

    /// Index of the column `name` among the scene's columns.
    pub fn column(&self, name: &str) -> Option<usize> {
        self.kind.columns().iter().position(|c| *c == name)
    }

    /// Value of column `name` in the newest row.
    pub fn last(&self, name: &str) -> Option<f64> {
        let c = self.column(name)?;
        self.history.latest().map(|(_, r)| r[c])
    }

    /// The sample the last step wrote, typed and with units.
    pub fn snapshot(&self) -> Snapshot {
        match &self.plant {
            Plant::Wall1d(s) => s.snapshot(),
            Plant::WallFollow(s) => s.snapshot(),
        }
    }
}

/// Rows each run keeps: 20 s at 1 kHz.
pub const HISTORY_ROWS: usize = 20_000;

/// Most samples one call to [`Session::advance_for`] owes (a slow frame does not pile up work).
pub const MAX_SAMPLES_PER_CALL: usize = 200_000;

/// The running scene(s) and the commands they take.
pub struct Session {
    params: SceneParams,
    methods: [Wall1dMethod; 2],
    compare: bool,
    runs: Vec<Run>,
    playing: bool,
    speed: Speed,
    /// Fraction of a sample owed by the wall-clock pacing.
    carry: f64,
    capacity: usize,
    hand_target: Option<DVec2>,
    generation: u64,
}

impl Session {
    /// A paused session of `params`, conventional against WTDR (A/B) when `compare`.
    pub fn new(params: SceneParams) -> Result<Self, Error> {
        let mut s = Self {
            params,
            methods: [Wall1dMethod::Conventional, Wall1dMethod::Wtdr],
            compare: true,
            runs: Vec::new(),
            playing: false,
            speed: Speed::Factor(1.0),
            carry: 0.0,
            capacity: HISTORY_ROWS,
            hand_target: None,
            generation: 0,
        };
        s.runs = s.build(&params, s.methods, s.compare)?;
        Ok(s)
    }

    fn build(
        &self,
        params: &SceneParams,
        methods: [Wall1dMethod; 2],
        compare: bool,
    ) -> Result<Vec<Run>, Error> {
        let n = if compare { 2 } else { 1 };
        methods[..n]
            .iter()
            .map(|&m| Run::new(params, m, self.capacity))
            .collect()
    }

    /// The parameters the runs started from.
    pub fn params(&self) -> &SceneParams {
        &self.params
    }

    /// Methods of run A and run B.
    pub fn methods(&self) -> [Wall1dMethod; 2] {
        self.methods
    }

    /// Whether run B runs next to run A.
    pub fn compare(&self) -> bool {
        self.compare
    }

    /// The runs: A, then B when comparing.
    pub fn runs(&self) -> &[Run] {
        &self.runs
    }

    /// Whether the driver advances the runs.
    pub fn playing(&self) -> bool {
        self.playing
    }

    /// The pacing of simulated time.
    pub fn speed(&self) -> Speed {
        self.speed
    }

    /// Sample period `T`, s.
    pub fn period(&self) -> f64 {
        self.params.period()
    }

    /// Samples done since the start (the same for every run).
    pub fn samples(&self) -> u64 {
        self.runs.first().map_or(0, |r| {
            r.history
                .latest()
                .map_or(0, |(t, _)| (t / self.period()).round() as u64 + 1)
        })
    }

    /// Time of the state the next sample will describe, s.
    pub fn time(&self) -> f64 {
        self.runs.first().map_or(0.0, Run::time)
    }

    /// Counts resets and rebuilds, so that views can drop what they cached.
    pub fn generation(&self) -> u64 {
        self.generation
    }

    /// The hand set point the mouse gives (m), if any.
    pub fn hand_target(&self) -> Option<DVec2> {
        self.hand_target
    }

    /// Starts advancing.
    pub fn play(&mut self) {
        self.playing = true;
        self.carry = 0.0;
    }

    /// Stops advancing.
    pub fn pause(&mut self) {
        self.playing = false;
    }

    /// Play if paused, pause if playing.
    pub fn toggle_play(&mut self) {
        if self.playing {
            self.pause()
        } else {
            self.play()
        }
    }

    /// Pauses and advances every run by exactly one sample period.
    pub fn step_once(&mut self) {
        self.pause();
        self.advance(1);
    }

    /// Every run back to the scene's start, keeping the parameters and the hand target.
    pub fn reset(&mut self) {
        for run in &mut self.runs {
            run.restart();
        }
        self.carry = 0.0;
        self.generation += 1;
    }

    /// Sets the pacing.
    pub fn set_speed(&mut self, speed: Speed) {
        self.speed = speed;
        self.carry = 0.0;
    }

    /// New parameters, validated for every run first (on an error nothing changes). Where the
    /// scene allows it the runs go on from where they are ([`Retune::Live`]); where one run
    /// has to restart, both restart, so that A and B keep the same start and hand input.
    pub fn set_params(&mut self, params: SceneParams) -> Result<Retune, Error> {
        let fresh = self.build(&params, self.methods, self.compare)?;
        let live = params.kind == self.params.kind
            && self.runs.len() == fresh.len()
            && self.runs.iter_mut().try_fold(true, |all, r| {
                Ok::<_, Error>(r.retune(&params)? == Retune::Live && all)
            })?;
        self.params = params;
        if live {
            return Ok(Retune::Live);
        }
        self.runs = fresh;
        self.apply_hand_target();
        self.carry = 0.0;
        self.generation += 1;
        Ok(Retune::Reset)
    }

    fn apply_hand_target(&mut self) {
        for run in &mut self.runs {
            // A target from the pointer is always finite: there is nothing to refuse.
            let _ = run.set_hand_target(self.hand_target);
        }
    }

    /// Methods of run A and B (B only runs when `compare`); both runs restart together, so they
    /// share the start and the hand input.
    pub fn set_methods(&mut self, methods: [Wall1dMethod; 2], compare: bool) -> Result<(), Error> {
        let runs = self.build(&self.params, methods, compare)?;
        self.methods = methods;
        self.compare = compare;
        self.runs = runs;
        self.apply_hand_target();
        self.generation += 1;
        Ok(())
    }

    /// The two-link hand's target from the mouse (m): the scene's hand spring-damper pulls the
    /// handle toward it; `None` gives the hand back to the scene's script. A non-finite target
    /// is refused.
    pub fn set_hand_target(&mut self, target: Option<DVec2>) -> Result<(), Error> {
        for run in &mut self.runs {
            run.set_hand_target(target)?;
        }
        self.hand_target = target;
        Ok(())
    }

    /// Advances every run by `n` samples.
    pub fn advance(&mut self, n: usize) {
        for run in &mut self.runs {
            for _ in 0..n {
                run.step();
            }
        }
    }

    /// Samples owed after `wall_dt` seconds of wall time at the current speed, with the
    /// fraction carried to the next call; 0 when paused; bounded by [`MAX_SAMPLES_PER_CALL`].
    pub fn samples_due(&mut self, wall_dt: f64) -> usize {
        if !self.playing || wall_dt.is_nan() || wall_dt <= 0.0 {
            return 0;
        }
        match self.speed {
            Speed::Fastest => MAX_SAMPLES_PER_CALL,
            Speed::Factor(f) => {
                let owed = self.carry + wall_dt * f / self.period();
                let n = owed.floor().min(MAX_SAMPLES_PER_CALL as f64);
                self.carry = (owed - n).clamp(0.0, 1.0);
                n as usize
            }
        }
    }

    /// Drops the fraction of a sample owed, after a driver could not keep up.
    pub fn forgive(&mut self) {
        self.carry = 0.0;
    }

    /// The inline driver: advances by what `wall_dt` seconds of wall time owe.
    pub fn advance_for(&mut self, wall_dt: f64) -> usize {
        let n = self.samples_due(wall_dt);
        self.advance(n);
        n
    }
}
