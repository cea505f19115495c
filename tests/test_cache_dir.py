"""meshcurv._jit: where compiled kernels are cached, and the notice before a long compilation.

The in-process tests replace Numba's ``njit`` by a stand-in where compiling matters, so they
also run under ``NUMBA_DISABLE_JIT=1``; the subprocess tests at the end need compiled kernels.
"""

from __future__ import annotations

import logging
import os
import subprocess
import sys
import tempfile
from pathlib import Path

import numba
import numpy as np
import pytest

import meshcurv
from meshcurv import _jit

REPO = Path(__file__).resolve().parent.parent
PACKAGE = REPO / "meshcurv"


def _square(x):
    return x * x


class FakeNjit:
    """``numba.njit`` that records its options and refuses ``cache=True`` when told to."""

    def __init__(self, message=None):
        self.message = message
        self.calls = []

    def __call__(self, **options):
        self.calls.append(dict(options))
        if options.get("cache") and self.message:
            raise RuntimeError(self.message)
        return lambda fn: fn


@pytest.fixture
def fresh(monkeypatch, tmp_path):
    """Nothing chosen yet; user cache in ``tmp_path/xdg``, temporaries in ``tmp_path/tmp``."""
    state = {"dir": None, "chosen": False, "stamp": None, "noted": set(), "checked": set()}
    monkeypatch.setattr(_jit, "_cache_state", state)
    (tmp_path / "tmp").mkdir()
    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path / "tmp"))
    monkeypatch.setattr(numba.config, "CACHE_DIR", "")
    monkeypatch.setattr(sys, "platform", "linux")
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "xdg"))
    return tmp_path


def test_user_cache_root_on_each_platform(monkeypatch, tmp_path):
    home = os.path.expanduser("~")
    monkeypatch.setattr(sys, "platform", "linux")
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    assert _jit.user_cache_root() == os.path.join(str(tmp_path), "meshcurv")
    monkeypatch.setenv("XDG_CACHE_HOME", "relative/dir")  # ignored, as the XDG spec says
    assert _jit.user_cache_root() == os.path.join(home, ".cache", "meshcurv")
    monkeypatch.delenv("XDG_CACHE_HOME")
    assert _jit.user_cache_root() == os.path.join(home, ".cache", "meshcurv")
    monkeypatch.setattr(sys, "platform", "darwin")
    assert _jit.user_cache_root() == os.path.join(home, "Library", "Caches", "meshcurv")
    monkeypatch.setattr(sys, "platform", "win32")
    monkeypatch.setenv("LOCALAPPDATA", str(tmp_path))
    assert _jit.user_cache_root() == os.path.join(str(tmp_path), "meshcurv", "Cache")
    monkeypatch.delenv("LOCALAPPDATA")
    assert _jit.user_cache_root() == os.path.join(home, "AppData", "Local", "meshcurv", "Cache")


def test_cache_key_is_the_version_and_the_hash_of_the_kernel_sources(fresh):
    sources = _jit.kernel_sources()
    assert sources[0] == "_jit.py" and len(sources) > 10
    assert "__init__.py" not in sources and "cli.py" not in sources  # no kernels there
    assert all(not name.startswith("/") for name in sources)
    assert _jit.cache_key() == f"{meshcurv.__version__}-{_jit.source_stamp()[:16]}"


def test_editing_a_kernel_module_changes_the_hash(fresh, monkeypatch):
    package = fresh / "pkg"
    (package / "sub").mkdir(parents=True)
    (package / "__pycache__").mkdir()
    (package / "_jit.py").write_text("# decorators\n")
    (package / "sub" / "helper.py").write_text("@kernel\ndef helper(x):\n    return x\n")
    (package / "notes.py").write_text("def not_a_kernel():\n    pass\n")
    (package / "data.txt").write_text("not python")
    monkeypatch.setattr(_jit, "PACKAGE_DIR", str(package))

    def stamp():
        _jit._cache_state["stamp"] = None
        return _jit.source_stamp()

    assert _jit.kernel_sources() == ["_jit.py", "sub/helper.py"]
    assert _jit.package_version() == "unknown"  # no __init__.py
    (package / "__init__.py").write_text('"""Doc."""\n\n__version__ = "9.8.7"\n')
    assert _jit.package_version() == "9.8.7"
    before = stamp()
    (package / "notes.py").write_text("def not_a_kernel():\n    return 1\n")
    assert stamp() == before  # not a kernel source
    (package / "sub" / "helper.py").write_text("@kernel\ndef helper(x):\n    return x + 1\n")
    assert stamp() != before
    assert _jit.cache_key().startswith("9.8.7-")


