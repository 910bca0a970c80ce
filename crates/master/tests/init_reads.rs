//! Initialization Mode: the master reads a unit before the exits only when an input set
//! before that unit exits comes from it (its values are read again after its exit).

use pulsr_master::analytic::SpringMass;
use pulsr_master::*;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Arc;

/// An in-process spring-mass that counts the reads made between its enter and exit.
struct Counting {
    inner: InProcessUnit<SpringMass>,
    in_init: bool,
    reads_in_init: Arc<AtomicUsize>,
}

impl Unit for Counting {
    fn name(&self) -> &str {
        self.inner.name()
    }
    fn variables(&self) -> &[VariableInfo] {
        self.inner.variables()
    }
    fn can_get_set_state(&self) -> bool {
        self.inner.can_get_set_state()
    }
    fn setup_experiment(&mut self, t0: f64, stop: Option<f64>) -> Result<()> {
        self.inner.setup_experiment(t0, stop)
    }
    fn enter_initialization(&mut self) -> Result<()> {
        self.in_init = true;
        self.inner.enter_initialization()
    }
    fn exit_initialization(&mut self) -> Result<()> {
        self.in_init = false;
        self.inner.exit_initialization()
    }
    fn do_step(&mut self, t: f64, h: f64) -> Result<()> {
        self.inner.do_step(t, h)
    }
    fn terminate(&mut self) -> Result<()> {
        self.inner.terminate()
    }
    fn get_reals(&mut self, vrs: &[u32], out: &mut [f64]) -> Result<()> {
        if self.in_init {
            self.reads_in_init.fetch_add(1, Ordering::Relaxed);
        }
        self.inner.get_reals(vrs, out)
    }
    fn set_reals(&mut self, vrs: &[u32], values: &[f64]) -> Result<()> {
        self.inner.set_reals(vrs, values)
    }
    fn get_integer(&mut self, vr: u32) -> Result<i32> {
        self.inner.get_integer(vr)
    }
    fn set_integer(&mut self, vr: u32, value: i32) -> Result<()> {
        self.inner.set_integer(vr, value)
    }
    fn get_boolean(&mut self, vr: u32) -> Result<bool> {
        self.inner.get_boolean(vr)
    }
    fn set_boolean(&mut self, vr: u32, value: bool) -> Result<()> {
        self.inner.set_boolean(vr, value)
    }
    fn get_string(&mut self, vr: u32) -> Result<String> {
        self.inner.get_string(vr)
    }
    fn set_string(&mut self, vr: u32, value: &str) -> Result<()> {
        self.inner.set_string(vr, value)
    }
    fn get_state(&mut self) -> Result<()> {
        self.inner.get_state()
    }
    fn set_state(&mut self) -> Result<()> {
        self.inner.set_state()
    }
}

fn counting(name: &str) -> (Box<dyn Unit>, Arc<AtomicUsize>) {
    let reads = Arc::new(AtomicUsize::new(0));
    let unit = Counting {
        inner: InProcessUnit::new(name).unwrap(),
        in_init: false,
        reads_in_init: reads.clone(),
    };
    (Box::new(unit), reads)
}

/// Two coupled spring-masses, `first` exiting first, with start positions 0.3 and -0.2.
fn run(order: [&str; 2]) -> (Recording, usize, usize) {
    let desc = SystemDescription::new(0.01, 0.1)
        .unit(UnitSpec::model("a", "spring_mass").param("x0", 0.3))
        .unit(UnitSpec::model("b", "spring_mass").param("x0", -0.2))
        .connect("a.x", "b.x_other")
        .connect("b.x", "a.x_other")
        .algorithm(AlgorithmSpec::GaussSeidel {
            order: order.iter().map(|s| s.to_string()).collect(),
        })
        .record_all(["a.x", "a.x_other", "b.x", "b.x_other"]);
    let (a, reads_a) = counting("a");
    let (b, reads_b) = counting("b");
    let mut sim = Simulation::new(&desc, vec![a, b]).unwrap();
    sim.run().unwrap();
    let (ra, rb) = (
        reads_a.load(Ordering::Relaxed),
        reads_b.load(Ordering::Relaxed),
    );
    (sim.into_recording(), ra, rb)
}

#[test]
fn only_units_whose_values_are_used_before_their_exit_are_read_in_initialization_mode() {
    // a exits first with its input from b, which is still in Initialization Mode: b's
    // values are read there, a's only after a's exit (b's input takes them from then)
    let (rec, reads_a, reads_b) = run(["a", "b"]);
    assert_eq!((reads_a, reads_b), (0, 1));
    // the t0 row: both inputs carry the other's start position
    assert_eq!(rec.row(0), [0.0, 0.3, -0.2, -0.2, 0.3]);
    // the other order mirrors it
    let (rec2, reads_a, reads_b) = run(["b", "a"]);
    assert_eq!((reads_a, reads_b), (1, 0));
    assert_eq!(rec2.row(0), rec.row(0));
    assert!(rec.len() > 5 && rec.row(5).iter().all(|v| v.is_finite()));
}
