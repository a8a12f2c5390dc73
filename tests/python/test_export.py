"""Export for firmware: C headers that compile as strict C11 and reproduce the Python run bit for bit
through the C API, Rust modules current with their scenario files, refusals naming what."""

import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

import omnismc
from omnismc.export import _Spec, export_c, export_rust, num
from omnismc.files import load_scenario

ROOT = Path(__file__).resolve().parents[2]
STRICT = ["-std=c11", "-Wall", "-Wextra", "-Werror", "-pedantic"]


def _cc():
    return shutil.which("cc") or shutil.which("gcc")


@pytest.fixture(scope="module")
def c_library():
    """The C API's static library: ``OMNISMC_C_LIB`` when set, else the workspace's release build
    (built here if needed: a no-op after ``examples/c/check.sh``)."""
    if _cc() is None:
        pytest.skip("no C compiler")
    given = os.environ.get("OMNISMC_C_LIB")
    if given:
        return Path(given)
    if shutil.which("cargo") is None:
        pytest.skip("no cargo to build the C API")
    subprocess.run(["cargo", "build", "--quiet", "--release", "-p", "omnismc-capi", "--lib"], cwd=ROOT, check=True)
    return ROOT / "target" / "release" / "libomnismc_capi.a"


def _compile(header_text, library, tmp_path, name="sil"):
    folder = tmp_path / name
    folder.mkdir()
    (folder / "settings.h").write_text(header_text)
    exe = folder / "firmware_sil"
    out = subprocess.run(
        [
            _cc(),
            *STRICT,
            "-I",
            str(ROOT / "include"),
            "-I",
            str(folder),
            str(ROOT / "examples" / "c" / "firmware_sil.c"),
            str(library),
            "-lm",
            "-lpthread",
            "-ldl",
            "-o",
            str(exe),
        ],
        capture_output=True,
        text=True,
    )
    assert out.returncode == 0, out.stderr
    return exe


def _run(exe):
    out = subprocess.run([str(exe)], capture_output=True, text=True)
    return out.returncode, out.stdout, out.stderr


def _figures(stdout):
    values = dict(re.findall(r"steady-state (error|yaw error): (\S+)", stdout))
    return float(values["error"]), float(values["yaw error"])


SCENARIOS = {
    "paper ASMC-RBF": lambda: omnismc.paper_scenario("asmc_rbf", t_end=2.5),
    "normalised, limited, awkward gains": lambda: omnismc.paper_scenario(
        "asmc_rbf_normalized",
        t_end=2.5,
        input_limit=120.0,
        control_period=5e-4,
        surface={"lambda": [0.1 + 0.2, 25.0, 58.0], "eta": [20.0 / 3.0, 20.0, 20.0]},
    ),
    "SMC, tanh, rate limit": lambda: omnismc.paper_scenario(
        "smc",
        t_end=2.5,
        surface={"switching": {"tanh": 0.02}},
        rate_limit=5000.0,
        input_limit=80.0,
        plant_params=omnismc.RobotParams().scaled(mass=1.2, wheel_friction=1.3).to_dict(),
    ),
    "SMC without a model": lambda: omnismc.paper_scenario(
        "smc_no_model", t_end=2.5, initial_state=[0.25, 0.05, 0.1, 0, 0, 0]
    ),
    "firmware operating point": lambda: omnismc.paper_scenario(
        "asmc_rbf_normalized",
        t_end=2.5,
        control_period=1e-3,
        compute_delay=1e-3,
        encoder_resolution=4096,
        heading_wrap=True,
        input_limit=300.0,
        pwm_resolution=1000,
    ),
}


@pytest.mark.parametrize("name", list(SCENARIOS))
def test_the_exported_header_reproduces_the_python_run_bit_for_bit(name, c_library, tmp_path):
    scenario = SCENARIOS[name]()
    exe = _compile(export_c(scenario), c_library, tmp_path)
    code, stdout, stderr = _run(exe)
    assert code == 0, stderr
    error, yaw = _figures(stdout)
    m = omnismc.simulate_metrics(scenario)
    assert error == m.steady_state_error, (name, error, m.steady_state_error)
    assert yaw == m.steady_state_yaw_error


