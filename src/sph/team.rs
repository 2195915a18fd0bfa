//! The threads that share the pair loops of one [`advance`](super::SphModel): the caller and, for
//! the length of the advance, the other workers of the current rayon pool, which stay awake between
//! the loops. A step has two short parallel loops (at nx = 60, about 0.8 and 0.2 ms on one thread)
//! separated by serial work; a rayon worker idle for that long goes to sleep, and waking it took
//! 200–300 µs on the 2-vCPU machine this was measured on (11 tasks of 70 µs: 620–680 µs a loop
//! with rayon's `par_iter`, 430 µs with this team, 420 µs ideal). So the helpers spin, then yield,
//! between loops, rather than sleep.
//!
//! Tasks are claimed in order from a shared counter and their results returned in task order,
//! so what a loop computes does not depend on how many threads shared it.

use std::any::Any;
use std::panic::AssertUnwindSafe;
use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering};
use std::sync::{Mutex, MutexGuard};

/// Spins of a waiting thread before it yields its core (4,096: 0.13 ms on the machine measured);
/// the yield lets other threads run when the machine has more of them than cores, as under
/// `cargo test`, where the thread waited for may be the one that needs the core.
const SPINS: u32 = 1 << 12;

/// The caller and its helpers. A team of the caller alone ([`Team::solo`]) runs every loop serially.
pub struct Team {
    helpers: usize,
    /// Bumped when a loop is published.
    generation: AtomicU64,
    /// The next task to claim, and tasks finished, of the current loop.
    next: AtomicUsize,
    finished: AtomicUsize,
    /// Set when the team disbands: helpers return.
    stop: AtomicBool,
    /// Set when a helper's task panicked (its task never finishes): the caller stops waiting for it.
    failed: AtomicBool,
    slot: Mutex<Slot>,
}

/// The current loop as helpers see it.
#[derive(Default)]
struct Slot {
    /// The loop's task function; None between loops.
    job: Option<Job>,
    tasks: usize,
    /// Helpers inside the loop: `job` stays valid while any is.
    active: usize,
    /// What a helper's task panicked with, for the caller to resume: the loop panics with the task's
    /// own payload whichever thread ran it (a panic of the caller's own would be a second one, and
    /// rayon's scope passes on whichever of the two it records first).
    panic: Option<Box<dyn Any + Send>>,
}

/// A loop's task function with its lifetime erased. Valid while it is in the slot or any helper is
/// active: [`Team::run`] closes the slot and waits for the helpers before it returns or unwinds.
#[derive(Clone, Copy)]
struct Job(*const (dyn Fn(usize) + Sync));

// SAFETY: the function is Sync, and [`Team::run`] keeps it alive for as long as any thread holds it.
unsafe impl Send for Job {}

impl Team {
    /// The caller alone.
    pub fn solo() -> Team {
        Team::with_helpers(0)
    }

    fn with_helpers(helpers: usize) -> Team {
        Team {
            helpers,
            generation: AtomicU64::new(0),
            next: AtomicUsize::new(0),
            finished: AtomicUsize::new(0),
            stop: AtomicBool::new(false),
            failed: AtomicBool::new(false),
            slot: Mutex::new(Slot::default()),
        }
    }

    /// Runs `work` with a team of the calling thread and up to `threads` − 1 of the current rayon
    /// pool's other workers (those not busy elsewhere join when they are free; the caller never
    /// waits for one to start).
    /// Neither `work` nor a task may wait on rayon (`join`, `scope`, a parallel iterator, a yield):
    /// a thread waiting in rayon runs other jobs meanwhile, and one that picks up a helper's job
    /// spins in it until that team disbands, which may wait for that very thread (tasks that
    /// `join` hung pools of three and four threads within a few thousand loops).
    pub fn assemble<R: Send>(threads: usize, work: impl FnOnce(&Team) -> R + Send) -> R {
        let helpers = rayon::current_num_threads().min(threads).saturating_sub(1);
        if helpers == 0 {
            return work(&Team::solo());
        }
        let team = Team::with_helpers(helpers);
        let mut result = None;
        rayon::scope(|s| {
            for _ in 0..helpers {
                s.spawn(|_| team.help());
            }
            // Disbands the team however `work` ends, or the scope would wait for the helpers for ever.
            let _disband = Disband(&team);
            result = Some(work(&team));
        });
        result.expect("the team's work ran")
    }

