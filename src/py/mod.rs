//! PyO3 bindings, built by maturin as `omnismc._core`. Thin: scenarios, validation, physics
//! and runs live in the core; this module converts values and maps errors (`errors`), and
//! exposes the robot's parameters (`params`), the plant (`plant`), the scenario (`scenario`) and the runs (`run`).

mod arrays;
mod convert;
mod detach;
mod errors;
mod firmware;
mod params;
mod plant;
mod run;
mod scenario;
mod step;
mod user;

use pyo3::prelude::*;

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    // Load numpy's C API now: loaded lazily, its first use could meet a pending KeyboardInterrupt
    // and fail inside rust-numpy (a panic).
    let _ = numpy::PyArray1::<f64>::zeros(m.py(), 0, false);
    errors::load(m.py())?;
    m.add_class::<params::RobotParams>()?;
    m.add_class::<plant::Plant>()?;
    m.add_class::<scenario::Scenario>()?;
    m.add_class::<user::ReferenceSample>()?;
    m.add_class::<step::Stepper>()?;
    m.add_class::<firmware::FirmwareLoop>()?;
    m.add_function(pyo3::wrap_pyfunction!(params::_robot_params, m)?)?;
    m.add_function(pyo3::wrap_pyfunction!(errors::_sample_error, m)?)?;
    m.add("_ERRORS", errors::CLASSES.to_vec())?;
    run::register(m)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("LANES", crate::lanes::LANES)?;
    m.add("PRECISIONS", crate::scenario::Precision::NAMES.to_vec())?;
    m.add("LANES_ISAS", crate::scenario::Isa::NAMES.to_vec())?;
    m.add(
        "ASMC_RBF_FIELDS",
        crate::controller::AsmcRbfSettings::<f64>::table_fields().to_vec(),
    )?;
    Ok(())
}