def test_values_are_exact_and_refusals_name_what(c_library, tmp_path):
    sc = omnismc.paper_scenario("smc", surface={"lambda": [0.1 + 0.2, 1 / 3, 58.0]})
    text = export_c(sc)
    assert "{0.30000000000000004, 0.3333333333333333, 58.0}" in text
    assert num(1e-5) == "1e-05" and num(25) == "25.0" and num(-0.0) == "-0.0"
    eight = sc.replace(reference={"figure_eight": {"width": 1.0, "height": 1.0, "frequency": 0.1, "yaw_rate": 0.5}})
    with pytest.raises(omnismc.ParameterError, match="circles only") as e:
        export_c(eight)
    assert e.value.field == "reference.figure_eight"
    # Without the reference it exports; its loop says it cannot reproduce the run.
    text = export_c(eight, reference=False)
    assert "#define OMNISMC_SIM_REPRODUCIBLE 0" in text and "omnismc_settings_circle" not in text
    rust = export_rust(eight)
    assert "FigureEight::new" in rust
    way = sc.replace(reference={"waypoints": {"times": [0.0, 1.0], "points": [[0, 0, 0], [1, 0, 0]]}})
    with pytest.raises(omnismc.ParameterError) as e:
        export_rust(way)
    assert e.value.field == "reference.waypoints"
    noisy = export_c(omnismc.paper_scenario("smc", scenario="noise"))
    assert "#define OMNISMC_SIM_REPRODUCIBLE 0" in noisy and "noise" in noisy
    code, _, stderr = _run(_compile(noisy, c_library, tmp_path))
    assert code == 3 and "does not model" in stderr
    with pytest.raises(omnismc.ParameterError):
        export_c("nominal")


def test_a_controller_the_c_api_cannot_express_is_refused(monkeypatch):
    sc = omnismc.paper_scenario("asmc_rbf")
    d = sc.to_dict()

    class Fake:
        """A scenario whose controller has a setting the C structs do not hold, or another kind."""

        def __init__(self, controller):
            self.controller = controller

        def to_dict(self):
            return {**d, "controller": self.controller}

        start_state = sc.start_state

        def input_ranges(self):
            return sc.input_ranges()

    monkeypatch.setattr("omnismc._export_spec.Scenario", Fake)
    extra = {"asmc_rbf": {**d["controller"]["asmc_rbf"], "dead_zone": 0.1}}
    with pytest.raises(omnismc.ParameterError, match="have no dead_zone") as e:
        _Spec(Fake(extra), "c", True)
    assert e.value.field == "controller.asmc_rbf.dead_zone"
    with pytest.raises(omnismc.ParameterError, match="no mpc controller") as e:
        _Spec(Fake({"mpc": {}}), "c", True)
    assert e.value.field == "controller.mpc"


def test_the_committed_exports_are_current():
    """examples/c/exported/settings.h and examples/nostd/src/settings*.rs (the family's composition among
    them) are their scenario files exported
    now (OMNISMC_BLESS=1 rewrites them)."""
    targets = [
        ("examples/scenarios/firmware_export.toml", "examples/c/exported/settings.h", export_c),
        ("examples/scenarios/firmware_export.toml", "examples/nostd/src/settings.rs", export_rust),
        ("examples/scenarios/firmware_export_smc.toml", "examples/nostd/src/settings_smc.rs", export_rust),
        ("examples/scenarios/firmware_export_family.toml", "examples/nostd/src/settings_family.rs", export_rust),
    ]
    for source, target, export in targets:
        scenario, _ = load_scenario(ROOT / source)
        text = export(scenario, source=source)
        path = ROOT / target
        if os.environ.get("OMNISMC_BLESS"):
            path.write_text(text)
        assert path.read_text() == text, f"{target} is stale: OMNISMC_BLESS=1 python -m pytest {__file__}"


