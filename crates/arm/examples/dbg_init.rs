use pulsr_arm::*;
fn main() {
    let mut m = ArmModel::default_model();
    m.skeleton.shoulder = [0.0, 0.0];
    let mut arm = VirtualArm::new(m, Subject::Spasticity.params(), 1).unwrap();
    arm.initialize(0.0, Target { pos: [0.03, 0.40], vel: [0.05, 0.12], acc: [0.0; 2] }, [0.0; 2], 0.0);
    for i in 0..arm.model.len() {
        println!("{:<28} a={:.4} cmd={:.4} F={:.3} x={:.4}", arm.model.names[i], arm.activations()[i], arm.commanded_activations()[i], arm.forces()[i], arm.fibre_lengths()[i]);
    }
    println!("{:?} {:?}", arm.requested_torque(), arm.muscle_torque());
}