    /// `task(i)` for every i in 0..tasks, spread over the team; the results in task order.
    pub fn map<T: Send>(&self, tasks: usize, task: impl Fn(usize) -> T + Sync) -> Vec<T> {
        if self.helpers == 0 || tasks < 2 {
            return (0..tasks).map(task).collect();
        }
        let slots: Vec<Mutex<Option<T>>> = (0..tasks).map(|_| Mutex::new(None)).collect();
        self.run(tasks, &|i| *lock(&slots[i]) = Some(task(i)));
        slots.into_iter().map(|s| s.into_inner().unwrap_or_else(|e| e.into_inner()).expect("every task ran")).collect()
    }

    /// Publishes the loop, takes tasks until none is left, and returns once every task has
    /// finished and no helper holds `task` any more; a helper's panic is resumed then.
    fn run(&self, tasks: usize, task: &(dyn Fn(usize) + Sync)) {
        // No helper is inside a loop now (the last `run` waited for them), so none reads these.
        self.next.store(0, Ordering::Relaxed);
        self.finished.store(0, Ordering::Relaxed);
        {
            let mut slot = lock(&self.slot);
            // SAFETY: only the lifetime is erased; `close` below ends every use of the pointer
            // before this function returns or unwinds.
            let erased: &'static (dyn Fn(usize) + Sync) = unsafe { std::mem::transmute(task) };
            slot.job = Some(Job(erased));
            slot.tasks = tasks;
            slot.panic = None;
        }
        let close = Close(self);
        self.generation.fetch_add(1, Ordering::Release);
        self.take_tasks(task, tasks);
        wait_until(|| self.finished.load(Ordering::Acquire) == tasks || self.failed.load(Ordering::Acquire));
        // Once the helpers have left, none records a panic.
        drop(close);
        if let Some(payload) = lock(&self.slot).panic.take() {
            std::panic::resume_unwind(payload);
        }
    }

    fn take_tasks(&self, task: &(dyn Fn(usize) + Sync), tasks: usize) {
        loop {
            let i = self.next.fetch_add(1, Ordering::Relaxed);
            if i >= tasks {
                return;
            }
            task(i);
            self.finished.fetch_add(1, Ordering::Release);
        }
    }

    /// A helper's life: wait for a loop, join it, until the team disbands.
    fn help(&self) {
        let mut seen = 0;
        loop {
            wait_until(|| self.generation.load(Ordering::Acquire) != seen || self.stop.load(Ordering::Acquire));
            if self.stop.load(Ordering::Acquire) {
                return;
            }
            seen = self.generation.load(Ordering::Acquire);
            let (job, tasks) = {
                let mut slot = lock(&self.slot);
                match slot.job {
                    Some(job) => {
                        slot.active += 1;
                        (job, slot.tasks)
                    }
                    None => continue,
                }
            };
            // SAFETY: the slot held the job when this helper became active, and `run` waits for
            // active helpers before the function's lifetime ends.
            let task = unsafe { &*job.0 };
            let outcome = std::panic::catch_unwind(AssertUnwindSafe(|| self.take_tasks(task, tasks)));
            let mut slot = lock(&self.slot);
            if let Err(payload) = outcome {
                slot.panic.get_or_insert(payload);
                self.failed.store(true, Ordering::Release);
            }
            slot.active -= 1;
        }
    }
}

/// Spins until `done()`, yielding the core after [`SPINS`] rounds.
fn wait_until(done: impl Fn() -> bool) {
    let mut spins = 0u32;
    while !done() {
        if spins < SPINS {
            spins += 1;
            std::hint::spin_loop();
        } else {
            std::thread::yield_now();
        }
    }
}

fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    m.lock().unwrap_or_else(|e| e.into_inner())
}

