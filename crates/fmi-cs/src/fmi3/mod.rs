//! The FMI 3.0 Co-Simulation face of the generic layer: the C ABI
//! (`types`, `exports`), its calling-sequence table (`state_table`) and
//! modelDescription.xml 3.0 (`model_description`).

pub mod exports;
pub mod model_description;
pub mod state_table;
pub mod types;
