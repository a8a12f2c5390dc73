import signal

import numpy as np
import pytest

# A suite started in the background of a shell without job control (`bash -c 'pytest &'`) has
# SIGINT ignored, and an ignored signal stays ignored across exec: the Ctrl-C tests' subprocesses
# would never see their SIGINT. A handler is reset to the default at exec, so this one gives
# every subprocess Python's own KeyboardInterrupt again (and lets Ctrl-C stop the suite).
if signal.getsignal(signal.SIGINT) == signal.SIG_IGN:
    signal.signal(signal.SIGINT, signal.default_int_handler)


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(20261212)