def test_kernels_are_cached_in_the_user_folder(fresh, capsys):
    expected = fresh / "xdg" / "meshcurv" / _jit.cache_key()
    assert _jit.cache_dir() == str(expected)
    assert expected.is_dir() and _jit.cache_dir() == str(expected)  # chosen once
    assert capsys.readouterr().err == ""


def test_numba_cache_dir_decides(fresh, monkeypatch, capsys):
    monkeypatch.setattr(numba.config, "CACHE_DIR", str(fresh / "numba"))
    assert _jit.cache_dir() == str(fresh / "numba" / "meshcurv" / _jit.cache_key())
    assert capsys.readouterr().err == ""


def test_an_unwritable_numba_cache_dir_means_no_cache(fresh, monkeypatch, capsys):
    blocker = fresh / "a-file"
    blocker.write_text("")
    monkeypatch.setattr(numba.config, "CACHE_DIR", str(blocker))
    assert _jit.cache_dir() is None
    err = capsys.readouterr().err
    assert err == (
        f"meshcurv: note: cannot write NUMBA_CACHE_DIR={blocker}; compiling without a cache "
        "(set NUMBA_CACHE_DIR to choose a cache folder)\n"
    )


@pytest.mark.skipif(not hasattr(os, "getuid"), reason="POSIX user ids")
def test_an_unwritable_user_folder_falls_back_to_a_private_temporary_one(
    fresh, monkeypatch, capsys
):
    (fresh / "xdg").write_text("")  # the user cache root is a file: nothing can be made there
    private = fresh / "tmp" / f"meshcurv-numba-{os.getuid()}"
    assert _jit.cache_dir() == str(private / _jit.cache_key())
    assert (private.stat().st_mode & 0o777) == 0o700
    assert _jit.cache_dir() == str(private / _jit.cache_key())  # no second note
    err = capsys.readouterr().err.splitlines()
    assert err == [
        f"meshcurv: note: cannot write {fresh / 'xdg' / 'meshcurv'}; caching compiled kernels in "
        f"{private} (set NUMBA_CACHE_DIR to choose a cache folder)"
    ]


def test_no_usable_temporary_folder_compiles_without_a_cache(fresh, monkeypatch, capsys):
    (fresh / "xdg").write_text("")

    def no_temp():
        raise FileNotFoundError(2, "No usable temporary directory found in ['/nonexistent']")

    def no_mkdtemp(**kwargs):
        raise FileNotFoundError(2, "No usable temporary directory found")

    monkeypatch.setattr(tempfile, "gettempdir", no_temp)
    monkeypatch.setattr(tempfile, "mkdtemp", no_mkdtemp)
    assert _jit.cache_dir() is None
    err = capsys.readouterr().err
    assert "nor a temporary folder; compiling without a cache" in err
    assert err.count("\n") == 1


@pytest.mark.skipif(not hasattr(os, "getuid"), reason="POSIX user ids")
def test_a_temporary_folder_where_nothing_can_be_written(fresh, monkeypatch):
    (fresh / "xdg").write_text("")
    monkeypatch.setattr(_jit, "_private_temp_dir", lambda: str(fresh / "xdg"))  # a file
    assert _jit.cache_dir() is None


@pytest.mark.skipif(not hasattr(os, "getuid"), reason="POSIX user ids")
def test_an_unsafe_temporary_folder_of_that_name_is_not_used(fresh):
    shared = fresh / "tmp" / f"meshcurv-numba-{os.getuid()}"
    shared.mkdir()
    shared.chmod(0o777)  # anyone could plant compiled code here
    try:
        path = _jit._private_temp_dir()
    finally:
        shared.chmod(0o700)
    assert path is not None and path != str(shared)
    assert os.path.basename(path).startswith("meshcurv-numba-")
    assert (os.stat(path).st_mode & 0o777) == 0o700


def test_private_temp_dir_without_user_ids(fresh, monkeypatch):
    def no_uid():
        raise AttributeError("getuid")

    monkeypatch.setattr(os, "getuid", no_uid, raising=False)
    path = _jit._private_temp_dir()
    assert os.path.dirname(path) == str(fresh / "tmp")
    assert os.path.basename(path).startswith("meshcurv-numba-")


