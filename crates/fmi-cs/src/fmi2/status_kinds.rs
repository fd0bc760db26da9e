//! fmi2GetStatus and friends, and fmi2CancelStep (FMI 2.0 section 4.2.3):
//! FMI 2.0 only, so they live in this face, on the shared instance.

use crate::instance::Instance;
use crate::state_machine::LIVE;

use super::state_table::TABLE;
use super::types::*;

impl Instance {
    // ----- status -----------------------------------------------------------

    /// A status this FMU cannot provide: fmi2Discard, which FMI 2.0 section
    /// 2.1.3 prescribes for "the slave is not able to return the required
    /// status information" (fmi2Error would end the instance over a query).
    #[allow(non_upper_case_globals)] // the standard's constant names
    fn status_unavailable(&self, func: &str, kind: fmi2StatusKind) -> fmi2Status {
        let why = match kind {
            fmi2DoStepStatus | fmi2PendingStatus => {
                "is only available while an asynchronous fmi2DoStep is pending, and this FMU never returns fmi2Pending"
            }
            fmi2LastSuccessfulTime => "is a Real status; use fmi2GetRealStatus",
            fmi2Terminated => "is a Boolean status; use fmi2GetBooleanStatus",
            _ => "is not a status kind of FMI 2.0",
        };
        self.log.log(
            fmi2Discard,
            &format!("{func}: status kind {} ({}) {why}", kind.name(), kind.0),
        );
        fmi2Discard
    }

    pub fn get_status(
        &self,
        func: &str,
        kind: fmi2StatusKind,
        out: Option<&mut fmi2Status>,
    ) -> fmi2Status {
        if let Err(s) = self.check(func, TABLE.get_status) {
            return s;
        }
        if out.is_none() {
            return self.error(func, "value must not be NULL");
        }
        self.status_unavailable(func, kind)
    }

    pub fn get_real_status(
        &self,
        func: &str,
        kind: fmi2StatusKind,
        out: Option<&mut f64>,
    ) -> fmi2Status {
        if let Err(s) = self.check(func, TABLE.get_status) {
            return s;
        }
        let Some(out) = out else {
            return self.error(func, "value must not be NULL");
        };
        if kind == fmi2LastSuccessfulTime {
            *out = self.fields.last_successful_time;
            fmi2OK
        } else {
            self.status_unavailable(func, kind)
        }
    }

    pub fn get_integer_status(
        &self,
        func: &str,
        kind: fmi2StatusKind,
        out: Option<&mut fmi2Integer>,
    ) -> fmi2Status {
        if let Err(s) = self.check(func, TABLE.get_status) {
            return s;
        }
        if out.is_none() {
            return self.error(func, "value must not be NULL");
        }
        self.status_unavailable(func, kind)
    }

    pub fn get_boolean_status(
        &self,
        func: &str,
        kind: fmi2StatusKind,
        out: Option<&mut fmi2Boolean>,
    ) -> fmi2Status {
        if let Err(s) = self.check(func, TABLE.get_status) {
            return s;
        }
        let Some(out) = out else {
            return self.error(func, "value must not be NULL");
        };
        if kind == fmi2Terminated {
            *out = if self.fields.terminated {
                fmi2True
            } else {
                fmi2False
            };
            fmi2OK
        } else {
            self.status_unavailable(func, kind)
        }
    }

    pub fn get_string_status(
        &self,
        func: &str,
        kind: fmi2StatusKind,
        out: Option<&mut fmi2String>,
    ) -> fmi2Status {
        if let Err(s) = self.check(func, TABLE.get_status) {
            return s;
        }
        if out.is_none() {
            return self.error(func, "value must not be NULL");
        }
        self.status_unavailable(func, kind)
    }

    pub fn cancel_step(&self, func: &str) -> fmi2Status {
        // Only the Fatal check: CancelStep is illegal in every state we have.
        if let Err(s) = self.check(func, LIVE) {
            return s;
        }
        self.error(
            func,
            &format!(
                "illegal call sequence in state {}: no asynchronous step is in progress (fmi2DoStep never returns fmi2Pending)",
                self.fields.state.name()
            ),
        )
    }
}
