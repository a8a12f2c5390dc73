""".github/workflows/release.yml (from `maturin generate-ci github`): the abi3 wheels of each platform and the sdist,
each wheel installed where no Rust exists, published on tags only; .ci/wheel-without-rust.sh, which it and .ci/run
call, refuses a PATH that still holds cargo."""

import shutil
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
WORKFLOW = ROOT / ".github" / "workflows" / "release.yml"
SMOKE = ROOT / ".ci" / "wheel-without-rust.sh"


@pytest.fixture(scope="module")
def workflow():
    yaml = pytest.importorskip("yaml")
    return yaml.safe_load(WORKFLOW.read_text())


def _builds(job):
    return [s for s in job["steps"] if str(s.get("uses", "")).startswith("PyO3/maturin-action@")]


def test_every_platform_s_abi3_wheel_and_the_sdist_are_built(workflow):
    jobs = workflow["jobs"]
    targets = {
        name: [p["target"] for p in jobs[name]["strategy"]["matrix"]["platform"]]
        for name in ("linux", "windows", "macos")
    }
    assert (
        {"x86_64", "aarch64"} <= set(targets["linux"])
        and targets["windows"]
        and set(targets["macos"])
        == {
            "x86_64",
            "aarch64",
        }
    )
    assert _builds(jobs["linux"])[0]["with"]["manylinux"] == "auto"
    for name in ("linux", "windows", "macos"):
        (build,) = _builds(jobs[name])  # one abi3 wheel: no interpreter matrix, no free-threaded build
        assert build["with"]["args"].startswith("--release") and " -i " not in build["with"]["args"]
        assert any(s.get("run", "").startswith(".ci/wheel-without-rust.sh") for s in jobs[name]["steps"]), name
    assert _builds(jobs["sdist"])[0]["with"]["command"] == "sdist"
    # pyproject's abi3 promise: the extension is built for pyo3's abi3-py39.
    assert 'features = ["abi3-py39"]' in (ROOT / "Cargo.toml").read_text()


def test_it_publishes_on_tags_only(workflow):
    on = workflow[True] if True in workflow else workflow["on"]  # YAML 1.1 reads the key `on` as true
    assert set(on) == {"push", "workflow_dispatch"} and set(on["push"]) == {"tags"}
    publishing = [
        name for name, job in workflow["jobs"].items() if job.get("permissions", {}).get("contents") == "write"
    ]
    assert publishing == ["release"]
    release = workflow["jobs"]["release"]
    assert release["if"] == "${{ startsWith(github.ref, 'refs/tags/') }}"
    assert set(release["needs"]) == {"linux", "windows", "macos", "sdist"}
    assert workflow["permissions"] == {"contents": "read"}


@pytest.mark.skipif(shutil.which("bash") is None, reason="bash")
def test_the_smoke_test_refuses_a_folder_without_one_wheel_before_making_a_venv(tmp_path):
    out = subprocess.run(["bash", str(SMOKE), str(tmp_path)], capture_output=True, text=True)
    assert out.returncode == 1 and "holds" in out.stderr and "omnismc wheels, not one" in out.stderr
