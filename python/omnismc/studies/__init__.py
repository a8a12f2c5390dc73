"""Studies built on the library: the paper's claims (`.paper`) and robustness beyond the
paper (`.robustness`), software in the loop ([`.firmware`][omnismc.studies.firmware]). Each runs through the public
API and draws its figures beside it, with the package's figure helpers (``omnismc._figure``);
[`omnismc.plotting`][omnismc.plotting] gathers them with every other figure."""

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