@pytest.mark.skipif(not hasattr(os, "getuid"), reason="POSIX user ids")
def test_private_temp_dir_when_the_named_one_cannot_be_made(fresh, monkeypatch):
    def refuse(*args, **kwargs):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(os, "makedirs", refuse)
    path = _jit._private_temp_dir()
    assert path != str(fresh / "tmp" / f"meshcurv-numba-{os.getuid()}")
    assert os.path.basename(path).startswith("meshcurv-numba-") and os.path.isdir(path)


def test_the_locator_answers_for_package_functions_only(fresh):
    fn = meshcurv.compute_curvatures
    py_file = fn.__code__.co_filename
    locator = _jit.PackageCacheLocator.from_function(fn, py_file)
    assert locator.get_cache_path() == _jit.cache_dir()  # a top-level module of the package
    assert Path(locator.get_cache_path()).is_dir()
    assert locator.get_source_stamp() == _jit.source_stamp()
    assert locator.get_disambiguator() == str(fn.__code__.co_firstlineno)
    locator.ensure_cache_path()  # checked once, then remembered
    assert _jit.PackageCacheLocator.from_function(_square, __file__) is None  # not meshcurv's
    assert _jit.PackageCacheLocator.from_function(fn, str(PACKAGE / "no_such_module.py")) is None
    cached = numba.core.caching.CompileResultCacheImpl(fn)  # what Numba itself picks
    assert isinstance(cached.locator, _jit.PackageCacheLocator)


def test_the_locator_for_a_file_on_another_drive(fresh, monkeypatch):
    def other_drive(paths):
        raise ValueError("Paths don't have the same drive")

    monkeypatch.setattr(os.path, "commonpath", other_drive)
    assert _jit.PackageCacheLocator.from_function(_square, "D:\\elsewhere\\x.py") is None


def test_the_locator_without_a_cache_folder(fresh, monkeypatch):
    fn = meshcurv.compute_curvatures
    monkeypatch.setitem(_jit._cache_state, "chosen", True)  # dir None: no folder
    assert _jit.PackageCacheLocator.from_function(fn, fn.__code__.co_filename) is None
    monkeypatch.setitem(_jit._cache_state, "dir", str(fresh / "xdg"))
    (fresh / "xdg").write_text("")  # a file: the folder cannot be made
    assert _jit.PackageCacheLocator.from_function(fn, fn.__code__.co_filename) is None


def test_the_locator_is_installed_once_and_first():
    impl = getattr(numba.core.caching, "CacheImpl", None) or numba.core.caching._CacheImpl
    _jit._install_locator()
    assert impl._locator_classes[0] is _jit.PackageCacheLocator
    assert impl._locator_classes.count(_jit.PackageCacheLocator) == 1


def test_njit_caches_only_with_a_cache_folder(fresh, monkeypatch, capsys):
    monkeypatch.setattr(_jit, "_JIT_DISABLED", False)
    fake = FakeNjit()
    monkeypatch.setattr(numba, "njit", fake)
    assert _jit.kernel(_square)(3) == 9
    assert fake.calls[-1] == _jit.KERNEL_OPTIONS
    monkeypatch.setitem(_jit._cache_state, "dir", None)  # no folder: never Numba's own
    _jit.kernel(_square)
    assert fake.calls[-1] == {**_jit.KERNEL_OPTIONS, "cache": False}
    assert capsys.readouterr().err == ""


def test_njit_when_numba_still_refuses_the_cache(fresh, monkeypatch, capsys):
    monkeypatch.setattr(_jit, "_JIT_DISABLED", False)
    message = "cannot cache function '_square': no locator available for file 'x.py'"
    fake = FakeNjit(message)
    monkeypatch.setattr(numba, "njit", fake)
    assert _jit.kernel(_square)(4) == 16
    assert fake.calls[-1] == {**_jit.KERNEL_OPTIONS, "cache": False}
    _jit.reduction_kernel(_square)
    err = capsys.readouterr().err.splitlines()
    assert len(err) == 1 and "found no cache folder; compiling without a cache" in err[0]


