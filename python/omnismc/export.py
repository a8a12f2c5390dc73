"""A scenario's controller for firmware: C initialisers for the C API's settings structs
([`export_c`][omnismc.export.export_c]) and Rust ``const`` items for a ``no_std`` crate
([`export_rust`][omnismc.export.export_rust]).

What is written: the controller (SMC or ASMC-RBF with every setting resolved: ``input_scale =
"auto"`` becomes the operating ranges the scenario's run divides by) and its sliding surface, or
a composition of the sliding-mode family (its surface, reaching law and estimator: Rust
``const``\\ s of ``Surface``, ``Reaching``, ``Estimator``; C's ``OmnismcSlidingModeSettings``), the
robot model (the controller's ``params``), the control period and the actuator limits, the
reference when the target can express it (C: a circle; Rust: a circle, a line or a
figure-eight), and, apart, the simulated robot and run (the true ``plant_params``, ``dt``,
``t_end``, the start, the software-in-the-loop fields), for a software-in-the-loop check such as
``examples/c/firmware_sil.c``. A comment names the source scenario and the package version.

Every value is exact: written as the shortest decimal that reads back as the same double
(Python's ``repr(float)``), so the exported controller in ``double`` (``f64``) is the
scenario's own, bit for bit. A scenario whose controller the target cannot express is refused
with [`omnismc.ParameterError`][omnismc.errors.ParameterError] naming what.
"""

from __future__ import annotations

from ._api import Scenario as Scenario
from ._export_c import export_c
from ._export_rust import export_rust
from ._export_spec import C_REFERENCES as C_REFERENCES
from ._export_spec import C_SETTINGS as C_SETTINGS
from ._export_spec import NOT_REPRODUCED as NOT_REPRODUCED
from ._export_spec import RUST_REFERENCES as RUST_REFERENCES
from ._export_spec import _Spec as _Spec
from ._export_spec import num

__all__ = ["export_c", "export_rust", "num"]
