//! The FMI 2.0 Co-Simulation face of the generic layer: the C ABI
//! (`types`, `exports`) and modelDescription.xml 2.0 (`model_description`).

pub mod exports;
pub mod model_description;
pub mod state_table;
pub mod status_kinds;
pub mod types;

pub use model_description::model_description_xml;