def test_njit_does_not_hide_other_errors(fresh, monkeypatch):
    monkeypatch.setattr(_jit, "_JIT_DISABLED", False)
    monkeypatch.setattr(numba, "njit", FakeNjit("some other failure"))
    with pytest.raises(RuntimeError, match="some other failure"):
        _jit.kernel(_square)

    def refuses_always(**options):
        raise RuntimeError("cannot cache")

    monkeypatch.setattr(numba, "njit", refuses_always)
    with pytest.raises(RuntimeError, match="cannot cache"):
        _jit._njit(_square, cache=False)  # nothing to fall back from without cache=True


# --- the notice before a long compilation ------------------------------------------------------


@pytest.fixture
def notice(fresh, monkeypatch):
    """A fresh notice state whose probe is a package function (compiled or not, it has a file)."""
    monkeypatch.setattr(_jit, "_notice_state", {"stderr": False, "done": set()})
    monkeypatch.setattr(_jit, "PARALLEL_FUNCTIONS", {_jit.COLD_PROBE: meshcurv.compute_curvatures})
    return fresh


def test_a_cold_cache_is_announced_once(notice, caplog, capsys):
    with caplog.at_level(logging.INFO, logger="meshcurv"):
        _jit.announce_compilation(parallel=False)
        _jit.announce_compilation(parallel=False)
    assert [r.name for r in caplog.records] == ["meshcurv"]
    assert caplog.records[0].levelno == logging.INFO
    assert caplog.records[0].getMessage() == (
        f"compiling serial kernels on first use (about {_jit.COMPILE_SECONDS[False]} s); "
        "later runs start in under a second"
    )
    assert capsys.readouterr().err == ""  # the library only logs
    _jit.notice_on_stderr(True)
    _jit.announce_compilation(parallel=True)
    assert capsys.readouterr().err == (
        f"meshcurv: compiling parallel kernels on first use (about {_jit.COMPILE_SECONDS[True]} s)"
        "; later runs start in under a second\n"
    )
    _jit.notice_on_stderr(False)
    assert not _jit._notice_state["stderr"]


def test_a_warm_cache_is_not_announced(notice, caplog, capsys):
    _jit.notice_on_stderr(True)
    for parallel in (False, True):
        fn = meshcurv.compute_curvatures
        index = Path(_jit.index_file(fn if parallel else _jit.serial_twin(fn)))
        assert index.suffix == ".nbi" and str(index).startswith(_jit.cache_dir())
        index.write_bytes(b"")
        with caplog.at_level(logging.INFO, logger="meshcurv"):
            _jit.announce_compilation(parallel=parallel)
    assert caplog.records == [] and capsys.readouterr().err == ""


def test_the_notice_without_a_cache_folder(notice, monkeypatch, capsys):
    monkeypatch.setitem(_jit._cache_state, "chosen", True)  # dir None
    _jit.notice_on_stderr(True)
    _jit.announce_compilation(parallel=False)
    assert "no writable cache folder, so every run compiles again" in capsys.readouterr().err


def test_no_notice_without_a_probe_or_a_locator(notice, monkeypatch, capsys):
    _jit.notice_on_stderr(True)
    monkeypatch.setattr(_jit, "PARALLEL_FUNCTIONS", {})
    _jit.announce_compilation(parallel=False)

    def no_locator(fn):
        raise RuntimeError("cannot cache function: no locator available")

    monkeypatch.setattr(_jit, "PARALLEL_FUNCTIONS", {_jit.COLD_PROBE: _square})
    monkeypatch.setattr(_jit, "index_file", no_locator)
    _jit.announce_compilation(parallel=True)
    assert capsys.readouterr().err == ""


def test_the_probe_is_a_kernel_of_the_default_call():
    assert _jit.COLD_PROBE in _jit.PARALLEL_FUNCTIONS


# --- in fresh interpreters, with compiled kernels ----------------------------------------------

needs_jit = pytest.mark.skipif(
    bool(numba.config.DISABLE_JIT), reason="the cache holds compiled kernels"
)


def _numba_files(folder: Path) -> set[Path]:
    return {p for pattern in ("*.nbi", "*.nbc") for p in folder.rglob(pattern)}


def _env(tmp_path: Path, **extra) -> dict:
    env = {**os.environ, "PYTHONPATH": str(REPO), **extra}
    env.pop("NUMBA_CACHE_LOCATOR_CLASSES", None)
    return env


