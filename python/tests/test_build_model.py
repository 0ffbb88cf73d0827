"""sens.build_model: a model header compiled into a plugin with the SDK, cached by content hash.

The SDK exists in an install only, so the build tree is installed into a temporary prefix first
(`cmake --install`), as a user's machine has it."""

import os
import shutil
import subprocess
import sys
import time

import numpy as np
import pytest

import sens

HERE = os.path.dirname(os.path.abspath(__file__))
HEADER = os.path.join(HERE, "data", "oscillator.hpp")


BUILD_DIR = os.environ.get("SENS_TEST_BUILD_DIR", os.path.join(HERE, "..", "..", "build"))


@pytest.fixture(scope="module")
def prefix(tmp_path_factory):
    """The build tree installed into a fresh prefix: the SDK, libsens, the plugins, the package."""
    p = tmp_path_factory.mktemp("prefix")
    subprocess.run(["cmake", "--install", BUILD_DIR, "--prefix", str(p)], check=True, capture_output=True)
    assert (p / "lib" / "cmake" / "sens" / "sensConfig.cmake").is_file()
    return p


@pytest.fixture()
def cache(tmp_path, monkeypatch, prefix):
    """A cache of this test's own (XDG_CACHE_HOME), so that runs do not share entries, and the SDK
    of the installed prefix."""
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "cache"))
    monkeypatch.setenv("SENS_SDK_PREFIX", str(prefix))
    return tmp_path / "cache" / "sens" / "models"


def test_build_propagate_and_cache(cache, tmp_path):
    t = time.monotonic()
    m = sens.build_model(HEADER)
    first = time.monotonic() - t
    assert m.name == "py_oscillator" and m.state_dim == 2 and m.params[0]["name"] == "k"
    assert os.path.dirname(m.path).startswith(str(cache))
    assert oct(os.stat(cache).st_mode & 0o777) == "0o700"
    w, tof = 2.0, 1.3
    r = sens.propagate(m, "hyperdual", [1.0, 0.0], tof, order=2)
    exact = np.array([[np.cos(w * tof), np.sin(w * tof) / w], [-w * np.sin(w * tof), np.cos(w * tof)]])
    assert np.allclose(r.stm, exact, rtol=0, atol=1e-12)
    assert np.abs(r.stt).max() < 1e-12  # a linear system has no second derivatives
    assert sens.propagate(m, "dual", [1.0, 0.0], tof, wrt="k").dxf_dp.shape == (2, 1)

    # the same header again: the cached plugin, no build
    t = time.monotonic()
    again = sens.build_model(HEADER)
    assert again.path == m.path and time.monotonic() - t < min(2.0, first / 4)

    # a changed header is another entry
    changed = tmp_path / "oscillator.hpp"
    changed.write_text(open(HEADER).read().replace('{"k", 4.0,', '{"k", 9.0,'))
    m9 = sens.build_model(changed)
    assert m9.path != m.path and m9.params[0]["default"] == 9.0
    r9 = sens.propagate(m9, "dual", [1.0, 0.0], tof)
    assert np.isclose(r9.stm[0, 0], np.cos(3.0 * tof), rtol=0, atol=1e-12)


def test_a_header_that_does_not_compile(cache, tmp_path):
    bad = tmp_path / "broken.hpp"
    bad.write_text(open(HEADER).read().replace("dxdt[0] = x[1];", "dxdt[0] = x[1] +;"))
    with pytest.raises(ValueError) as e:
        sens.build_model(bad)
    assert isinstance(e.value, sens.InputError) and e.value.kind == "plugin"
    assert "error" in str(e.value) and "build.log" in str(e.value)
    assert sens.propagate("two_body", "dual", np.array([7000.0, 0, 0, 0, 7.5, 0]), 10.0).ok


def test_bad_arguments(cache, tmp_path):
    with pytest.raises(ValueError, match="cannot read the model header"):
        sens.build_model(tmp_path / "missing.hpp")
    two = tmp_path / "two.hpp"
    two.write_text("struct A {};\nstruct B {};\n")
    with pytest.raises(ValueError, match="cannot tell the model's name"):
        sens.build_model(two)
    with pytest.raises(ValueError, match="not a plugin name"):
        sens.build_model(HEADER, name="bad name")


def test_the_cache_folder_is_refused_when_shared(tmp_path, monkeypatch, prefix):
    target = tmp_path / "elsewhere"
    target.mkdir()
    (tmp_path / "cache").mkdir()
    os.symlink(target, tmp_path / "cache" / "sens")
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "cache"))
    monkeypatch.setenv("SENS_SDK_PREFIX", str(prefix))
    with pytest.raises(ValueError, match="symbolic link"):
        sens.build_model(HEADER)
    shutil.rmtree(target)


def test_the_installed_package_finds_its_own_sdk(prefix, tmp_path):
    """From the install, with no SENS_SDK_PREFIX: the package's own prefix is the SDK searched first,
    and the plugin it builds loads next to the installed plugins."""
    site = next(prefix.glob("lib/python3*/*-packages"))
    env = {k: v for k, v in os.environ.items() if k not in ("SENS_SDK_PREFIX", "PYTHONPATH")}
    env.update(PYTHONPATH=str(site), XDG_CACHE_HOME=str(tmp_path / "cache"), SENS_PLUGIN_PATH="")
    code = (
        "import sens, sens.build as b\n"
        "print(b.sdk_prefixes()[0])\n"
        "print(sens.__file__)\n"
        f"m = sens.build_model({HEADER!r})\n"
        "print(sens.propagate(m, 'dual', [1.0, 0.0], 0.5).stm[0, 0])\n"
        "print(sens.load_backend('dual').path)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    lines = out.stdout.split("\n")
    assert lines[0] == str(prefix) and lines[1].startswith(str(site))
    assert abs(float(lines[2]) - np.cos(1.0)) < 1e-12
    assert lines[3].startswith(str(prefix / "lib" / "sens" / "plugins"))
