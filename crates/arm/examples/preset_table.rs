//! Prints each preset's tracking errors on the paper's ellipse (alone and with the FML load).
//! Usage: cargo run --release -p pulsr-arm --example preset_table [seeds] [laps]
use pulsr_arm::task::{run_trial, Ellipse};
use pulsr_arm::{ArmModel, Subject, VirtualArm, DEFAULT_SHOULDER, ELLIPSE_CENTRE_FROM_SHOULDER};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let seeds: u64 = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(3);
    let laps: f64 = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(2.0);
    let mut model = ArmModel::default_model();
    model.skeleton.shoulder = DEFAULT_SHOULDER;
    let ellipse = Ellipse::paper([
        DEFAULT_SHOULDER[0],
        DEFAULT_SHOULDER[1] + ELLIPSE_CENTRE_FROM_SHOULDER,
    ]);
    println!(
        "{:<20} {:>9} {:>9} {:>9} {:>9} {:>9} {:>9}",
        "subject", "alone_ta", "alone_pa", "fml_ta", "fml_pa", "max_short", "mean_dx"
    );
    let only = std::env::var("ONLY").ok();
    for s in Subject::ALL {
        if let Some(o) = &only {
            if !o.split(',').any(|x| x == s.name()) {
                continue;
            }
        }
        let mut r = [0.0; 6];
        for seed in 0..seeds {
            for (k, load) in [false, true].into_iter().enumerate() {
                let mut p = s.params();
                let env = |k: &str| std::env::var(k).ok().and_then(|v| v.parse::<f64>().ok());
                if let Some(v) = env("NOISE") {
                    p.error.noise_coefficient = v;
                }
                if let Some(v) = env("COCON") {
                    p.error.cocontraction = v;
                }
                if let Some(v) = env("TAUN") {
                    p.error.noise_correlation_time = v;
                }
                if let Some(v) = env("OMEGA") {
                    p.controller.feedback_frequency = v;
                }
                if let Some(v) = env("DELAY") {
                    p.controller.sensory_delay = v;
                }
                if let Some(v) = env("LEAD") {
                    p.controller.activation_lead = v;
                }
                if let Some(v) = env("CI") {
                    p.controller.control_interval = v;
                }
                if let Some(v) = env("SPG") {
                    if p.impairment.spasticity.gain > 0.0 {
                        p.impairment.spasticity.gain = v;
                    }
                }
                if let Some(v) = env("ZETA") {
                    if p.impairment.flexion_synergy.zeta > 0.0 {
                        p.impairment.flexion_synergy.zeta = v;
                    }
                    if p.impairment.extension_synergy.zeta > 0.0 {
                        p.impairment.extension_synergy.zeta = v;
                    }
                }
                if !load {
                    p.controller.load_mass = 0.0;
                    p.controller.load_damping = 0.0;
                }
                let mut arm = VirtualArm::new(model.clone(), p, seed).unwrap();
                let mut short: f64 = 0.0;
                let e = run_trial(&mut arm, &ellipse, 5.0 * laps, 1e-3, load, 1.0, |a, _| {
                    let sf = a.shortfall();
                    short = short.max(sf[0].abs().max(sf[1].abs()));
                });
                r[2 * k] += e.rmse * 1e3 / seeds as f64;
                r[2 * k + 1] += e.path_rmse * 1e3 / seeds as f64;
                if load {
                    r[4] = r[4].max(short);
                    r[5] += e.hand.mean_dx * 1e3 / seeds as f64;
                }
            }
        }
        println!(
            "{:<20} {:>9.2} {:>9.2} {:>9.2} {:>9.2} {:>9.3} {:>9.2}",
            s.name(),
            r[0],
            r[1],
            r[2],
            r[3],
            r[4],
            r[5]
        );
    }
}
