//! [`Batch`]: N independent world runs stepped together across the cores (rayon), for vector
//! environments and batch studies. Each run is its own [`WorldRun`] and never reads another, so
//! a batch's runs are bit for bit the runs each would be alone, whatever the threads do.
//!
//! A run the guard stops keeps its error ([`Batch::error`]) and takes no more steps until it is
//! restarted; the others go on. A restart ([`Batch::restart`]) puts a run back to its time 0 (a
//! [`WorldSnapshot`] taken when it was set up, so nothing is rebuilt) or sets it up from a new
//! scenario.

use dynasim_sim::guard::StepError;
use dynasim_sim::Scenario;
use dynasim_world::{Terrain, WorldRun, WorldSnapshot};
use rayon::prelude::*;

/// Runs fewer than this many steps in all (runs × steps) are stepped on the calling thread:
/// below it, handing the work to the pool costs more than it saves.
const PARALLEL_MIN_STEPS: u64 = 64;

/// One run of a batch and what it was set up from.
struct Slot {
    run: WorldRun,
    /// The run at time 0.
    start: WorldSnapshot,
    endless: bool,
    error: Option<StepError>,
}

impl Slot {
    fn new(scenario: Scenario, terrain: Option<Terrain>, endless: bool) -> Slot {
        let mut run = WorldRun::new(&scenario, terrain);
        if endless {
            run.run.run_endlessly();
        }
        Slot {
            start: run.snapshot(),
            run,
            endless,
            error: None,
        }
    }

    /// Up to `n` steps; stops at the scenario's end (unless endless) or at a refused step.
    fn step(&mut self, n: u64) -> u64 {
        let mut taken = 0;
        while taken < n && self.error.is_none() && !self.run.finished() {
            match self.run.step() {
                Ok(()) => taken += 1,
                Err(e) => self.error = Some(e),
            }
        }
        taken
    }
}

/// N independent runs stepped together (see the module's documentation).
pub struct Batch {
    slots: Vec<Slot>,
    /// The batch's own worker threads (one per core unless asked), apart from rayon's global
    /// pool, which other work in the process (a sweep) may hold.
    /// None where no thread could be started: then the calling thread steps every run.
    pool: Option<rayon::ThreadPool>,
}

impl Batch {
    /// The runs of `scenarios` (each prepared by `dynasim_world::prepare`, with its terrain)
    /// at time 0. `endless`: step past each scenario's duration (an environment).
    pub fn new(scenarios: Vec<(Scenario, Option<Terrain>)>, endless: bool) -> Batch {
        Self::with_threads(scenarios, endless, None)
    }

    /// As [`Batch::new`], stepped on `threads` worker threads (one per core when `None`).
    pub fn with_threads(
        scenarios: Vec<(Scenario, Option<Terrain>)>,
        endless: bool,
        threads: Option<usize>,
    ) -> Batch {
        let n = threads
            .or_else(|| std::thread::available_parallelism().ok().map(|n| n.get()))
            .unwrap_or(1)
            .max(1);
        let pool = rayon::ThreadPoolBuilder::new().num_threads(n).build().ok();
        let build = |(s, t): (Scenario, Option<Terrain>)| Slot::new(s, t, endless);
        let slots = match &pool {
            Some(p) => p.install(|| scenarios.into_par_iter().map(build).collect()),
            None => scenarios.into_iter().map(build).collect(),
        };
        Batch { slots, pool }
    }

    /// How many worker threads step the batch.
    pub fn threads(&self) -> usize {
        self.pool
            .as_ref()
            .map_or(1, rayon::ThreadPool::current_num_threads)
    }

    /// How many runs.
    pub fn len(&self) -> usize {
        self.slots.len()
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.slots.is_empty()
    }

    /// Run `i`.
    pub fn run(&self, i: usize) -> Option<&WorldRun> {
        self.slots.get(i).map(|s| &s.run)
    }

    /// Run `i`, to command.
    pub fn run_mut(&mut self, i: usize) -> Option<&mut WorldRun> {
        self.slots.get_mut(i).map(|s| &mut s.run)
    }

    /// Every run, in order.
    pub fn runs(&self) -> impl ExactSizeIterator<Item = &WorldRun> {
        self.slots.iter().map(|s| &s.run)
    }

    /// Every run, in order, to command.
    pub fn runs_mut(&mut self) -> impl ExactSizeIterator<Item = &mut WorldRun> {
        self.slots.iter_mut().map(|s| &mut s.run)
    }

    /// Why run `i` stopped, if the guard stopped it.
    pub fn error(&self, i: usize) -> Option<&StepError> {
        self.slots.get(i).and_then(|s| s.error.as_ref())
    }