def test_the_committed_header_compiles_and_tracks(c_library, tmp_path):
    scenario, _ = load_scenario(ROOT / "examples/scenarios/firmware_export.toml")
    code, stdout, stderr = _run(_compile((ROOT / "examples/c/exported/settings.h").read_text(), c_library, tmp_path))
    assert code == 0, stderr
    assert _figures(stdout)[0] == omnismc.simulate_metrics(scenario).steady_state_error


def test_the_command_line(tmp_path):
    out = tmp_path / "settings.h"
    src = ROOT / "examples/scenarios/firmware_export.toml"

    def run(*a):
        return subprocess.run([sys.executable, "-m", "omnismc", "export", *a], capture_output=True, text=True)

    r = run("c", str(src), "--out", str(out))
    assert r.returncode == 0, r.stderr
    scenario, _ = load_scenario(src)
    assert out.read_text() == export_c(scenario, source=str(src))
    r = run("rust", str(src))
    assert r.returncode == 0 and r.stdout == export_rust(scenario, source=str(src))
    family = ROOT / "examples/scenarios/firmware_export_family.toml"
    for language, export in (("rust", export_rust), ("c", export_c)):
        r = run(language, str(family))
        assert r.returncode == 0 and r.stdout == export(load_scenario(family)[0], source=str(family)), r.stderr
    r = run("c", str(ROOT / "examples/scenarios/smc_line_short.toml"))
    assert (
        r.returncode == 2 and r.stderr.count("\n") == 1 and r.stderr.startswith("error: cannot export reference.line")
    )
    r = run("c", str(ROOT / "examples/scenarios/smc_line_short.toml"), "--no-reference")
    assert r.returncode == 0 and "OMNISMC_SIM_REPRODUCIBLE 0" in r.stdout
    r = run("c", str(tmp_path / "missing.toml"))
    assert r.returncode == 2 and r.stderr.startswith("error:") and r.stderr.count("\n") == 1
    (tmp_path / "folder").mkdir()
    r = run("c", str(src), "--out", str(tmp_path / "folder"))
    assert r.returncode == 2 and r.stderr.startswith("error: cannot write")
    # Nothing half-written: a refused export leaves no file.
    bad = tmp_path / "bad.h"
    r = run("c", str(ROOT / "examples/scenarios/smc_line_short.toml"), "--out", str(bad))
    assert r.returncode == 2 and not bad.exists()
    assert not [p for p in tmp_path.iterdir() if p.name.endswith(".partial")]


def test_the_end_to_end_example_on_a_small_budget(c_library, tmp_path):
    """examples/python/robot_to_firmware.py: log → bag → identify → tune → export → C in the loop;
    it exits 0 only when every stage holds its claim (C equal to Python bit for bit among them)."""
    pytest.importorskip("rosbags")
    out = subprocess.run(
        [
            sys.executable,
            str(ROOT / "examples/python/robot_to_firmware.py"),
            "--budget",
            "small",
            "--c-lib",
            str(c_library),
            "--out",
            str(tmp_path),
        ],
        capture_output=True,
        text=True,
    )
    assert out.returncode == 0, out.stdout + out.stderr
    assert "bit for bit" in out.stdout and out.stdout.count("[ok]") == 4
    assert (tmp_path / "exported" / "settings.h").exists() and (tmp_path / "robot_log" / "metadata.yaml").exists()


def test_a_source_name_cannot_end_the_comment_it_sits_in():
    # Found by a hostile pass: a path with "*/" (or a line break) broke out of the header's comment.
    sc = omnismc.paper_scenario("smc", t_end=0.2)
    for source in ("a*/b.toml", "x.toml\nint evil = 1;", "x.toml */ int evil = 1; /*"):
        c = omnismc.export_c(sc, source=source)
        # The first comment closes where the header's text closes it, after the evil text.
        assert "int evil" not in c[c.index("*/") + 2 :], c[:400]
        rust = omnismc.export_rust(sc, source=source)
        assert "int evil" not in "\n".join(line for line in rust.splitlines() if not line.startswith("//"))