/// Closes the current loop and waits until no helper is inside it.
struct Close<'a>(&'a Team);

impl Drop for Close<'_> {
    fn drop(&mut self) {
        lock(&self.0.slot).job = None;
        wait_until(|| lock(&self.0.slot).active == 0);
    }
}

struct Disband<'a>(&'a Team);

impl Drop for Disband<'_> {
    fn drop(&mut self) {
        self.0.stop.store(true, Ordering::Release);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// One of two tasks: counts itself started and waits (at most 10 s) for the other to start, so
    /// that one thread cannot run both.
    fn wait_for_each_other(started: &AtomicUsize) {
        started.fetch_add(1, Ordering::AcqRel);
        let t = std::time::Instant::now();
        while started.load(Ordering::Acquire) < 2 && t.elapsed().as_secs() < 10 {
            std::hint::spin_loop();
        }
    }

    /// Every task runs once and the results come back in task order, over many loops, on a team of
    /// two or on the caller alone.
    #[test]
    fn map_returns_every_task_once_in_order() {
        for threads in [1, 2, 3] {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
            let runs = AtomicUsize::new(0);
            pool.install(|| {
                Team::assemble(usize::MAX, |team| {
                    for tasks in (0..500).map(|k| k % 13) {
                        let got = team.map(tasks, |i| {
                            runs.fetch_add(1, Ordering::Relaxed);
                            i * i
                        });
                        assert_eq!(got, (0..tasks).map(|i| i * i).collect::<Vec<_>>());
                    }
                })
            });
            assert_eq!(runs.into_inner(), (0..500).map(|k| k % 13).sum::<usize>());
        }
    }

    /// Loops share the work: on a team of two, with tasks that wait for each other's start, both
    /// threads take part.
    #[test]
    fn helpers_take_tasks() {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(2).build().unwrap();
        let threads = pool.install(|| {
            Team::assemble(usize::MAX, |team| {
                let started = AtomicUsize::new(0);
                team.map(2, |_| {
                    wait_for_each_other(&started);
                    std::thread::current().id()
                })
            })
        });
        assert_ne!(threads[0], threads[1]);
    }

    /// A team takes no more of the pool's threads than it is given.
    #[test]
    fn a_team_takes_at_most_its_threads() {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(4).build().unwrap();
        let ids = Mutex::new(std::collections::HashSet::new());
        pool.install(|| {
            Team::assemble(2, |team| {
                for _ in 0..200 {
                    team.map(8, |_| {
                        let t = std::time::Instant::now();
                        while t.elapsed().as_micros() < 20 {
                            std::hint::spin_loop();
                        }
                        lock(&ids).insert(std::thread::current().id());
                    });
                }
            })
        });
        let n = ids.into_inner().unwrap().len();
        assert!((1..=2).contains(&n), "{n} threads");
    }

    /// A task that panics on a helper ends its loop with its own panic, as on the caller or a team of
    /// one: the panic does not depend on the thread that ran the task. The next loop runs as usual.
    #[test]
    fn a_helpers_panic_is_the_loops() {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(2).build().unwrap();
        let got = pool.install(|| {
            Team::assemble(usize::MAX, |team| {
                let (caller, started) = (std::thread::current().id(), AtomicUsize::new(0));
                let outcome = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                    team.map(2, |_| {
                        wait_for_each_other(&started);
                        assert!(std::thread::current().id() == caller, "a task on the helper");
                    })
                }));
                let message = outcome.err().and_then(|p| p.downcast_ref::<&str>().copied());
                (message, team.map(3, |i| i))
            })
        });
        assert_eq!(got, (Some("a task on the helper"), vec![0, 1, 2]));
    }

    /// A task that panics on a helper ends the loop with a panic instead of a wait for ever, and the
    /// team disbands.
    #[test]
    fn a_panicking_task_ends_the_loop() {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(2).build().unwrap();
        let outcome = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            pool.install(|| Team::assemble(usize::MAX, |team| team.map(64, |i| assert!(i != 40, "task 40"))))
        }));
        assert!(outcome.is_err());
    }
}