@needs_jit
@pytest.mark.slow
def test_the_command_line_caches_outside_the_package_and_says_when_it_compiles(tmp_path):
    from meshcurv.reference.meshes import icosphere

    sphere = icosphere(2)
    np.savez(tmp_path / "sphere.npz", vertices=sphere.vertices, faces=sphere.faces)
    cache = tmp_path / "numba-cache"
    before = _numba_files(PACKAGE)
    command = [sys.executable, "-m", "meshcurv", "compute", "sphere.npz", "--no-principal"]
    env = _env(tmp_path, NUMBA_CACHE_DIR=str(cache))
    runs = []
    for output in ("cold.npz", "warm.npz"):
        runs.append(
            subprocess.run(
                [*command, "-o", output],
                env=env,
                capture_output=True,
                text=True,
                timeout=600,
                cwd=tmp_path,
            )  # fmt: skip
        )
        assert runs[-1].returncode == 0, runs[-1].stderr
    cold, warm = runs
    assert "meshcurv: compiling serial kernels on first use (about" in cold.stderr
    assert "compiling" not in warm.stderr
    assert _numba_files(PACKAGE) == before  # nothing written next to the source
    cached = _numba_files(cache / "meshcurv")
    assert cached and all(p.parent.is_relative_to(cache / "meshcurv") for p in cached)
    assert {p.relative_to(cache / "meshcurv").parts[0] for p in cached} == {
        f"{meshcurv.__version__}-{_jit.source_stamp()[:16]}"
    }
    with np.load(tmp_path / "cold.npz") as a, np.load(tmp_path / "warm.npz") as b:
        np.testing.assert_array_equal(a["mean"], b["mean"])


NO_TEMPORARY_FOLDER = """
import tempfile
tempfile.tempdir = None
tempfile._candidate_tempdir_list = lambda: ["/proc/nonexistent/tmp"]
import meshcurv
from meshcurv.reference.meshes import icosphere
s = icosphere(1)
print(round(float(meshcurv.face_geometry(s.vertices, s.faces).areas.sum()), 6))
"""


@needs_jit
def test_unwritable_home_and_no_temporary_folder(tmp_path):
    # HOME and every temporary folder unusable: import and a first call still work, uncached
    env = _env(tmp_path, HOME="/proc/nonexistent", TMPDIR="/proc/nonexistent/tmp")
    for name in ("NUMBA_CACHE_DIR", "XDG_CACHE_HOME", "TEMP", "TMP"):
        env.pop(name, None)
    result = subprocess.run(
        [sys.executable, "-c", NO_TEMPORARY_FOLDER], env=env, capture_output=True, text=True,
        timeout=300, cwd=tmp_path,
    )  # fmt: skip
    assert result.returncode == 0, result.stderr
    notes = [line for line in result.stderr.splitlines() if line.startswith("meshcurv: note:")]
    assert len(notes) == 1 and "compiling without a cache" in notes[0], result.stderr
    assert "Traceback" not in result.stderr
    sphere = meshcurv.reference.meshes.icosphere(1)
    area = float(meshcurv.face_geometry(sphere.vertices, sphere.faces).areas.sum())
    assert float(result.stdout) == pytest.approx(area, abs=1e-6)


INSTALLED_CALL = """
import meshcurv
from meshcurv.reference.meshes import icosphere
s = icosphere(2)
c = meshcurv.compute_curvatures(s.vertices, s.faces, principal=False)
print(meshcurv.__file__)
"""


@needs_jit
@pytest.mark.slow
def test_an_installed_package_stays_as_installed(tmp_path):
    # what `pip install .` puts in site-packages (the package's .py files and py.typed), then
    # a run from another folder: the installed folder must hold exactly the installed files
    import shutil

    site = tmp_path / "site"
    shutil.copytree(
        PACKAGE, site / "meshcurv", ignore=shutil.ignore_patterns("__pycache__", "*.nb?")
    )
    installed = {p.relative_to(site) for p in site.rglob("*")}
    work = tmp_path / "elsewhere"
    work.mkdir()
    env = _env(tmp_path, PYTHONPATH=str(site), PYTHONDONTWRITEBYTECODE="1")
    env.pop("NUMBA_CACHE_DIR", None)
    result = subprocess.run(
        [sys.executable, "-c", INSTALLED_CALL], env=env, capture_output=True, text=True,
        timeout=600, cwd=work,
    )  # fmt: skip
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip() == str(site / "meshcurv" / "__init__.py")
    assert {p.relative_to(site) for p in site.rglob("*")} == installed