# Found by a hostile pass: "/*" from a scenario name or source path sat in the header's comment,
# and gcc -Wall -Werror refused the file ("/*" within comment).
@pytest.mark.parametrize(
    "text",
    ["a/*b", "x*/y", "x.toml\n#include <stdio.h>", "/*/", "*/*/", "a\0b\x1b[31m\x85\u2028c", "p/**/q"],
)
def test_a_comment_holding_user_text_always_compiles(text, tmp_path):
    if _cc() is None:
        pytest.skip("no C compiler")
    sc = omnismc.paper_scenario("smc", t_end=0.2).replace(name=text)
    for name, source in ((text, None), ("plain", text)):
        header = export_c(sc.replace(name=name), source=source)
        comment = header[: header.index("*/") + 2]
        assert "/*" not in comment[2:] and "\n#" not in comment, comment
        (tmp_path / "settings.h").write_text(header)
        (tmp_path / "use.c").write_text('#include "settings.h"\nint main(void) { return 0; }\n')
        out = subprocess.run(
            [_cc(), "-std=c11", "-Wall", "-Wextra", "-Werror", "-pedantic", f"-I{ROOT / 'include'}", "-c"]
            + [str(tmp_path / "use.c"), "-o", str(tmp_path / "use.o")],
            capture_output=True,
            text=True,
        )
        assert out.returncode == 0, out.stderr


