//! What a model must provide to be exported through the generic FMI 2.0
//! Co-Simulation layer. Nothing here knows what the model computes.

/// FMI 2.0 base types this layer exports (String variables are not used).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum VarType {
    Real,
    Integer,
    Boolean,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Causality {
    Parameter,
    Input,
    Output,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Variability {
    /// Parameter frozen after initialisation.
    Fixed,
    /// Parameter that may be set in StepComplete, between steps.
    Tunable,
    /// Changes only at communication points / sample instants.
    Discrete,
    /// Real signal, continuous in time.
    Continuous,
}

/// One row of a model's variable table. Start values are not stored here:
/// they are read from a freshly instantiated model, so the table and the
/// model's defaults cannot disagree.
#[derive(Clone, Debug, PartialEq)]
pub struct Variable {
    pub name: String,
    pub vr: u32,
    pub ty: VarType,
    pub causality: Causality,
    pub variability: Variability,
    /// SI unit symbol, empty for none.
    pub unit: &'static str,
    pub description: String,
}

/// How a failed step is reported to the importer.
#[derive(Clone, Debug, PartialEq)]
pub enum StepError {
    /// fmi2Discard: the model cannot continue (e.g. the loop diverged);
    /// the layer sets Terminated = true and keeps LastSuccessfulTime.
    Discard(String),
    /// fmi2Error: the instance may only be reset, terminated or freed.
    Error(String),
}

/// A model instance as the layer sees it. The layer has already checked
/// the FMI state, the value reference, its type and whether this variable
/// may be set now; the model only validates values.
pub trait Model: Send {
    fn get_real(&self, vr: u32) -> f64;
    fn get_integer(&self, vr: u32) -> i32;
    fn get_boolean(&self, vr: u32) -> bool;
    /// Return Err with a message naming the variable for an unacceptable value.
    fn set_real(&mut self, vr: u32, value: f64) -> Result<(), String>;
    fn set_integer(&mut self, vr: u32, value: i32) -> Result<(), String>;
    fn set_boolean(&mut self, vr: u32, value: bool) -> Result<(), String>;
    /// The current values of the model's input and output variables (all
    /// Real), in the order of the variable table: what the per-step Get and
    /// Set read and write directly (`fmi::access`), without a call per
    /// value. A model that provides them keeps them current: the outputs
    /// after every change of its state, the inputs as set. The default, no
    /// signals, sends every Get and Set through the scalar methods.
    fn signals(&self) -> &[f64] {
        &[]
    }
    /// The same, writable. The layer writes only input positions and only
    /// finite values (a Real input accepts any finite value); every other
    /// value goes through `set_real`, which may refuse it.
    fn signals_mut(&mut self) -> &mut [f64] {
        &mut []
    }
    /// Validate all parameters together, build the numerical objects and
    /// compute the outputs at `start_time`.
    fn exit_initialization(&mut self, start_time: f64) -> Result<(), String>;
    /// Advance from communication point `t` by `h > 0` (already checked).
    fn do_step(&mut self, t: f64, h: f64) -> Result<(), StepError>;
    /// A deep copy, for fmi2GetFMUstate.
    fn clone_box(&self) -> Box<dyn Model>;
    /// Append the full model state (parameters included) to `out`.
    fn serialize(&self, out: &mut Vec<u8>) -> Result<(), String>;
    /// Replace the model state by one produced by `serialize` of the same model.
    fn deserialize(&mut self, bytes: &[u8]) -> Result<(), String>;
    /// Warnings collected since the last call (drained), e.g. a parameter
    /// combination that is accepted but doubtful. The layer logs each one
    /// with fmi2Warning (category logStatusWarning) after
    /// fmi2ExitInitializationMode and after a successful Set* of a tunable
    /// parameter, and then returns fmi2Warning. Must not allocate when there
    /// is nothing to report (`Vec::new()` does not).
    fn take_warnings(&mut self) -> Vec<String> {
        Vec::new()
    }
    /// A notice of a change of the model's mode during the last doStep
    /// (e.g. an estimate switching), logged by the layer with fmi2OK in
    /// logEvents. Must not allocate when there is none.
    fn take_notice(&mut self) -> Option<String> {
        None
    }
    /// A change of the model's fault status during the last doStep, logged
    /// by the layer with fmi2OK in logFaults. `wanted`: whether that
    /// category is on; when it is not, the change is dropped unformatted
    /// (no allocation).
    fn take_fault_notice(&mut self, _wanted: bool) -> Option<String> {
        None
    }
}

/// Static description of one exported model.
pub struct ModelInfo {
    pub model_identifier: &'static str,
    pub model_name: &'static str,
    pub description: &'static str,
    /// The variable table (built once, never freed).
    pub variables: fn() -> &'static [Variable],
    /// A model with every variable at its start value.
    pub instantiate: fn() -> Box<dyn Model>,
    /// Default experiment step size, seconds.
    pub default_step_size: f64,
    /// Default experiment stop time, seconds.
    pub default_stop_time: f64,
}
