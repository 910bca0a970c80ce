//! Runs a fixed number of 1 ms steps of the robot (built-in FML impedance law, strap on a
//! hand moving on a circle, as in the benchmark) and prints a fingerprint of the final state:
//! for instruction counting with callgrind
//! (`valgrind --tool=callgrind target/release/examples/robot_step_cost 5000`) and for comparing
//! results before and after a code change. As in pulsr.fmu, the energy ledger is off unless
//! `--ledger` is given (then its final value is printed too).
//! Usage: robot_step_cost [steps] [--ledger]
use pulsr_robot::workspace::ELLIPSE_CENTRE;
use pulsr_robot::{HandState, PulsrConfig, PulsrSystem, Reference, StepInputs};

fn main() {
    let steps: usize = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(5000);
    let ledger = std::env::args().any(|a| a == "--ledger");
    let mut sys = match PulsrSystem::new(PulsrConfig::default()) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("{e}");
            std::process::exit(2);
        }
    };
    sys.set_energy_ledger(ledger);
    let w = std::f64::consts::TAU / 5.0;
    let hand_at = |t: f64| {
        let (s, co) = (w * t).sin_cos();
        let pos = [ELLIPSE_CENTRE[0] + 0.03 * co, ELLIPSE_CENTRE[1] + 0.03 * s];
        let vel = [-0.03 * w * s, 0.03 * w * co];
        let acc = [-w * w * 0.03 * co, -w * w * 0.03 * s];
        (pos, vel, acc)
    };
    let inputs: Vec<StepInputs> = (0..=steps)
        .map(|k| {
            let (pos, vel, acc) = hand_at(k as f64 * 1e-3);
            StepInputs {
                hand: HandState { pos, vel },
                reference: Reference { pos, vel, acc },
                ..Default::default()
            }
        })
        .collect();
    if let Err(e) = sys.initialize(0.0, inputs[0].hand, inputs[0].reference) {
        eprintln!("{e}");
        std::process::exit(2);
    }
    let mut fsum = [0.0; 2];
    for inp in &inputs[1..] {
        if let Err(e) = sys.step(1e-3, inp) {
            eprintln!("{e}");
            std::process::exit(2);
        }
        let f = sys.outputs().force_hand;
        fsum[0] += f[0];
        fsum[1] += f[1];
    }
    let o = sys.outputs();
    println!(
        "{steps} steps, force sum ({:.12}, {:.12}), theta ({:.15}, {:.15}), rms ({:.12}, {:.12}), energy {:?}",
        fsum[0], fsum[1], o.theta[0], o.theta[1], o.tau_rms[0], o.tau_rms[1], sys.energy()
    );
}
