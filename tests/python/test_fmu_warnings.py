"""The core's warnings reach the importer's logger: fmi2Warning, category
logStatusWarning, after fmi2ExitInitializationMode (which then returns
fmi2Warning) and after a successful set of a tunable parameter."""
import pytest
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave, fmi2CallbackFunctions, fmi2CallbackLoggerTYPE, fmi2Integer, fmi2Real, fmi2ValueReference

FMI2_OK, FMI2_WARNING = 0, 1


class Controller:
    """An EhaController instance whose log messages are recorded."""

    def __init__(self, path, params):
        md = read_model_description(path)
        self.vars = {v.name: v for v in md.modelVariables}
        self.messages = []

        def logger(env, instance, status, category, message):
            self.messages.append((status, category.decode(), message.decode()))

        # keep the ctypes objects alive as long as the instance
        self._logger = fmi2CallbackLoggerTYPE(logger)
        self.callbacks = fmi2CallbackFunctions()
        self.callbacks.logger = self._logger
        self.fmu = FMU2Slave(guid=md.guid, unzipDirectory=extract(path),
                             modelIdentifier=md.coSimulation.modelIdentifier, instanceName="ctrl")
        self.fmu.instantiate(callbacks=self.callbacks)
        self.fmu.setupExperiment(startTime=0.0)
        self.fmu.enterInitializationMode()
        for k, v in params.items():
            assert self.set(k, v) == FMI2_OK
        self.exit_status = self.fmu.exitInitializationMode()

    def set(self, name, value):
        """fmi2SetReal/Integer directly, to see the status it returns."""
        var = self.vars[name]
        if var.type == "Real":
            return self.fmu.fmi2SetReal(self.fmu.component, (fmi2ValueReference * 1)(var.valueReference), 1,
                                        (fmi2Real * 1)(float(value)))
        return self.fmu.fmi2SetInteger(self.fmu.component, (fmi2ValueReference * 1)(var.valueReference), 1,
                                       (fmi2Integer * 1)(int(value)))

    def step(self, t, h=1e-3):
        return self.fmu.fmi2DoStep(self.fmu.component, t, h, 1)

    def warnings(self):
        w = [m for m in self.messages if m[0] == FMI2_WARNING]
        self.messages.clear()
        return w

    def close(self):
        self.fmu.terminate()
        self.fmu.freeInstance()


@pytest.mark.parametrize("algorithm", [1, 3])  # SMCF (A), SMC + Kalman filter
def test_seed_smc_pair_logs_the_stability_edge_warning_at_initialization(fmus, algorithm):
    c = Controller(fmus["EhaController"], {"algorithm": algorithm, "smc_kc": 10.0, "smc_psi_c": 5.0})
    try:
        assert c.exit_status == FMI2_WARNING
        w = c.warnings()
        assert len(w) == 1, w
        status, category, text = w[0]
        assert category == "logStatusWarning"
        assert text.startswith("fmi2ExitInitializationMode: ")
        assert "stability edge" in text and "1 - Kc/psi_c = -1" in text, text
        # a warning, not an error: the controller runs, and stays quiet
        for k in range(5):
            assert c.step(k * 1e-3) == FMI2_OK
        assert c.warnings() == []
    finally:
        c.close()


def test_retuning_onto_the_stability_edge_logs_the_warning(fmus):
    c = Controller(fmus["EhaController"], {"algorithm": 1, "smc_kc": 10.0})
    try:
        assert c.exit_status == FMI2_OK, c.messages
        assert c.warnings() == []
        assert c.step(0.0) == FMI2_OK
        # smc_psi_c is tunable: 10 -> 5 puts Kc = 10 (A's value) on the edge
        assert c.set("smc_psi_c", 5.0) == FMI2_WARNING
        w = c.warnings()
        assert len(w) == 1 and w[0][1] == "logStatusWarning", w
        assert w[0][2].startswith("fmi2SetReal: ") and "stability edge" in w[0][2], w
        assert c.step(1e-3) == FMI2_OK
        # off the edge again: quiet; inputs never warn
        assert c.set("smc_psi_c", 10.0) == FMI2_OK
        assert c.set("z_pos", 1e-3) == FMI2_OK
        assert c.warnings() == []
    finally:
        c.close()


def test_default_controller_initializes_without_warnings(fmus):
    c = Controller(fmus["EhaController"], {})
    try:
        assert c.exit_status == FMI2_OK
        assert c.warnings() == []
    finally:
        c.close()
