"""A third-party PULSR controller written with pythonfmu: task-space PD on the encoder angles.

It implements docs/controller-interface.md: the inputs encoder_theta1/2 (rad), omega1_est,
omega2_est (rad/s), force_sensor_x/y/z (N), target_x/y (m), target_vx/vy (m/s),
target_ax/ay (m/s2); the outputs tau1_cmd, tau2_cmd (N m) and fes (0..1).

Law (no robot dynamics model, unlike the built-in pd law):
    B      = l1 (cos th1, sin th1) + l4 (cos th2, sin th2)     forward kinematics
    J      = [[-l1 sin th1, -l4 sin th2], [l1 cos th1, l4 cos th2]]
    v      = J (omega1, omega2)
    F      = K (x_r - B) + D (v_r - v)
    tau    = J^T F
The command is computed at the start of each step from the inputs at that communication
point and held over the step, as the interface prescribes.

Build: pythonfmu build -f pd_task_controller.py   (gives PdTaskController.fmu)
"""
import math

from pythonfmu import Fmi2Causality, Fmi2Slave, Fmi2Variability, Real

INPUTS = [
    "encoder_theta1", "encoder_theta2", "omega1_est", "omega2_est",
    "force_sensor_x", "force_sensor_y", "force_sensor_z",
    "target_x", "target_y", "target_vx", "target_vy", "target_ax", "target_ay",
]


class PdTaskController(Fmi2Slave):
    author = "pulsr-e2e-tests"
    description = "Task-space PD controller for PULSR (third-party controller test)"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        # Parameters: the robot's link 1 and link 4 (m) and the gains (N/m, N s/m).
        self.link1_length = 0.3
        self.link4_length = 0.6
        self.stiffness = 300.0
        self.damping = 30.0
        for name in ["link1_length", "link4_length", "stiffness", "damping"]:
            self.register_variable(Real(name, causality=Fmi2Causality.parameter,
                                        variability=Fmi2Variability.tunable))
        for name in INPUTS:
            setattr(self, name, 0.0)
            self.register_variable(Real(name, causality=Fmi2Causality.input))
        self.tau1_cmd = 0.0
        self.tau2_cmd = 0.0
        self.fes = 0.0
        for name in ["tau1_cmd", "tau2_cmd", "fes"]:
            self.register_variable(Real(name, causality=Fmi2Causality.output))

    def _command(self):
        l1, l4 = self.link1_length, self.link4_length
        s1, c1 = math.sin(self.encoder_theta1), math.cos(self.encoder_theta1)
        s2, c2 = math.sin(self.encoder_theta2), math.cos(self.encoder_theta2)
        x = l1 * c1 + l4 * c2
        y = l1 * s1 + l4 * s2
        j = [[-l1 * s1, -l4 * s2], [l1 * c1, l4 * c2]]
        w1, w2 = self.omega1_est, self.omega2_est
        vx = j[0][0] * w1 + j[0][1] * w2
        vy = j[1][0] * w1 + j[1][1] * w2
        fx = self.stiffness * (self.target_x - x) + self.damping * (self.target_vx - vx)
        fy = self.stiffness * (self.target_y - y) + self.damping * (self.target_vy - vy)
        self.tau1_cmd = j[0][0] * fx + j[1][0] * fy
        self.tau2_cmd = j[0][1] * fx + j[1][1] * fy

    def exit_initialization_mode(self):
        self._command()

    def do_step(self, current_time, step_size):
        self._command()
        return True
