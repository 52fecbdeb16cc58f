//! The plain Rust interface a model implements to become an FMU. It sees its
//! variables as a typed struct and never an FMI call, state or status: the
//! runtime (`instance/`) has already checked every access and argument.

use super::log_categories::{CATEGORY_COUNT, LogCategory};
use super::state::{StateError, StateReader, StateWriter};
use super::variables::{Capabilities, VariableStore};

/// Identity of a model, generated from its declaration.
#[derive(Clone, Copy, Debug)]
pub struct ModelInfo {
    pub model_identifier: &'static str,
    pub guid: &'static str,
    pub model_description_xml: &'static str,
    /// documentation/index.html of the FMU.
    pub documentation_html: &'static str,
    pub capabilities: Capabilities,
}

/// Collects what a model reports during a step, each message under its
/// category (`logEvents` for events such as branch switches,
/// `logRangeWarnings` for excursions from the valid range); messages are only
/// built when their category is on, and the runtime logs them with status
/// fmi2OK once the step is committed.
#[derive(Default)]
pub struct Events {
    enabled: [bool; CATEGORY_COUNT],
    messages: Vec<(LogCategory, String)>,
}

impl Events {
    /// Every category on, or every one off.
    pub fn new(enabled: bool) -> Self {
        Self {
            enabled: [enabled; CATEGORY_COUNT],
            messages: Vec::new(),
        }
    }
    /// A model event, under `logEvents`.
    pub fn record(&mut self, message: impl FnOnce() -> String) {
        self.record_under(LogCategory::Events, message);
    }
    pub fn record_under(&mut self, category: LogCategory, message: impl FnOnce() -> String) {
        if self.enabled[category as usize] {
            self.messages.push((category, message()));
        }
    }
    pub fn messages(&self) -> &[(LogCategory, String)] {
        &self.messages
    }
    /// Empty again, for the next step, keeping the messages' array.
    #[inline]
    pub(crate) fn restart(&mut self, enabled: &[bool; CATEGORY_COUNT]) {
        self.enabled = *enabled;
        self.messages.clear();
    }
}

pub trait Model: Send + 'static {
    type Variables: VariableStore;
    const INFO: ModelInfo;

    /// Hidden state at instantiation (and after fmi2Reset).
    fn new() -> Self;

    /// Checks the parameters once they are final (leaving initialization mode);
    /// an `Err` explains which value is unusable.
    fn exit_initialization(&mut self, vars: &Self::Variables, time: f64) -> Result<(), String>;

    /// Computes every calculated variable (the generated `Calculated`) from
    /// the inputs and parameters in `vars` and the hidden state at `time`; the
    /// runtime stores them if every Real is finite. It is called again
    /// whenever an input changes, so it must not change the committed state.
    fn calculate(
        &self,
        vars: &Self::Variables,
        time: f64,
    ) -> Result<<Self::Variables as VariableStore>::Calculated, String>;

    /// Advances the hidden state from `time` to `time + h`, the inputs in
    /// `vars` being those at `time`.
    fn do_step(
        &mut self,
        vars: &Self::Variables,
        time: f64,
        h: f64,
        events: &mut Events,
    ) -> Result<(), String>;

    /// First time derivative of the Real input at `index`, for the step that
    /// starts at the current communication point.
    fn set_input_derivative(&mut self, index: usize, value: f64) -> Result<(), String> {
        let _ = (index, value);
        Err("this model does not interpolate inputs".into())
    }

    /// `∂output/∂input` for each `(output, input)` pair at the current
    /// communication point, discrete state (such as a hysteresis branch) held,
    /// written to `partials` (one slot per pair, in order). The runtime asks
    /// only for pairs where the declaration's `depends_on` lists the input,
    /// all of one call at once (so the model evaluates its sensitivities
    /// once), and only when the model declares `providesDirectionalDerivative`.
    /// The runtime owns `partials` and reuses it from call to call, so the
    /// call allocates nothing.
    fn output_partials_into(
        &self,
        vars: &Self::Variables,
        time: f64,
        pairs: &[(usize, usize)],
        partials: &mut [f64],
    ) -> Result<(), String> {
        let _ = (vars, time, pairs, partials);
        Err("this model gives no directional derivatives".into())
    }

    /// First time derivatives of the Real outputs at `outputs` at the current
    /// communication point, the inputs following the derivatives set for them,
    /// written to `rates` (one slot per output, in order). Asked only when the
    /// model declares `maxOutputDerivativeOrder >= 1`. The runtime owns
    /// `rates` and reuses it.
    fn output_derivatives_into(
        &self,
        vars: &Self::Variables,
        time: f64,
        outputs: &[usize],
        rates: &mut [f64],
    ) -> Result<(), String> {
        let _ = (vars, time, outputs, rates);
        Err("this model gives no output derivatives".into())
    }

    /// Writes the hidden state (the variables are saved by the runtime).
    fn save(&self, out: &mut StateWriter);

    /// Reads what `save` wrote.
    fn restore(&mut self, input: &mut StateReader) -> Result<(), StateError>;
}
