"""Optional dependencies: one helper that imports a module of an extra, and says how to install
it when it is missing.

>>> from omnismc._extras import require
>>> np = require("plot", "numpy")   # any module: returned as imported
>>> try:
...     require("plot", "xyz")
... except ImportError as e:   # a MissingExtraError
...     print(e)
xyz is not installed: pip install xyz (or, in a source checkout of omnismc, pip install '.[plot]')

Every optional import of the package goes through `require` (or `optional` for what
can be done without, such as a progress bar), so that the message, the extra and the pip commands
are the same everywhere. The message names the missing package itself (``pip install
matplotlib``) and the extra as a source checkout installs it (``pip install '.[plot]'``):
omnismc is not on PyPI, so the requirement ``omnismc[plot]`` would fail, or install whatever
someone registered under that name. The extras are those of ``pyproject.toml`` (`EXTRAS`).
"""

from __future__ import annotations

import importlib
import warnings
from types import ModuleType
from typing import Dict, Optional, Set, Tuple

from .errors import user_stacklevel

#: What each extra of ``pyproject.toml`` is for (the modules the package imports from it).
EXTRAS: Dict[str, str] = {
    "plot": "figures and animations (matplotlib; pillow writes GIFs)",
    "pandas": "results as DataFrames (pandas)",
    "tune": "omnismc.tune (scipy's differential evolution, cmaes) and omnismc.identify (scipy, threadpoolctl)",
    "gym": "omnismc.envs, the gymnasium environment (gymnasium)",
    "control": "omnismc.interop, the plant as a python-control system (control)",
    "progress": "progress bars (tqdm)",
    "dask": "Monte Carlo on a dask cluster, with a progress bar (dask, tqdm)",
    "ros": "ROS 2 bags in omnismc.logs (rosbags: sqlite3 and MCAP, no ROS installation)",
    "toml": "scenario files on Python < 3.11 (tomli)",
    "all": "every optional dependency",
}


#: The pip requirement of a module whose package is named otherwise (the rest: the module's name).
PACKAGES: Dict[str, str] = {"dask": "dask[distributed]", "distributed": "dask[distributed]", "PIL": "pillow"}


def _pip(requirement: str) -> str:
    """``pip install`` of ``requirement``, quoted for a shell when it holds brackets."""
    return f"pip install '{requirement}'" if "[" in requirement else f"pip install {requirement}"


class MissingExtraError(ImportError):
    """An optional dependency is not installed (an ``ImportError``).

    Parameters
    ----------
    module : str
        The missing module (``name``, as for any ``ImportError``).
    extra : str
        The extra that brings it (``extra``).
    feature : str, optional
        What needs it, e.g. ``"SimResult.to_pandas()"``.

    Attributes
    ----------
    extra : str
        The extra that brings the module.
    command : str
        The pip command that installs the missing package itself (``pip install matplotlib``).
    checkout_command : str
        The one that installs the extra from a source checkout of omnismc
        (``pip install '.[plot]'``): omnismc is not on PyPI.
    """

    def __init__(self, module: str, extra: str, feature: Optional[str] = None) -> None:
        self.extra = extra
        self.command = _pip(PACKAGES.get(module, module))
        self.checkout_command = command(extra)
        what = f"{feature} needs {module}, which" if feature else module
        super().__init__(
            f"{what} is not installed: {self.command} (or, in a source checkout of omnismc, {self.checkout_command})",
            name=module,
        )


def command(extra: str) -> str:
    """The pip command that installs ``extra`` from a source checkout of omnismc (its folder the
    current one): ``pip install '.[plot]'``."""
    return _pip(f".[{extra}]")


def require(extra: str, module: str, feature: Optional[str] = None) -> ModuleType:
    """``module`` imported, or `MissingExtraError` (an ``ImportError``) naming the pip
    command that installs it and ``extra``; ``feature`` names what needs it (e.g.
    ``"SimResult.to_pandas()"``). The top-level package is imported first, so that a missing
    one is found even when its submodules were imported before."""
    if extra not in EXTRAS:
        raise ValueError(f"unknown extra {extra!r}: expected one of {list(EXTRAS)}")
    top = module.split(".")[0]
    try:
        importlib.import_module(top)
        return importlib.import_module(module)
    except ImportError as e:
        raise MissingExtraError(module if top == module else top, extra, feature) from e


_told: Set[Tuple[str, str]] = set()


class ExtraWarning(UserWarning):
    """Something optional was skipped because its extra is not installed (said once per
    process and module)."""


def optional(extra: str, module: str, feature: str) -> Optional[ModuleType]:
    """``module`` imported, or None when it is missing: ``feature`` is then done without, and an
    `ExtraWarning` says once which extra brings it (e.g. a progress bar without tqdm)."""
    try:
        return require(extra, module)
    except MissingExtraError as e:
        if (extra, module) not in _told:
            _told.add((extra, module))
            warnings.warn(f"{feature} skipped: {e}", ExtraWarning, stacklevel=user_stacklevel())
        return None


__all__ = ["EXTRAS", "PACKAGES", "MissingExtraError", "ExtraWarning", "command", "require", "optional"]
