"""Studies built on the library: the paper's claims (:mod:`.paper`) and robustness beyond the
paper (:mod:`.robustness`), software in the loop (:mod:`.firmware`). They use only the public API; their figures are in
:mod:`omnismc.plotting`."""

from .firmware import FirmwareReport, firmware_study
from .paper import PaperReport, validate_paper
from .robustness import RobustnessReport, robustness_study, switching_study, switching_table

__all__ = [
    "FirmwareReport",
    "firmware_study",
    "PaperReport",
    "validate_paper",
    "RobustnessReport",
    "robustness_study",
    "switching_study",
    "switching_table",
]