    /// Up to `n` steps of every run (a stopped or finished run takes none), across the cores;
    /// returns the steps each took.
    pub fn step(&mut self, n: u64) -> Vec<u64> {
        match &self.pool {
            Some(pool) if n.saturating_mul(self.slots.len() as u64) >= PARALLEL_MIN_STEPS => {
                let slots = &mut self.slots;
                pool.install(|| slots.par_iter_mut().map(|s| s.step(n)).collect())
            }
            _ => self.slots.iter_mut().map(|s| s.step(n)).collect(),
        }
    }

    /// Puts run `i` back to its time 0, or sets it up from `scenario` (prepared, with its
    /// terrain) when given. Returns false when there is no run `i`.
    pub fn restart(&mut self, i: usize, scenario: Option<(Scenario, Option<Terrain>)>) -> bool {
        let Some(slot) = self.slots.get_mut(i) else {
            return false;
        };
        match scenario {
            Some((s, t)) => *slot = Slot::new(s, t, slot.endless),
            None => {
                slot.run.restore(&slot.start);
                slot.error = None;
            }
        }
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scenario(seed: u64, yaw_deg: f64) -> (Scenario, Option<Terrain>) {
        let text = format!(
            "vehicle = \"remus100\"\nduration_s = 2.0\nseed = {seed}\n[initial]\nz_m = 10.0\n\
             u_mps = 1.5\nrpm = 1500.0\nyaw_deg = {yaw_deg}\n[current]\nspeed_mps = 0.3\n\
             direction_deg = 40.0\nspeed_sigma_mps = 0.1\ntime_constant_s = 20.0\n"
        );
        let mut s = Scenario::from_toml(std::path::Path::new("batch.toml"), &text)
            .expect("a good scenario");
        let t = dynasim_world::prepare(&mut s).expect("open water");
        (s, t)
    }

    fn bits(w: &WorldRun) -> Vec<u64> {
        let s = &w.run.sim.state;
        let q = s.world_from_body;
        let mut v = vec![s.position_ned_m.x, s.position_ned_m.y, s.position_ned_m.z];
        v.extend([q.x, q.y, q.z, q.w]);
        v.extend(s.nu);
        v.push(w.run.sim.time_s());
        v.into_iter().map(f64::to_bits).collect()
    }

    #[test]
    fn a_batch_is_its_runs_alone_bit_for_bit() {
        let specs: Vec<_> = (0..6).map(|i| scenario(i, 30.0 * i as f64)).collect();
        let mut batch = Batch::new(specs.clone(), false);
        for (i, w) in batch.runs_mut().enumerate() {
            w.run.sim.command_group("rudder", 0.05 * i as f64 - 0.1);
        }
        // Uneven blocks, one of them on the calling thread, past the scenarios' end.
        for n in [1, 7, 50, 180] {
            batch.step(n);
        }
        for (i, (s, t)) in specs.into_iter().enumerate() {
            let mut alone = WorldRun::new(&s, t);
            alone.run.sim.command_group("rudder", 0.05 * i as f64 - 0.1);
            while !alone.finished() {
                alone.step().expect("a good step");
            }
            let b = batch.run(i).expect("run i");
            assert_eq!(b.run.sim.step_index(), 200, "run {i} stops at its end");
            assert_eq!(bits(b), bits(&alone), "run {i}");
        }
    }

    #[test]
    fn a_restart_is_a_fresh_run_and_leaves_the_others() {
        let mut batch = Batch::new(vec![scenario(1, 0.0), scenario(2, 90.0)], true);
        batch.step(30);
        let other = bits(batch.run(1).expect("run 1"));
        let fresh = bits(&WorldRun::new(&scenario(1, 0.0).0, None));
        assert!(batch.restart(0, None));
        assert_eq!(bits(batch.run(0).expect("run 0")), fresh);
        assert_eq!(bits(batch.run(1).expect("run 1")), other);
        assert!(!batch.restart(2, None), "no run 2");
        // A new scenario for run 0; endless, it steps past its 2 s.
        assert!(batch.restart(0, Some(scenario(5, 45.0))));
        assert_eq!(batch.step(300), vec![300, 300]);
    }

    #[test]
    fn a_stopped_run_keeps_its_error_and_the_others_go_on() {
        let mut batch = Batch::new(vec![scenario(1, 0.0), scenario(2, 0.0)], true);
        // An impossible state: the guard refuses the next step of run 0.
        if let Some(w) = batch.run_mut(0) {
            w.run.sim.state.nu[0] = f64::NAN;
        }
        assert_eq!(batch.step(10), vec![0, 10]);
        assert!(batch.error(0).is_some());
        assert!(batch.error(1).is_none());
        assert_eq!(batch.step(10), vec![0, 10], "it takes no more steps");
        assert!(batch.restart(0, None));
        assert!(batch.error(0).is_none());
        assert_eq!(batch.step(10), vec![10, 10]);
    }
}