# Found by a hostile pass: export_c(sc, path=123) wrote the file "./123".
@pytest.mark.parametrize("export", [export_c, export_rust])
@pytest.mark.parametrize("bad", [123, b"x.h", "", "  ", 1.5])
def test_a_path_that_is_no_path_is_refused_naming_it(export, bad, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    with pytest.raises(omnismc.ParameterError) as e:
        export(omnismc.paper_scenario("smc", t_end=0.2), path=bad)
    assert e.value.field == "path" and "file path" in str(e.value)
    assert list(tmp_path.iterdir()) == []


def test_a_path_that_cannot_be_written_names_path_and_source_must_be_text(tmp_path) -> None:
    # Found by a hostile pass: the error named "out" (the CLI's option), and source=5 was written.
    sc = omnismc.paper_scenario("smc")
    for export in (export_c, export_rust):
        with pytest.raises(omnismc.ParameterError) as e:
            export(sc, tmp_path)  # a directory
        assert e.value.field == "path"
        with pytest.raises(omnismc.ParameterError) as e:
            export(sc, source=5)
        assert e.value.field == "source"


# ----- The sliding-mode family (issue 35) --------------------------------------------------------

FAMILY = {
    **{name: (lambda name=name: omnismc.paper_scenario(name, t_end=2.5)) for name in omnismc.controller_names()[4:]},
    "eso, limited, awkward gains": lambda: omnismc.paper_scenario("eso_smc", t_end=2.5, input_limit=150.0).replace(
        controller={
            "sliding_mode": {
                "surface": {"linear": {"lambda": [25.0 + 1 / 3, 25.0, 58.0]}},
                "reaching": {
                    "constant": {"eta": [20.0 / 3.0 + 14.0, 20.0, 0.1 + 0.2], "switching": {"saturation": 0.01}}
                },
                "estimator": {"eso": {"bandwidth": [200.0, 1000.0 / 3.0, 200.0]}},
            }
        },
    ),
    "firmware_export_family.toml": lambda: load_scenario(ROOT / "examples/scenarios/firmware_export_family.toml")[0],
    "family_integral_eso.toml": lambda: load_scenario(ROOT / "examples/scenarios/family_integral_eso.toml")[0],
}


def test_the_family_cases_are_the_presets_and_compositions():
    assert len(FAMILY) == 12 and "super_twisting" in FAMILY and "adaptive_gain_smc" in FAMILY
    assert "asmc_rbf_normalized" not in FAMILY


@pytest.mark.parametrize("name", list(FAMILY))
def test_a_family_header_reproduces_the_python_run_bit_for_bit(name, c_library, tmp_path):
    """Every preset and three compositions (every surface, reaching law and estimator, the three
    switchings, an input limit): the exported OmnismcSlidingModeSettings run through the C API
    (examples/c/firmware_sil.c) to the scenario's steady-state errors exactly."""
    scenario = FAMILY[name]()
    text = export_c(scenario)
    assert "#define OMNISMC_SETTINGS_SLIDING_MODE 1" in text and "omnismc_settings_surface" not in text
    code, stdout, stderr = _run(_compile(text, c_library, tmp_path))
    assert code == 0, stderr
    error, yaw = _figures(stdout)
    m = omnismc.simulate_metrics(scenario)
    assert error == m.steady_state_error and yaw == m.steady_state_yaw_error, (name, error, m.steady_state_error)


FIELDS = {
    "surface": ["kind", "lambda[3]", "k_i[3]", "integral_bound[3]", "alpha[3]", "beta[3]", "power", "region"],
    "reaching": ["kind", "eta[3]", "k[3]", "switching", "width", "alpha", "k1[3]", "k2[3]", "integrator_bound[3]"],
    "estimator": ["kind", "bandwidth[3]", "gamma[3]", "decay[3]", "band", "eta_min[3]", "eta_max[3]"],
}


def test_a_presets_header_fills_the_c_settings_as_the_c_apis_preset_field_by_field(c_library, tmp_path):
    """omnismc_settings_sliding_mode() of each preset's scenario equals what
    omnismc_sliding_mode_settings_preset fills, every field of every part (those of the other
    kinds zero in both)."""
    checks = []
    for part, fields in FIELDS.items():
        for f in fields:
            name, n = (f[:-3], 3) if f.endswith("[3]") else (f, 1)
            for i in range(n):
                at = f"{part}.{name}" + (f"[{i}]" if n == 3 else "")
                checks.append(f'    bad += differ("{at}", (double)a.{at}, (double)b.{at});')
    checks.append('    bad += differ("input_limit", a.input_limit, b.input_limit);')
    for preset in omnismc.controller_names()[4:]:
        folder = tmp_path / preset
        folder.mkdir()
        (folder / "settings.h").write_text(export_c(omnismc.paper_scenario(preset, t_end=0.1)))
        (folder / "same.c").write_text(
            '#include <stdio.h>\n#include <string.h>\n#include "settings.h"\n'
            "static int differ(const char *f, double x, double y) {\n"
            "    if (memcmp(&x, &y, sizeof x) == 0) return 0;\n"
            '    printf("%s: %.17g vs %.17g\\n", f, x, y);\n    return 1;\n}\n'
            "int main(void) {\n    OmnismcSlidingModeSettings a = omnismc_settings_sliding_mode(), b;\n"
            f'    if (omnismc_sliding_mode_settings_preset("{preset}", &b, NULL) != OMNISMC_STATUS_OK) return 2;\n'
            "    int bad = 0;\n" + "\n".join(checks) + "\n    return bad ? 1 : 0;\n}\n"
        )
        exe = folder / "same"
        out = subprocess.run(
            [_cc(), *STRICT, "-I", str(ROOT / "include"), "-I", str(folder), str(folder / "same.c"), str(c_library)]
            + ["-lm", "-lpthread", "-ldl", "-o", str(exe)],
            capture_output=True,
            text=True,
        )
        assert out.returncode == 0, out.stderr
        run = subprocess.run([str(exe)], capture_output=True, text=True)
        assert run.returncode == 0, (preset, run.stdout)


def test_a_family_export_writes_every_value_exactly_and_its_parts_as_the_cores():
    scenario = FAMILY["eso, limited, awkward gains"]()
    rust, c = export_rust(scenario), export_c(scenario)
    for text in (rust, c):
        for v in (25.0 + 1 / 3, 20.0 / 3.0 + 14.0, 0.1 + 0.2, 1000.0 / 3.0):
            assert repr(v) in text, v
    assert "pub const SURFACE: Surface<f64> = Surface::Linear {" in rust
    assert "switching: Switching::Saturation(0.01)," in rust
    assert "pub const ESTIMATOR: Estimator<f64> = Estimator::Eso {" in rust
    assert "pub fn controller<T: Scalar>() -> Result<SlidingMode<T>, Error> {" in rust
    assert "LAMBDA" not in rust and "fn surface" not in rust  # the scenario's surface is not the family's
    assert ".switching = OMNISMC_SWITCHING_SATURATION, .width = 0.01" in c
    assert ".estimator = {.kind = OMNISMC_ESTIMATOR_ESO, .bandwidth = {200.0, 333.3333333333333, 200.0}}" in c
    assert ".input_limit = 150.0," in c
    # A unit estimator, sign switching, and a scalar exponent.
    rust = export_rust(omnismc.paper_scenario("terminal_smc"))
    assert "pub const ESTIMATOR: Estimator<f64> = Estimator::Nominal;" in rust
    assert "power: 0.7142857142857143," in rust and "switching: Switching::Sign," in rust


def test_a_family_part_the_c_api_cannot_express_is_refused_naming_it(monkeypatch):
    sc = omnismc.paper_scenario("integral_smc")
    d = sc.to_dict()
    family = d["controller"]["sliding_mode"]

    class Fake:
        def __init__(self, settings):
            self.settings = settings

        def to_dict(self):
            return {**d, "controller": {"sliding_mode": self.settings}}

        start_state = sc.start_state

    monkeypatch.setattr("omnismc._export_spec.Scenario", Fake)
    cases = [
        ({**family, "surface": {"sliding_fractional": {"lambda": [1, 1, 1]}}}, "surface.sliding_fractional"),
        ({**family, "surface": {"integral": {**family["surface"]["integral"], "k_d": 1}}}, "surface.integral.k_d"),
        ({**family, "reaching": {"twisting": {}}}, "reaching.twisting"),
        ({**family, "estimator": "disturbance_observer"}, "estimator.disturbance_observer"),
        ({**family, "estimator": ["eso"]}, "estimator"),
        ({**family, "observer": "eso"}, "observer"),
    ]
    for settings, field in cases:
        with pytest.raises(omnismc.ParameterError) as e:
            _Spec(Fake(settings), "rust", True)
        assert e.value.field == f"controller.sliding_mode.{field}", str(e.value)
        assert str(e.value).startswith(f"cannot export controller.sliding_mode.{field}")


def test_an_export_names_its_file_only_so_two_machines_write_the_same_bytes(tmp_path):
    """Issue 36: the header recorded the scenario file's path as given (an absolute one on the command line), so the
    same TOML exported on two machines, or from two folders, gave different headers."""
    text = (ROOT / "examples/scenarios/firmware_export.toml").read_text()
    outputs = {}
    for where, given in (("one", "absolute"), ("two/deeper", "absolute"), ("three", "relative")):
        folder = tmp_path / where
        folder.mkdir(parents=True)
        (folder / "robot.toml").write_text(text)
        for language in ("c", "rust"):
            arg = str(folder / "robot.toml") if given == "absolute" else "robot.toml"
            r = subprocess.run(
                [sys.executable, "-m", "omnismc", "export", language, arg], capture_output=True, cwd=folder
            )
            assert r.returncode == 0, r.stderr
            outputs.setdefault(language, set()).add(r.stdout)
    for language, seen in outputs.items():
        assert len(seen) == 1, f"{language}: the same file exported from three folders differs"
        (out,) = seen
        assert b" from robot.toml, " in out.splitlines()[0] and str(tmp_path).encode() not in out
