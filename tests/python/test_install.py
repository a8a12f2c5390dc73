"""capi/install.sh: a prefix its pkg-config file cannot hold is refused before anything is built or
written; a plain one is written so that pkg-config reads it back."""

import shutil
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
INSTALL = ROOT / "capi" / "install.sh"


def _install(*args):
    return subprocess.run(["bash", str(INSTALL), *args], capture_output=True, text=True, timeout=1800)


# Found by hostile passes: a prefix with a space, `#` or a non-ASCII letter wrote a broken omnismc.pc, and
# returned 0.
@pytest.mark.parametrize(
    "prefix",
    [
        "/opt/my robot",
        "/opt/robot#2",
        "/opt/$HOME",
        "/opt/a\\b",
        "/opt/it's",
        '/opt/"q"',
        "/opt/a\tb",
        "/opt/a\nb",
        # pkg-config escapes each non-ASCII byte, so a .pc with one gives paths that do not exist.
        "/opt/pré",
        "/opt/a\u00a0b",
    ],
)
def test_a_prefix_omnismc_pc_cannot_hold_is_refused_before_anything_is_written(prefix, tmp_path):
    stage = tmp_path / "stage"
    out = _install("--prefix", prefix, "--destdir", str(stage))
    assert out.returncode == 2, out.stdout + out.stderr
    assert "--prefix" in out.stderr and "omnismc.pc cannot hold" in out.stderr
    # Refused before the build (no cargo output) and before any file.
    assert "Compiling" not in out.stderr and "Finished" not in out.stderr
    assert not stage.exists()


@pytest.mark.skipif(shutil.which("cargo") is None or shutil.which("pkg-config") is None, reason="cargo, pkg-config")
def test_a_plain_prefix_gives_a_pc_file_pkg_config_reads_back(tmp_path):
    stage = tmp_path / "stage"
    prefix = "/opt/omnismc-robot_1.0+x"
    out = _install("--prefix", prefix, "--destdir", str(stage))
    assert out.returncode == 0, out.stdout + out.stderr
    pc = stage / prefix.lstrip("/") / "lib" / "pkgconfig"
    env = {"PKG_CONFIG_PATH": str(pc), "PATH": "/usr/bin:/bin"}

    def ask(*a):
        r = subprocess.run(["pkg-config", *a, "omnismc"], capture_output=True, text=True, env=env)
        assert r.returncode == 0, r.stderr
        return r.stdout.strip()

    assert ask("--variable=prefix") == prefix
    assert ask("--cflags") == f"-I{prefix}/include"
    assert ask("--libs") == f"-L{prefix}/lib -lomnismc"
