"""A plant FMU this project's FMI layer does not build: written with
pythonfmu, with its own variable names, for the foreign-FMU tests
(tests/python/test_foreign.py builds it with `pythonfmu build`).

The linear EHA of A(47), x''' = -2 zeta omega_n x'' - omega_n^2 x' + gain u,
integrated by classical RK4 with `substeps` steps per communication step
(EhaPlant's linear model integrates the same equation by its exact
zero-order hold, so the two agree to RK4's truncation error)."""
from pythonfmu import Fmi2Causality, Fmi2Slave, Fmi2Variability, Real


class ThirdPartyActuator(Fmi2Slave):
    author = "test fixture"
    description = "Linear EHA surrogate with vendor variable names (RK4)"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.omega_n2 = 39165.0
        self.two_zeta_omega_n = 39.53
        self.gain = 13.1
        self.substeps = 8.0
        self.pump_speed = 0.0
        self.rod_position = 0.0
        self.rod_velocity = 0.0
        self.rod_acceleration = 0.0
        tunable = {"causality": Fmi2Causality.parameter, "variability": Fmi2Variability.tunable}
        self.register_variable(Real("pump_speed", causality=Fmi2Causality.input))
        for name in ("rod_position", "rod_velocity", "rod_acceleration"):
            self.register_variable(Real(name, causality=Fmi2Causality.output))
        for name in ("omega_n2", "two_zeta_omega_n", "gain", "substeps"):
            self.register_variable(Real(name, **tunable))

    def _f(self, v, a):
        return v, a, -self.two_zeta_omega_n * a - self.omega_n2 * v + self.gain * self.pump_speed

    def do_step(self, current_time, step_size):
        n = max(int(self.substeps), 1)
        dt = step_size / n
        x, v, a = self.rod_position, self.rod_velocity, self.rod_acceleration
        for _ in range(n):
            k1 = self._f(v, a)
            k2 = self._f(v + dt / 2 * k1[1], a + dt / 2 * k1[2])
            k3 = self._f(v + dt / 2 * k2[1], a + dt / 2 * k2[2])
            k4 = self._f(v + dt * k3[1], a + dt * k3[2])
            x += dt / 6 * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0])
            v += dt / 6 * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1])
            a += dt / 6 * (k1[2] + 2 * k2[2] + 2 * k3[2] + k4[2])
        self.rod_position, self.rod_velocity, self.rod_acceleration = x, v, a
        return True
